#pragma once
// The closures of the chute's two-phase mixture (Papalexandris et al., seed 001 §3.1; DESIGN §4),
// one small pure function each, shared by every kernel that needs them. SI units throughout;
// equation numbers as in the paper.
//
//   (7)  Gamma_s = k2 rho_s phi_s                              configuration-stress coefficient
//   (14) mu_s = (mu_f mu^c) phi_s / (phi_c - phi_s)^2          granular viscosity (Krieger-Dougherty
//        term of Boyer et al.'s law; the paper sets phi_c = 1 to keep mu_s finite at phi_s = 0.7,
//        at the price of a bed that always creeps: no angle of repose)
//   (15) delta = phi_s 18 mu_f / d_p^2 Q(Re_p)                 interphase drag coefficient
//   (16) Q = 1 + 0.15 Re_p^0.687 (Re_p < 1000), 0.01833 Re_p   Rowe's correction
//   (17) Re_p = rho_f d_p |u_s - u_f| / mu_f                   particle Reynolds number

#include <cmath>

namespace slurry::chute {

struct Mixture {
  double rho_s = 2200.0;    // grain density [kg/m^3] (sand)
  double rho_f = 1000.0;    // fluid density [kg/m^3] (water)
  double mu_f = 1e-3;       // fluid viscosity [Pa s]
  double d_p = 1e-3;        // grain diameter [m]
  double k2 = 4e-5;         // configuration-stress constant of (7) [m^4/s^2]
  double mu_f_mu_c = 727.0; // the product mu_f mu^c of (14) [Pa s]
  double phi_c = 1.0;       // the packing fraction where (14) diverges [1] (the paper's 1; Boyer et al. 0.585)
};

// (7) [N]: Gamma_s grad(phi_s) (x) grad(phi_s) is a stress [Pa].
inline double configuration_coefficient(const Mixture& m, double phi_s) noexcept { return m.k2 * m.rho_s * phi_s; }

// (14) [Pa s], for 0 <= phi_s < phi_c.
inline double granular_viscosity(const Mixture& m, double phi_s) noexcept {
  const double gap = m.phi_c - phi_s;
  return m.mu_f_mu_c * phi_s / (gap * gap);
}

// (17) [1], for a slip speed |u_s - u_f| [m/s].
inline double particle_reynolds(const Mixture& m, double slip) noexcept { return m.rho_f * m.d_p * std::fabs(slip) / m.mu_f; }

// (16) [1]. (The two branches meet to 0.4 % at Re_p = 1000: 18.26 and 18.33.)
inline double rowe_correction(double re_p) noexcept {
  return re_p < 1000.0 ? 1.0 + 0.15 * std::pow(re_p, 0.687) : 0.01833 * re_p;
}

// (15) [kg/(m^3 s)]: the force density delta (u_f - u_s) the fluid exerts on the grains.
inline double drag_coefficient(const Mixture& m, double phi_s, double slip) noexcept {
  return phi_s * 18.0 * m.mu_f / (m.d_p * m.d_p) * rowe_correction(particle_reynolds(m, slip));
}

}  // namespace slurry::chute
