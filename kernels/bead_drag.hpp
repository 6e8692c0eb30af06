#pragma once
// The drag coefficient beta [kg/(m^3 s)] between beads and the liquid around them: the force per
// unit mixture volume on the beads is beta (u - v) (seed 000 §2.2; its law is not given there).
//
// Gidaspow (1994, "Multiphase Flow and Fluidization", ch. 5), the default of MFiX and of most
// two-fluid codes: with phi_b the beads' volume fraction and eps = 1 - phi_b the liquid's,
//   phi_b > 0.2 (Ergun 1952):  beta = 150 phi_b^2 mu_f / (eps d^2) + 1.75 phi_b rho_f |u - v| / d
//   phi_b <= 0.2 (Wen & Yu 1966): beta = 3/4 C_d phi_b eps rho_f |u - v| / d eps^-2.65,
//     C_d = 24 / Re (1 + 0.15 Re^0.687) for Re < 1000, 0.44 above, Re = eps rho_f |u - v| d / mu_f.
// The two branches do not meet at phi_b = 0.2 (Gidaspow's law jumps there by a factor of order
// one); that is the law as published. In the Stokes limit of Wen-Yu, beta = 18 mu_f phi_b
// eps^-2.65 / d^2: Stokes' drag on each bead times their number, hindered by eps^-2.65 (in batch
// settling, with the mixture's buoyancy, that is Richardson-Zaki's eps^4.65).

#include <algorithm>
#include <cmath>

namespace slurry::bead_drag {

enum class Law { gidaspow, wen_yu, ergun };

// The standard drag curve of a sphere (Schiller-Naumann, as Wen-Yu use it).
inline double sphere_cd(double Re) noexcept {
  if (!(Re > 0.0)) return 0.0;  // (only ever multiplied by Re)
  return Re < 1000.0 ? 24.0 / Re * (1.0 + 0.15 * std::pow(Re, 0.687)) : 0.44;
}

// Wen-Yu: Re C_d stays finite as the slip vanishes (24 (1 + 0.15 Re^0.687)).
inline double wen_yu(double phi_b, double rho_f, double mu_f, double d, double slip) noexcept {
  const double eps = 1.0 - phi_b;
  const double Re = eps * rho_f * slip * d / mu_f;
  const double re_cd = Re < 1000.0 ? 24.0 * (1.0 + 0.15 * std::pow(Re, 0.687)) : 0.44 * Re;
  // 3/4 C_d phi eps rho_f |w| / d eps^-2.65, with C_d rho_f |w| = Re C_d mu_f / (eps d).
  return 0.75 * re_cd * mu_f / (eps * d) * phi_b * eps / d * std::pow(eps, -2.65);
}

inline double ergun(double phi_b, double rho_f, double mu_f, double d, double slip) noexcept {
  const double eps = 1.0 - phi_b;
  return 150.0 * phi_b * phi_b * mu_f / (eps * d * d) + 1.75 * phi_b * rho_f * slip / d;
}

// beta for the beads' volume fraction phi_b [1] (0 <= phi_b < 1), the liquid's density rho_f
// [kg/m^3] and viscosity mu_f [Pa s], the bead diameter d [m] and the slip |u - v| [m/s].
inline double beta(Law law, double phi_b, double rho_f, double mu_f, double d, double slip) noexcept {
  phi_b = std::clamp(phi_b, 0.0, 0.99);  // (a bed's fraction stays below rho_cp / rho_bead < 1)
  slip = std::fabs(slip);
  switch (law) {
    case Law::wen_yu: return wen_yu(phi_b, rho_f, mu_f, d, slip);
    case Law::ergun: return ergun(phi_b, rho_f, mu_f, d, slip);
    case Law::gidaspow: break;
  }
  return phi_b > 0.2 ? ergun(phi_b, rho_f, mu_f, d, slip) : wen_yu(phi_b, rho_f, mu_f, d, slip);
}

}  // namespace slurry::bead_drag
