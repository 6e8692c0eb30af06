#pragma once
// Bell-Colella-Glaz time-centred edge states (Bell, Colella & Glaz 1989, J. Comput. Phys. 85,
// 257): the value of q on a face at t^{n+1/2} by a Taylor series in space and time from the cell
// on either side, with limited slopes along the normal, upwinded transverse derivatives and the
// forcing f. For a field linear in space advected by a uniform velocity with no forcing, the
// series is exact: the state is q(x_face - u dt / 2) (tests/test_kernels.cpp).

#include "core/field.hpp"
#include "core/grid.hpp"
#include "kernels/advection_kernels.hpp"
#include "kernels/limiters.hpp"

namespace slurry::bcg {

// The time-centred state of q on the face between cells lo and hi = lo + e_d, seen from cell c
// (c = lo: the state at its high side; c = hi: at its low side). vel[e] are the cell velocity
// components (ghosts filled), f the forcing of q.
struct EdgeState {
  Grid g;
  ConstView q, f;
  ConstView vel[3];
  double dt;
  Reconstruction slopes;  // minmod, van_leer, superbee; central: unlimited; upwind: none

  double slope(double a, double b) const {
    switch (slopes) {
      case Reconstruction::upwind: return 0.0;
      case Reconstruction::minmod: return limiter::minmod(a, b);
      case Reconstruction::superbee: return limiter::superbee(a, b);
      case Reconstruction::central: return 0.5 * (a + b);
      case Reconstruction::van_leer: break;
    }
    return limiter::van_leer(a, b);
  }

  double at(int d, int ci, int cj, int ck, bool high_side) const {
    const int di = d == 0, dj = d == 1, dk = d == 2;
    const double qc = q(ci, cj, ck);
    const double slope = this->slope(qc - q(ci - di, cj - dj, ck - dk), q(ci + di, cj + dj, ck + dk) - qc);
    const double un = vel[d](ci, cj, ck);
    double s = high_side ? qc + 0.5 * (1.0 - un * dt / g.h[d]) * slope : qc - 0.5 * (1.0 + un * dt / g.h[d]) * slope;
    for (int e = 0; e < g.dim; ++e) {
      if (e == d) continue;
      const int ei = e == 0, ej = e == 1, ek = e == 2;
      const double ue = vel[e](ci, cj, ck);
      const double dq = ue >= 0.0 ? qc - q(ci - ei, cj - ej, ck - ek) : q(ci + ei, cj + ej, ck + ek) - qc;
      s -= 0.5 * dt * ue * dq / g.h[e];
    }
    return s + 0.5 * dt * f(ci, cj, ck);
  }

  // The upwinded state on the low face of cell (i, j, k) in direction d for face velocity U.
  double upwind(int d, int i, int j, int k, double U) const {
    const int di = d == 0, dj = d == 1, dk = d == 2;
    const double from_lo = at(d, i - di, j - dj, k - dk, true), from_hi = at(d, i, j, k, false);
    return U > 0.0 ? from_lo : U < 0.0 ? from_hi : 0.5 * (from_lo + from_hi);
  }
};


}  // namespace slurry::bcg
