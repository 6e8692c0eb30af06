// The Latz-Schmidt constitutive laws (kernels/granular_laws.hpp) against their defining formulas,
// their derivatives, the steady-shear consequences derived in the header, and the kinetic-theory
// mapping from bead data.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "kernels/granular_laws.hpp"

using namespace slurry;
using namespace slurry::granular;

namespace {
// ZrO2-like beads in bulk units: close packing 0.64 of 6000 kg/m^3, cross-over at 0.5 of it.
Material beads() {
  Material m;
  m.rho_cp = 3840;
  m.rho_co = 3000;
  m.T_o = 1e-3;
  m.eta0 = 0.4;
  m.zeta0 = 0.6;
  m.lambda0 = 1.5;
  m.eps0 = 2e-7;
  return m;
}
}  // namespace

TEST_CASE("granular.laws_G_and_pressure") {
  const Material m = beads();
  CHECK(G(0.0, m.rho_cp) == 1.0);
  CHECK(G(0.5 * m.rho_cp, m.rho_cp) == test::near(2.0));
  CHECK(std::isinf(G(m.rho_cp, m.rho_cp)));
  CHECK(std::isinf(G(1.1 * m.rho_cp, m.rho_cp)));
  // At or above close packing every law says +infinity (never NaN), also at T = 0.
  for (double T : {0.0, 0.01}) {
    CHECK(std::isinf(kinetic_pressure(m, m.rho_cp, T)));
    CHECK(std::isinf(pressure(m, m.rho_cp, T)));
    CHECK(std::isinf(pressure_density_derivative(m, m.rho_cp, T)));
    CHECK(std::isinf(dense_factor(m, m.rho_cp, T)));
    const Transport t = transport(m, m.rho_cp, T);
    CHECK((std::isinf(t.eta) && std::isinf(t.zeta) && std::isinf(t.lambda) && std::isinf(t.eps)));
  }
  // P_K = T rho G; P_Y vanishes up to rho_co and grows continuously from it.
  CHECK(kinetic_pressure(m, 1920, 0.01) == test::near(0.01 * 1920 * 2.0));
  CHECK(yield_pressure(m, 2999) == 0.0);
  CHECK(yield_pressure(m, m.rho_co) == 0.0);
  CHECK(yield_pressure(m, m.rho_co + 1e-6) < 1e-7);
  CHECK(yield_pressure(m, 3500) == test::near(1e-3 * 500 / (1 - 3500.0 / 3840)));
  // A packing at rest (T = 0) above rho_co still carries a pressure; below it none.
  CHECK(pressure(m, 3500, 0.0) > 0.0);
  CHECK(pressure(m, 2500, 0.0) == 0.0);
}

TEST_CASE("granular.laws_pressure_derivative_matches_finite_differences") {
  const Material m = beads();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int n = 0; n < 2000; ++n) {
    const double rho = 10 + (m.rho_cp - 60) * U(rng), T = 1e-6 + 0.1 * U(rng);
    if (std::fabs(rho - m.rho_co) < 1.0) continue;  // the kink at rho_co
    const double h = 1e-4 * std::min({rho, m.rho_cp - rho, std::fabs(rho - m.rho_co)});  // within the smooth piece
    const double fd = (pressure(m, rho + h, T) - pressure(m, rho - h, T)) / (2 * h);
    CHECK(pressure_density_derivative(m, rho, T) == test::near(fd).epsilon(1e-5));
  }
}

TEST_CASE("granular.laws_transport_is_kinetic_times_dense_factor") {
  const Material m = beads();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int dense = 0;
  for (int n = 0; n < 2000; ++n) {
    const double rho = 1 + (m.rho_cp - 10) * U(rng), T = 1e-8 + 0.1 * U(rng);
    const double g = G(rho, m.rho_cp), sT = std::sqrt(T), F = dense_factor(m, rho, T);
    if (rho > m.rho_co) ++dense;
    CHECK(F == test::near(1.0 + yield_pressure(m, rho) / kinetic_pressure(m, rho, T)).epsilon(1e-12));
    const Transport t = transport(m, rho, T);
    CHECK(t.eta == test::near(m.eta0 * sT * g * F).epsilon(1e-12));
    CHECK(t.zeta == test::near(m.zeta0 * sT * g * F).epsilon(1e-12));
    CHECK(t.lambda == test::near(m.lambda0 * sT * g * F).epsilon(1e-12));
    CHECK(t.eps == test::near(m.eps0 * sT * rho * rho * g * F).epsilon(1e-12));
    CHECK(pressure(m, rho, T) == test::near(kinetic_pressure(m, rho, T) * F).epsilon(1e-12));
  }
  CHECK(dense > 200);
  // Below rho_co nothing is left at T = 0; above it the viscosity diverges (the plastic limit).
  CHECK(transport(m, 2000, 0.0).eta == 0.0);
  CHECK(std::isinf(transport(m, 3500, 0.0).eta));
  CHECK(transport(m, 3500, 1e-12).eta / transport(m, 3500, 1e-10).eta == test::near(10.0).epsilon(1e-3));  // ~ 1/sqrt(T)
}

TEST_CASE("granular.laws_steady_shear_friction_and_bagnold") {
  // The header's derivation, checked against the laws themselves: at T = steady_shear_temperature
  // the shear heating 2/3 eta gamma^2 balances the dissipation rho eps T, and tau / P = eta gamma
  // / P equals sqrt(3 eta0 eps0 rho / 2) in both regimes at every rate.
  const Material m = beads();
  for (double rho : {500.0, 2000.0, 2999.0, 3200.0, 3700.0}) {
    for (double gamma : {0.1, 10.0, 1000.0}) {
      const double T = steady_shear_temperature(m, rho, gamma);
      const Transport t = transport(m, rho, T);
      CAPTURE(rho);
      CAPTURE(gamma);
      CHECK(2.0 / 3.0 * t.eta * gamma * gamma == test::near(rho * t.eps * T).epsilon(1e-12));
      CHECK(t.eta * gamma / pressure(m, rho, T) == test::near(steady_shear_friction(m, rho)).epsilon(1e-12));
      // Bagnold: the kinetic pressure grows as the square of the rate.
      CHECK(kinetic_pressure(m, rho, steady_shear_temperature(m, rho, 2 * gamma)) ==
            test::near(4 * kinetic_pressure(m, rho, T)).epsilon(1e-12));
    }
  }
  CHECK(steady_shear_friction(m, 3000) == test::near(std::sqrt(1.5 * 0.4 * 2e-7 * 3000)));
}

TEST_CASE("granular.laws_homogeneous_cooling_is_the_ode_solution") {
  // dT/dt = -eps(rho, T) T integrated by RK4 with 1e5 steps against the closed form, in the
  // kinetic regime (Haff: T ~ t^-2 at late times) and in the dense one (T reaches 0 at a finite
  // time and stays there).
  const Material m = beads();
  for (double rho : {1500.0, 3500.0}) {
    CAPTURE(rho);
    const double T0 = 0.01;
    auto rate = [&](double T) { return -transport(m, rho, std::max(T, 0.0)).eps * std::max(T, 0.0); };
    const double t_end = rho > m.rho_co ? 0.9 * 2 * std::atan(std::sqrt(T0 / (m.T_o * (rho - m.rho_co) / rho))) /
                                              (m.eps0 * rho * rho * G(rho, m.rho_cp) * std::sqrt(m.T_o * (rho - m.rho_co) / rho))
                                        : 50.0;
    const int n = 100000;
    const double dt = t_end / n;
    double T = T0, worst = 0.0;
    for (int k = 0; k < n; ++k) {
      const double k1 = rate(T), k2 = rate(T + 0.5 * dt * k1), k3 = rate(T + 0.5 * dt * k2), k4 = rate(T + dt * k3);
      T += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      const double exact = homogeneous_cooling_temperature(m, rho, T0, (k + 1) * dt);
      worst = std::max(worst, std::fabs(T - exact) / T0);
    }
    MESSAGE("rho " << rho << ": T(" << t_end << " s) = " << T << " (T0 = " << T0 << "), worst |RK4 - exact| / T0 = " << worst);
    CHECK(worst < 1e-9);
    CHECK(T < 0.5 * T0);  // it did cool
  }
  // Haff's law at late times: T ~ (2 / (c t))^2 whatever T0.
  const double rho = 1500, c = m.eps0 * rho * rho * G(rho, m.rho_cp), t = 1e6;
  CHECK(homogeneous_cooling_temperature(m, rho, 1.0, t) == test::near(4 / (c * c * t * t)).epsilon(1e-3));
  // Dense: frozen after the finite time.
  CHECK(homogeneous_cooling_temperature(m, 3500, 0.01, 1e9) == 0.0);
}

TEST_CASE("granular.laws_kinetic_theory_mapping") {
  // 0.8 mm beads of 6000 kg/m^3, e = 0.9, matched at 0.55 solid fraction.
  const double d = 8e-4, rho_s = 6000, e = 0.9, rho_ref = 0.55 * rho_s;
  const Material m = kinetic_theory(d, rho_s, e, rho_ref, 0.64 * rho_s, 0.5 * rho_s, 1e-4);
  const double pi = 3.14159265358979323846, mass = rho_s * pi * d * d * d / 6, T = 0.01;
  // Dilute Chapman-Enskog viscosity and conductivity (G -> 1 as rho -> 0), per the header.
  CHECK(m.eta0 * std::sqrt(T) == test::near(5 * mass * std::sqrt(T / pi) / (16 * d * d)).epsilon(1e-12));
  CHECK(m.lambda0 * std::sqrt(T) == test::near(75 * mass * std::sqrt(T / pi) / (64 * d * d)).epsilon(1e-12));
  // Jenkins-Savage dissipation at rho_ref (kinetic regime, G as g0): 3/2 rho eps T.
  const Material kinetic_only = [&] { Material k = m; k.rho_co = k.rho_cp; return k; }();
  const double nu = rho_ref / rho_s, g0 = G(rho_ref, m.rho_cp);
  CHECK(1.5 * rho_ref * transport(kinetic_only, rho_ref, T).eps * T ==
        test::near(12 * (1 - e * e) * nu * nu * rho_s * g0 * std::pow(T, 1.5) / (d * std::sqrt(pi))).epsilon(1e-12));
  // Lun et al.'s bulk viscosity at rho_ref.
  CHECK(transport(kinetic_only, rho_ref, T).zeta ==
        test::near(4.0 / 3.0 * nu * nu * rho_s * d * g0 * (1 + e) * std::sqrt(T / pi)).epsilon(1e-12));
  // The friction of steady shear at rho_ref: sqrt(5 (1 - e^2) / 8) = 0.345 for e = 0.9.
  CHECK(steady_shear_friction(m, rho_ref) == test::near(std::sqrt(5 * (1 - e * e) / 8)).epsilon(1e-12));
}
