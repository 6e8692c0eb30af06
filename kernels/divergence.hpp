#pragma once
// The finite-volume divergence of face velocities (U_d on the low face of each cell, as in
// kernels/advection_kernels.hpp): the cell's net outflow sum_f A_f U_f [m^3/s]; divided by V it
// is the discrete div U [1/s]. The projections make it vanish (or equal a source); the VOF
// correction and the tests measure it. The metric (A, V) carries the geometry: on an
// axisymmetric grid it is (1/r) d(r u_r)/dr + du_z/dz.

#include "core/field.hpp"
#include "core/grid.hpp"

namespace slurry {

inline double net_outflow(const Grid& g, ConstView ux, ConstView uy, ConstView uz, int i, int j, int k) noexcept {
  double d = g.face_area(0, i + 1, j, k) * ux(i + 1, j, k) - g.face_area(0, i, j, k) * ux(i, j, k) +
             g.face_area(1, i, j + 1, k) * uy(i, j + 1, k) - g.face_area(1, i, j, k) * uy(i, j, k);
  if (g.dim == 3) d += g.face_area(2, i, j, k + 1) * uz(i, j, k + 1) - g.face_area(2, i, j, k) * uz(i, j, k);
  return d;
}

}  // namespace slurry
