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

}  // namespace slurry::drag
