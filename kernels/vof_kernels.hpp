#pragma once
// THINC face fluxes of a volume fraction (Xiao, Honma & Kono 2005, "A simple algebraic interface
// capturing scheme using hyperbolic tangent function"), one direction at a time.
//
// Inside a donor cell that holds an interface (eps < alpha < 1 - eps, and alpha monotone across
// its neighbours), alpha is reconstructed as a smoothed step in the cell's local coordinate
// X in [0, 1]:
//   H(X) = 1/2 (1 + s tanh(beta (X - X0))),   s = sign(alpha_down - alpha_up),
// with X0 chosen so that the cell average of H is alpha (closed form below) and beta the
// steepness (3.5: the interface spreads over about two cells and stays there). The volume that
// crosses a face in one sweep is the integral of H over the swept strip of width c = |U| dt / h
// next to that face, so that
//   0 <= flux <= min(c, alpha)   and   0 <= c - flux <= min(c, 1 - alpha)
// (H lies in [0, 1] and integrates to alpha over the cell): the donor never gives more fluid or
// more air than it holds. Elsewhere the flux is the upwind one, alpha_donor * c. This is what
// makes the split scheme of solvers/vof_advection.hpp bounded for c <= 1/2.

#include <algorithm>
#include <cmath>

namespace slurry::vof {

constexpr double interface_eps = 1e-12;

// log(cosh(x)), without overflow for large |x|.
inline double log_cosh(double x) noexcept {
  const double a = std::fabs(x);
  return a + std::log1p(std::exp(-2.0 * a)) - 0.6931471805599453;
}

// The fraction of the swept strip [X_a, X_b] (in [0, 1], a < b) of a THINC cell that is fluid,
// times the strip width: the integral of H over it.
inline double thinc_integral(double alpha, double s, double beta, double Xa, double Xb) noexcept {
  // Cell-average condition: (s / (2 beta)) log(cosh(beta (1 - X0)) / cosh(beta X0)) = alpha - 1/2,
  // solved for y = exp(2 beta X0): y = (e^beta - R) / (R - e^-beta), R = exp(2 beta s (alpha - 1/2)).
  const double R = std::exp(2.0 * beta * s * (alpha - 0.5));
  const double X0 = std::log((std::exp(beta) - R) / (R - std::exp(-beta))) / (2.0 * beta);
  return 0.5 * (Xb - Xa) + s / (2.0 * beta) * (log_cosh(beta * (Xb - X0)) - log_cosh(beta * (Xa - X0)));
}

// Volume fraction carried through the face between cells m and p = m + 1 in one sweep, per unit
// face area and per cell width: the returned F is such that the donor loses F * h of fluid per
// unit area. u is the face velocity, c = |u| dt / h <= 1. mm = m - 1, pp = p + 1.
inline double thinc_face_flux(double amm, double am, double ap, double app, double u, double c, double beta) noexcept {
  const bool from_m = u >= 0.0;
  const double a = from_m ? am : ap;                 // donor
  const double up = from_m ? amm : app;              // upwind of the donor
  const double down = from_m ? ap : am;              // downwind of the donor
  if (a <= interface_eps || a >= 1.0 - interface_eps || (down - a) * (a - up) <= 0.0) return a * c;
  // s orients H along increasing X of the donor's own coordinate (X grows towards p).
  const double s = from_m ? (down > up ? 1.0 : -1.0) : (up > down ? 1.0 : -1.0);
  const double f = from_m ? thinc_integral(a, s, beta, 1.0 - c, 1.0) : thinc_integral(a, s, beta, 0.0, c);
  // Rounding can leave f a hair outside its bounds; the bounds are the scheme's guarantee.
  return std::clamp(f, std::max(0.0, c - (1.0 - a)), std::min(c, a));
}

}  // namespace slurry::vof
