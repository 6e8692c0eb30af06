#pragma once
// Stencils of the chute's staggered (MAC) grid (solvers/chute_stepper.hpp): cell-centred phi_s,
// pressures and viscosities; x velocities on x faces u(i, j) (the face between cells i - 1 and i),
// y velocities on y faces v(i, j) (between j - 1 and j); corners c(i, j) at (i - 1/2, j - 1/2).
// 2-D (k = 0). Every function reads ghosts (filled by the caller) and writes nothing. Each returns
// a force density [N/m^3] or an acceleration [m/s^2] on one face, as its name says.

#include <cmath>

#include "core/field.hpp"
#include "core/grid.hpp"
#include "kernels/advection_kernels.hpp"

namespace slurry::chute_mac {

// The mean of the four cells around corner (i, j).
inline double corner(ConstView q, int i, int j) noexcept {
  return 0.25 * (q(i - 1, j - 1) + q(i, j - 1) + q(i - 1, j) + q(i, j));
}
// Their harmonic mean (q > 0): a viscosity at a corner, as four links in series. Across the bed's
// top it takes the water side's value, so the shear stress is continuous there; the arithmetic
// mean would give the few (floored) grains above the bed half the bed's viscosity, gluing them to
// it through a coupling mu phi / (rho_s phi_min h^2) of 1e8 1/s that the explicit cross
// derivatives then amplify.
inline double corner_harmonic(ConstView q, int i, int j) noexcept {
  return 4.0 / (1.0 / q(i - 1, j - 1) + 1.0 / q(i, j - 1) + 1.0 / q(i - 1, j) + 1.0 / q(i, j));
}

// The configuration stress Gamma grad(phi) (x) grad(phi) [Pa] (Gamma = k2 rho_s phi, eq. (7)):
// its normal components at a cell centre (central differences) and its shear one at a corner.
struct Normal {
  double xx, yy;
};
inline Normal configuration_normal(const Grid& g, ConstView phi, double k2_rho_s, int i, int j) noexcept {
  const double px = (phi(i + 1, j) - phi(i - 1, j)) / (2 * g.h[0]);
  const double py = (phi(i, j + 1) - phi(i, j - 1)) / (2 * g.h[1]);
  const double G = k2_rho_s * phi(i, j);
  return {G * px * px, G * py * py};
}
inline double configuration_shear(const Grid& g, ConstView phi, double k2_rho_s, int i, int j) noexcept {
  const double px = (phi(i, j - 1) - phi(i - 1, j - 1) + phi(i, j) - phi(i - 1, j)) / (2 * g.h[0]);
  const double py = (phi(i - 1, j) - phi(i - 1, j - 1) + phi(i, j) - phi(i, j - 1)) / (2 * g.h[1]);
  return k2_rho_s * corner(phi, i, j) * px * py;
}

// -div(Gamma grad phi (x) grad phi) on x face (i, j) and y face (i, j) [N/m^3]; cxx, cyy the
// normal components at cells, cxy the shear one at corners.
inline double configuration_force_x(const Grid& g, ConstView cxx, ConstView cxy, int i, int j) noexcept {
  return -((cxx(i, j) - cxx(i - 1, j)) / g.h[0] + (cxy(i, j + 1) - cxy(i, j)) / g.h[1]);
}
inline double configuration_force_y(const Grid& g, ConstView cyy, ConstView cxy, int i, int j) noexcept {
  return -((cxy(i + 1, j) - cxy(i, j)) / g.h[0] + (cyy(i, j) - cyy(i, j - 1)) / g.h[1]);
}

// -(U . grad) u on the control volume of x face (i, j) [m/s^2]: the conservative flux of u through
// the volume's sides (u reconstructed upwind with limiter R, the transporting velocity the mean
// of the two faces there) less u times the volume's net outflow, so that it is the advective form
// whether or not the phase's velocity is divergence-free.
template <Reconstruction R>
inline double advection_x(const Grid& g, ConstView u, ConstView v, int i, int j) noexcept {
  const double ue = 0.5 * (u(i, j) + u(i + 1, j)), uw = 0.5 * (u(i - 1, j) + u(i, j));
  const double vn = 0.5 * (v(i - 1, j + 1) + v(i, j + 1)), vs = 0.5 * (v(i - 1, j) + v(i, j));
  const double qe = face_value<R>(u(i - 1, j), u(i, j), u(i + 1, j), u(i + 2, j), ue);
  const double qw = face_value<R>(u(i - 2, j), u(i - 1, j), u(i, j), u(i + 1, j), uw);
  const double qn = face_value<R>(u(i, j - 1), u(i, j), u(i, j + 1), u(i, j + 2), vn);
  const double qs = face_value<R>(u(i, j - 2), u(i, j - 1), u(i, j), u(i, j + 1), vs);
  const double flux = (ue * qe - uw * qw) / g.h[0] + (vn * qn - vs * qs) / g.h[1];
  const double out = (ue - uw) / g.h[0] + (vn - vs) / g.h[1];
  return -(flux - u(i, j) * out);
}
template <Reconstruction R>
inline double advection_y(const Grid& g, ConstView u, ConstView v, int i, int j) noexcept {
  const double vn = 0.5 * (v(i, j) + v(i, j + 1)), vs = 0.5 * (v(i, j - 1) + v(i, j));
  const double ue = 0.5 * (u(i + 1, j - 1) + u(i + 1, j)), uw = 0.5 * (u(i, j - 1) + u(i, j));
  const double qn = face_value<R>(v(i, j - 1), v(i, j), v(i, j + 1), v(i, j + 2), vn);
  const double qs = face_value<R>(v(i, j - 2), v(i, j - 1), v(i, j), v(i, j + 1), vs);
  const double qe = face_value<R>(v(i - 1, j), v(i, j), v(i + 1, j), v(i + 2, j), ue);
  const double qw = face_value<R>(v(i - 2, j), v(i - 1, j), v(i, j), v(i + 1, j), uw);
  const double flux = (ue * qe - uw * qw) / g.h[0] + (vn * qn - vs * qs) / g.h[1];
  const double out = (ue - uw) / g.h[0] + (vn - vs) / g.h[1];
  return -(flux - v(i, j) * out);
}

// The slip speed |u_s - u_f| on x face (i, j) and on y face (i, j): the face's own component and
// the other one averaged from the four faces around (what the drag law's Re_p needs).
inline double slip_x(ConstView us, ConstView vs, ConstView uf, ConstView vf, int i, int j) noexcept {
  const double v = 0.25 * (vs(i - 1, j) + vs(i, j) + vs(i - 1, j + 1) + vs(i, j + 1) - vf(i - 1, j) - vf(i, j) - vf(i - 1, j + 1) -
                           vf(i, j + 1));
  return std::hypot(us(i, j) - uf(i, j), v);
}
inline double slip_y(ConstView us, ConstView vs, ConstView uf, ConstView vf, int i, int j) noexcept {
  const double u = 0.25 * (us(i, j - 1) + us(i + 1, j - 1) + us(i, j) + us(i + 1, j) - uf(i, j - 1) - uf(i + 1, j - 1) - uf(i, j) -
                           uf(i + 1, j));
  return std::hypot(vs(i, j) - vf(i, j), u);
}

// The viscous force div(m (grad u + grad u^T) - 2/3 m div u I) [N/m^3] with m = mu phi at cells
// (mc) and corners (mk), split as the implicit solves need it:
//  normal_x / normal_y: d_x(2 m d_x u) + d_y(m d_y u) on x face (i, j), and d_x(m d_x v) + d_y(2 m d_y v)
//    on y face (i, j): each component's own derivatives, what its implicit solve carries;
//  cross_x / cross_y: d_y(m d_x v) and d_x(m d_y u): the coupling of the components;
//  dilatation_x / dilatation_y: -2/3 d_i(m div u), zero for the divergence-free grains.
inline double normal_x(const Grid& g, ConstView mc, ConstView mk, ConstView u, int i, int j) noexcept {
  const double hx = g.h[0], hy = g.h[1];
  return (2 * mc(i, j) * (u(i + 1, j) - u(i, j)) - 2 * mc(i - 1, j) * (u(i, j) - u(i - 1, j))) / (hx * hx) +
         (mk(i, j + 1) * (u(i, j + 1) - u(i, j)) - mk(i, j) * (u(i, j) - u(i, j - 1))) / (hy * hy);
}
inline double normal_y(const Grid& g, ConstView mc, ConstView mk, ConstView v, int i, int j) noexcept {
  const double hx = g.h[0], hy = g.h[1];
  return (mk(i + 1, j) * (v(i + 1, j) - v(i, j)) - mk(i, j) * (v(i, j) - v(i - 1, j))) / (hx * hx) +
         (2 * mc(i, j) * (v(i, j + 1) - v(i, j)) - 2 * mc(i, j - 1) * (v(i, j) - v(i, j - 1))) / (hy * hy);
}
inline double cross_x(const Grid& g, ConstView mk, ConstView v, int i, int j) noexcept {
  return (mk(i, j + 1) * (v(i, j + 1) - v(i - 1, j + 1)) - mk(i, j) * (v(i, j) - v(i - 1, j))) / (g.h[0] * g.h[1]);
}
inline double cross_y(const Grid& g, ConstView mk, ConstView u, int i, int j) noexcept {
  return (mk(i + 1, j) * (u(i + 1, j) - u(i + 1, j - 1)) - mk(i, j) * (u(i, j) - u(i, j - 1))) / (g.h[0] * g.h[1]);
}
inline double divergence(const Grid& g, ConstView u, ConstView v, int i, int j) noexcept {
  return (u(i + 1, j) - u(i, j)) / g.h[0] + (v(i, j + 1) - v(i, j)) / g.h[1];
}
inline double dilatation_x(const Grid& g, ConstView mc, ConstView u, ConstView v, int i, int j) noexcept {
  return -2.0 / 3.0 * (mc(i, j) * divergence(g, u, v, i, j) - mc(i - 1, j) * divergence(g, u, v, i - 1, j)) / g.h[0];
}
inline double dilatation_y(const Grid& g, ConstView mc, ConstView u, ConstView v, int i, int j) noexcept {
  return -2.0 / 3.0 * (mc(i, j) * divergence(g, u, v, i, j) - mc(i, j - 1) * divergence(g, u, v, i, j - 1)) / g.h[1];
}

}  // namespace slurry::chute_mac
