#pragma once
// Interphase drag between two momentum phases in one cell (DESIGN §3: implicit, pointwise, never
// explicit by default: drag time scales are far below advective ones).
//
// Over a step dt with the drag coefficient delta [kg/(m^3 s)] held at its start-of-step value,
//    m_s du_s/dt = delta (u_f - u_s),      m_f du_f/dt = delta (u_s - u_f)
// (m = the phase's mass per mixture volume, phi_s rho_s and phi_f rho_f [kg/m^3]) conserves the
// mixture momentum m_s u_s + m_f u_f and relaxes the slip w = u_s - u_f as
//    dw/dt = -k w,    k = delta (1/m_s + 1/m_f) = delta (m_s + m_f) / (m_s m_f)   [1/s].
// The 2x2 system is solved exactly, not by a backward-Euler step: w(dt) = w(0) exp(-k dt), so the
// result is the ODE's for any k dt (1e-3 or 1e6 alike), never overshoots (the slip keeps its
// sign and shrinks), and reaches the common velocity in the stiff limit. Backward Euler would give
// w / (1 + k dt): also stable, but first order and 37 % off at k dt = 1.
//
// A velocity-dependent law (Rowe's Q(Re_p) through |u_s - u_f|) is evaluated by the caller at the
// start of the step and frozen over it: that is the only approximation here.

#include <cmath>

namespace slurry::drag {

struct Pair {
  double us, uf;   // [m/s]
};

// The two velocities after dt [s] of drag alone, for one velocity component. m_s, m_f >= 0 with
// m_s + m_f > 0 (a phase of zero mass takes the other's velocity); delta >= 0.
inline Pair exchange(double us, double uf, double m_s, double m_f, double delta, double dt) noexcept {
  if (!(delta > 0.0) || !(dt > 0.0)) return {us, uf};
  const double M = m_s + m_f;
  const double mean = (m_s * us + m_f * uf) / M;   // conserved
  // exp(-k dt) with k = delta M / (m_s m_f); a phase of zero mass makes it exp(-inf) = 0.
  const double decay = (m_s > 0.0 && m_f > 0.0) ? std::exp(-delta * dt * M / (m_s * m_f)) : 0.0;
  const double w = (us - uf) * decay;
  // u_s = mean + m_f w / M, u_f = mean - m_s w / M: the slip w about the conserved mean.
  return {mean + m_f / M * w, mean - m_s / M * w};
}

// (1 - exp(-x)) / x for x >= 0 (1 at 0, 0 at infinity): the fraction of a constant force's
// impulse that survives a relaxation of rate k over dt = x / k.
inline double relaxed_fraction(double x) noexcept { return x > 1e-12 ? -std::expm1(-x) / x : 1.0 - 0.5 * x; }

// The exact solution over dt of the drag pair with a constant acceleration on each phase (their
// other forces, taken from each phase's own predictor: a_s = (u_s* - u_s^n) / dt),
//    du_s/dt = a_s + delta (u_f - u_s) / m_s,      du_f/dt = a_f + delta (u_s - u_f) / m_f.
// The mixture's mean moves with (m_s a_s + m_f a_f) / M; the slip w relaxes towards the
// terminal slip (a_s - a_f) / k,
//    w(dt) = w0 exp(-k dt) + (a_s - a_f) dt (1 - exp(-k dt)) / (k dt),
// so that a force balanced by drag (a bed through which liquid is pushed, a settling cloud)
// gives the drag law's slip for any k dt: splitting the force off and relaxing after it, as
// exchange() alone would, gives a slip that grows with exp(k dt). a_s = a_f = 0 is exchange().
inline Pair exchange_forced(double us, double uf, double as, double af, double m_s, double m_f, double delta,
                            double dt) noexcept {
  const double M = m_s + m_f;
  const double mean = (m_s * (us + dt * as) + m_f * (uf + dt * af)) / M;
  double w;
  if (!(delta > 0.0) || !(dt > 0.0)) {
    w = (us + dt * as) - (uf + dt * af);
  } else if (m_s > 0.0 && m_f > 0.0) {
    const double x = delta * dt * M / (m_s * m_f);
    w = (us - uf) * std::exp(-x) + (as - af) * dt * relaxed_fraction(x);
  } else {
    w = 0.0;  // a phase of zero mass moves with the other
  }
  return {mean + m_f / M * w, mean - m_s / M * w};
}

// How a constant acceleration a applied to the fluid alone (a pressure correction) moves each
// phase over dt with the drag pair: du_f = a dt fluid, du_s = a dt solid.
struct Response {
  double fluid, solid;  // [1]
};
inline Response fluid_force_response(double m_s, double m_f, double delta, double dt) noexcept {
  const double M = m_s + m_f;
  if (!(delta > 0.0) || !(dt > 0.0) || !(m_f > 0.0)) return {1.0, 0.0};
  if (!(m_s > 0.0)) return {1.0, 0.0};
  const double q = relaxed_fraction(delta * dt * M / (m_s * m_f));
  return {m_f / M + m_s / M * q, m_f / M * (1.0 - q)};
}

// The energy the drag dissipates over dt [J/m^3] on that path: the integral of delta w(t)^2,
// w(t) = w0 exp(-k t) + (a_s - a_f) t (1 - exp(-k t)) / (k t). In closed form where k dt > 0.01
// (where the terminal slip (a_s - a_f) / k is not a difference of large numbers), by four-point
// Gauss-Legendre below (w^2 is then a polynomial to 1e-8).
inline double dissipated(double us, double uf, double as, double af, double m_s, double m_f, double delta, double dt) noexcept {
  if (!(delta > 0.0) || !(dt > 0.0) || !(m_s > 0.0) || !(m_f > 0.0)) return 0.0;
  const double k = delta * (m_s + m_f) / (m_s * m_f), x = k * dt;
  const double w0 = us - uf, da = as - af;
  if (x > 1e-2) {
    const double winf = da / k, c = w0 - winf;
    return delta * dt * (winf * winf + 2.0 * winf * c * relaxed_fraction(x) + c * c * relaxed_fraction(2.0 * x));
  }
  static constexpr double node[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  static constexpr double weight[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  double sum = 0.0;
  for (int q = 0; q < 4; ++q) {
    const double t = 0.5 * dt * (1.0 + node[q]);
    const double w = w0 * std::exp(-k * t) + da * t * relaxed_fraction(k * t);
    sum += weight[q] * w * w;
  }
  return delta * 0.5 * dt * sum;
}

}  // namespace slurry::drag
