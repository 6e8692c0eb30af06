#pragma once
// Structured grids and their finite-volume metric.
//
// Every operator in slurry is written in finite-volume form,
//   d/dt (V_c q_c) = - sum_faces A_f F_f,
// so the geometry only has to supply cell volumes V and face areas A. The axisymmetric (r, z)
// grid is then no separate code path: with x = r and y = z,
//   V   = pi (r_+^2 - r_-^2) dz = 2 pi r_c dr dz     (a full annulus, per 2 pi radians)
//   A_r = 2 pi r_f dz                                  (cylindrical face at r_f)
//   A_z = pi (r_+^2 - r_-^2)                           (annular face)
// In Cartesian 2-D the depth is one metre: V = dx dy, A_x = dy, A_y = dx.
//
// The struct is trivially copyable so kernels capture it by value.

#include <algorithm>
#include <array>
#include <cstddef>
#include <type_traits>

namespace slurry {

enum class Geometry { cartesian2, cartesian3, axisymmetric };

constexpr double pi = 3.14159265358979323846;

inline const char* geometry_name(Geometry g) {
  switch (g) {
    case Geometry::cartesian2: return "cartesian2";
    case Geometry::cartesian3: return "cartesian3";
    case Geometry::axisymmetric: return "axisymmetric";
  }
  return "?";
}

struct Grid {
  Geometry geometry = Geometry::cartesian2;
  int dim = 2;                            // 2 or 3; axisymmetric is 2 (r, z)
  std::array<int, 3> n{1, 1, 1};          // cells per direction; n[2] == 1 in 2-D
  std::array<double, 3> lo{0, 0, 0};      // lower corner [m]
  std::array<double, 3> hi{1, 1, 1};      // upper corner [m]
  std::array<double, 3> h{1, 1, 1};       // cell size [m]
  int ghost = 2;                          // ghost layers in each active direction

  static Grid make(Geometry g, std::array<int, 3> cells, std::array<double, 3> lower,
                   std::array<double, 3> upper, int ghost_width) {
    Grid grid;
    grid.geometry = g;
    grid.dim = g == Geometry::cartesian3 ? 3 : 2;
    grid.n = cells;
    grid.lo = lower;
    grid.hi = upper;
    if (grid.dim == 2) {
      grid.n[2] = 1;
      grid.lo[2] = 0.0;
      grid.hi[2] = 1.0;
    }
    for (int d = 0; d < 3; ++d) grid.h[d] = (grid.hi[d] - grid.lo[d]) / grid.n[d];
    grid.ghost = ghost_width;
    return grid;
  }

  bool axisymmetric() const { return geometry == Geometry::axisymmetric; }
  std::size_t cells() const { return std::size_t(n[0]) * n[1] * n[2]; }
  // The position of interior cell (i, j, k) in a per-cell array of cells() entries, x fastest.
  std::size_t cell_index(int i, int j, int k) const { return (std::size_t(k) * n[1] + j) * n[0] + i; }
  // The position of cell (i, j, k) in a per-face array of the layer normal to d (direction d
  // dropped, cells() / n[d] entries): the lower of the two remaining directions fastest.
  std::size_t across(int d, int i, int j, int k) const {
    return d == 0 ? std::size_t(j) + std::size_t(k) * std::size_t(n[1])
         : d == 1 ? std::size_t(i) + std::size_t(k) * std::size_t(n[0])
                  : std::size_t(i) + std::size_t(j) * std::size_t(n[0]);
  }
  // Ghost width in direction d: none in the inactive z of a 2-D grid.
  int ghost_in(int d) const { return d < dim ? ghost : 0; }

  // Cell centre and lower face coordinate along direction d for index idx (may be a ghost).
  double centre(int d, int idx) const { return lo[d] + (idx + 0.5) * h[d]; }
  double face(int d, int idx) const { return lo[d] + idx * h[d]; }

  double cell_volume(int i, int j, int /*k*/) const {
    if (geometry == Geometry::axisymmetric) {
      const double rm = face(0, i), rp = face(0, i + 1);
      (void)j;
      return pi * (rp * rp - rm * rm) * h[1];
    }
    return h[0] * h[1] * h[2];
  }

  // Area of the face on the low side of cell (i, j, k) normal to direction d.
  double face_area(int d, int i, int /*j*/, int /*k*/) const {
    if (geometry == Geometry::axisymmetric) {
      if (d == 0) return 2.0 * pi * face(0, i) * h[1];
      const double rm = face(0, i), rp = face(0, i + 1);
      return pi * (rp * rp - rm * rm);
    }
    if (d == 0) return h[1] * h[2];
    if (d == 1) return h[0] * h[2];
    return h[0] * h[1];
  }
};

static_assert(std::is_trivially_copyable_v<Grid>, "kernels capture Grid by value");

// The fraction of cell (i, j, k) inside the box [lo, hi] (per active direction; exact for an
// axis-aligned box in the index space, as a scene's initial fill needs).
inline double box_overlap(const Grid& g, const double (&lo)[3], const double (&hi)[3], int i, int j, int k) noexcept {
  const int c[3] = {i, j, k};
  double f = 1.0;
  for (int d = 0; d < g.dim; ++d) {
    const double a0 = g.face(d, c[d]), a1 = a0 + g.h[d];
    f *= std::max(0.0, std::min(a1, hi[d]) - std::max(a0, lo[d])) / g.h[d];
  }
  return f;
}

}  // namespace slurry
