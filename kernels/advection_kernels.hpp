#pragma once
// Finite-volume advection of a cell-centred scalar q by face velocities U:
//   dq/dt = -(1/V) sum_d [ A_{d,+} U_{d,+} q_{d,+} - A_{d,-} U_{d,-} q_{d,-} ]
// with q at each face reconstructed from the upwind side. When the face velocities are discretely
// divergence-free (sum_faces A U = 0), a constant stays constant and, for the upwind and TVD
// reconstructions, forward Euler obeys a discrete maximum principle for
//   dt * (1/V) sum_faces max(0, -A U)_inflow <= 1  (upwind)   and  <= 1/2 (MUSCL, |s| <= 2 min).
// SSP-RK2 (Shu & Osher 1988) keeps that property as a convex combination of Euler steps.
// The bound is proved direction by direction, so it is exact for a uniform velocity (tested on
// the translated square). In a deforming flow the unsplit sum over directions loses it for the
// limiters that allow |s| up to 2 min(|a|, |b|) (van Leer, superbee): the vortex test measures an
// undershoot of ~1e-6 with van Leer, independent of dt; minmod and upwind stay bounded there.
// Volume fractions therefore need their own bounded transport (VOF/THINC), not this one alone.
//
// Face velocities live in cell-shaped fields: U_d(i, j, k) is the velocity on the low face of
// cell (i, j, k) in direction d, so the high face of cell i is U_d(i + 1). The scalar needs two
// ghost layers (MUSCL), the face fields one.

#include "core/field.hpp"
#include "core/grid.hpp"
#include "kernels/limiters.hpp"

namespace slurry {

enum class Reconstruction { upwind, minmod, van_leer, superbee, central };

// The value of q on the face between cells m and p = m + 1, seen from the upwind side;
// mm = m - 1 and pp = p + 1.
template <Reconstruction R>
inline double face_value(double qmm, double qm, double qp, double qpp, double u) noexcept {
  if constexpr (R == Reconstruction::central) {
    (void)qmm; (void)qpp; (void)u;
    return 0.5 * (qm + qp);
  } else if constexpr (R == Reconstruction::upwind) {
    (void)qmm; (void)qpp;
    return u >= 0.0 ? qm : qp;
  } else {
    auto slope = [](double a, double b) {
      if constexpr (R == Reconstruction::minmod) return limiter::minmod(a, b);
      else if constexpr (R == Reconstruction::van_leer) return limiter::van_leer(a, b);
      else return limiter::superbee(a, b);
    };
    return u >= 0.0 ? qm + 0.5 * slope(qm - qmm, qp - qm) : qp - 0.5 * slope(qp - qm, qpp - qp);
  }
}

// -(1/V) * net outflow of U q through the faces of cell (i, j, k).
template <Reconstruction R>
inline double advective_tendency(const Grid& g, ConstView q, ConstView ux, ConstView uy, ConstView uz,
                                 int i, int j, int k) noexcept {
  // x faces
  const double Ux_lo = ux(i, j, k), Ux_hi = ux(i + 1, j, k);
  const double fx_lo = Ux_lo * face_value<R>(q(i - 2, j, k), q(i - 1, j, k), q(i, j, k), q(i + 1, j, k), Ux_lo);
  const double fx_hi = Ux_hi * face_value<R>(q(i - 1, j, k), q(i, j, k), q(i + 1, j, k), q(i + 2, j, k), Ux_hi);
  double net = g.face_area(0, i + 1, j, k) * fx_hi - g.face_area(0, i, j, k) * fx_lo;
  // y faces
  const double Uy_lo = uy(i, j, k), Uy_hi = uy(i, j + 1, k);
  const double fy_lo = Uy_lo * face_value<R>(q(i, j - 2, k), q(i, j - 1, k), q(i, j, k), q(i, j + 1, k), Uy_lo);
  const double fy_hi = Uy_hi * face_value<R>(q(i, j - 1, k), q(i, j, k), q(i, j + 1, k), q(i, j + 2, k), Uy_hi);
  net += g.face_area(1, i, j + 1, k) * fy_hi - g.face_area(1, i, j, k) * fy_lo;
  if (g.dim == 3) {
    const double Uz_lo = uz(i, j, k), Uz_hi = uz(i, j, k + 1);
    const double fz_lo = Uz_lo * face_value<R>(q(i, j, k - 2), q(i, j, k - 1), q(i, j, k), q(i, j, k + 1), Uz_lo);
    const double fz_hi = Uz_hi * face_value<R>(q(i, j, k - 1), q(i, j, k), q(i, j, k + 1), q(i, j, k + 2), Uz_hi);
    net += g.face_area(2, i, j, k + 1) * fz_hi - g.face_area(2, i, j, k) * fz_lo;
  }
  return -net / g.cell_volume(i, j, k);
}

// The rate (1/s) whose inverse bounds the explicit step: total outflow fraction per unit time,
// (1/V) sum_faces max(0, A U_out). dt * rate <= 1 is the upwind CFL condition.
inline double outflow_rate(const Grid& g, ConstView ux, ConstView uy, ConstView uz, int i, int j, int k) noexcept {
  double out = g.face_area(0, i + 1, j, k) * (ux(i + 1, j, k) > 0 ? ux(i + 1, j, k) : 0.0) -
               g.face_area(0, i, j, k) * (ux(i, j, k) < 0 ? ux(i, j, k) : 0.0) +
               g.face_area(1, i, j + 1, k) * (uy(i, j + 1, k) > 0 ? uy(i, j + 1, k) : 0.0) -
               g.face_area(1, i, j, k) * (uy(i, j, k) < 0 ? uy(i, j, k) : 0.0);
  if (g.dim == 3)
    out += g.face_area(2, i, j, k + 1) * (uz(i, j, k + 1) > 0 ? uz(i, j, k + 1) : 0.0) -
           g.face_area(2, i, j, k) * (uz(i, j, k) < 0 ? uz(i, j, k) : 0.0);
  return out / g.cell_volume(i, j, k);
}

// The upwind mass flux of a face: u q with q from the side the velocity comes from (q_lo the
// low cell's value, q_hi the high cell's).
inline double upwind_flux(double u, double q_lo, double q_hi) noexcept { return u * (u >= 0.0 ? q_lo : q_hi); }

// What enters cell (i, j, k) through its faces with the face mass fluxes F (per area, on the low
// face of each cell): rate = sum_in A |F| / V [kg/(m^3 s)] and carried = the same sum weighted by
// the upwind neighbour's q. The implicit upwind update of a transported q then reads
//   (rho / dt + rate) q' = rho q / dt + carried,
// a convex combination, bounded at any density ratio.
struct Inflow {
  double rate, carried;
};
inline Inflow upwind_inflow(const Grid& g, const ConstView (&F)[3], ConstView q, int i, int j, int k) noexcept {
  const double V = g.cell_volume(i, j, k);
  Inflow in{0.0, 0.0};
  for (int d = 0; d < g.dim; ++d) {
    const int di = d == 0, dj = d == 1, dk = d == 2;
    const double flo = F[d](i, j, k), fhi = F[d](i + di, j + dj, k + dk);
    if (flo > 0) {
      const double w = g.face_area(d, i, j, k) * flo / V;
      in.rate += w;
      in.carried += w * q(i - di, j - dj, k - dk);
    }
    if (fhi < 0) {
      const double w = -g.face_area(d, i + di, j + dj, k + dk) * fhi / V;
      in.rate += w;
      in.carried += w * q(i + di, j + dj, k + dk);
    }
  }
  return in;
}

}  // namespace slurry
