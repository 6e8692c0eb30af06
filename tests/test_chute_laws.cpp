// The chute's closures (kernels/chute_laws.hpp) against values computed by hand from the paper's
// equations (7), (14)-(17) with its parameters (seed 001 §3.1).
#include <doctest/doctest.h>

#include "approx.hpp"

#include "kernels/chute_laws.hpp"

using namespace slurry;

TEST_CASE("chute.laws_configuration_coefficient") {
  const chute::Mixture m;
  // (7): 4e-5 m^4/s^2 x 2200 kg/m^3 x 0.5 = 0.044 N; linear in phi_s, 0 in clear water.
  CHECK(chute::configuration_coefficient(m, 0.5) == test::near(0.044).epsilon(1e-14));
  CHECK(chute::configuration_coefficient(m, 0.0) == 0.0);
  chute::Mixture stiff = m;
  stiff.k2 = 1e-1;
  CHECK(chute::configuration_coefficient(stiff, 0.7) == test::near(0.1 * 2200 * 0.7).epsilon(1e-14));
}

TEST_CASE("chute.laws_granular_viscosity") {
  chute::Mixture m;
  // (14) with the paper's phi_c = 1 at the bed's 0.7: 727 x 0.7 / 0.3^2 = 5654.44 Pa s.
  CHECK(chute::granular_viscosity(m, 0.7) == test::near(5654.444444444444).epsilon(1e-12));
  CHECK(chute::granular_viscosity(m, 0.0) == 0.0);
  // Boyer et al.'s phi_c = 0.585: at 0.5, 727 x 0.5 / 0.085^2 = 50311.4 Pa s; it diverges as
  // (phi_c - phi_s)^-2 (halving the gap quadruples the viscosity, less the phi_s factor's change).
  m.phi_c = 0.585;
  CHECK(chute::granular_viscosity(m, 0.5) == test::near(50311.4186851211).epsilon(1e-12));
  const double a = chute::granular_viscosity(m, 0.585 - 0.02), b = chute::granular_viscosity(m, 0.585 - 0.01);
  CHECK(b / a == test::near(4.0 * 0.575 / 0.565).epsilon(1e-12));
}

TEST_CASE("chute.laws_rowe_drag") {
  const chute::Mixture m;
  // (17): a slip of 1 cm/s on 1 mm grains in water is Re_p = 10, of either sign.
  CHECK(chute::particle_reynolds(m, 0.01) == test::near(10.0).epsilon(1e-14));
  CHECK(chute::particle_reynolds(m, -0.01) == test::near(10.0).epsilon(1e-14));
  // (16): Stokes at Re_p = 0; 1 + 0.15 x 10^0.687 = 1.72961; the branches at Re_p = 1000.
  CHECK(chute::rowe_correction(0.0) == 1.0);
  CHECK(chute::rowe_correction(10.0) == test::near(1.7296108085371924).epsilon(1e-12));
  CHECK(chute::rowe_correction(999.9) == test::near(18.26081991580559).epsilon(1e-12));
  CHECK(chute::rowe_correction(1000.0) == test::near(18.33).epsilon(1e-12));
  CHECK(chute::rowe_correction(2000.0) == test::near(36.66).epsilon(1e-12));
  // (15): the bed at phi_s = 0.7: 0.7 x 18 x 1e-3 / (1e-3)^2 = 12600 kg/(m^3 s) at rest, times
  // Q(10) at a 1 cm/s slip = 21793.1; nothing in clear water.
  CHECK(chute::drag_coefficient(m, 0.7, 0.0) == test::near(12600.0).epsilon(1e-12));
  CHECK(chute::drag_coefficient(m, 0.7, 0.01) == test::near(21793.096187568623).epsilon(1e-12));
  CHECK(chute::drag_coefficient(m, 0.0, 0.01) == 0.0);
}
