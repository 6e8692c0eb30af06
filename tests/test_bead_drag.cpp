// The beads' drag law (kernels/bead_drag.hpp): Gidaspow's Ergun and Wen-Yu branches against the
// formulas written out here by hand, their limits, and the switch at a bead fraction of 0.2.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>

#include "kernels/bead_drag.hpp"

using namespace slurry;

TEST_CASE("mill.drag_law_gidaspow_branches_and_limits") {
  const double d = 0.8e-3, rho_f = 1700, mu_f = 0.02;  // the mill's ZrO2 beads in the TiO2 suspension
  // Ergun at phi_b = 0.6, slip 0.01 m/s: 150 * 0.36 * 0.02 / (0.4 * 6.4e-7) + 1.75 * 0.6 * 1700 * 0.01 / 8e-4.
  const double ergun = 150.0 * 0.36 * 0.02 / (0.4 * 6.4e-7) + 1.75 * 0.6 * 1700 * 0.01 / 8e-4;
  CHECK(bead_drag::beta(bead_drag::Law::gidaspow, 0.6, rho_f, mu_f, d, 0.01) == test::near(ergun).epsilon(1e-14));
  CHECK(bead_drag::beta(bead_drag::Law::ergun, 0.6, rho_f, mu_f, d, -0.01) == test::near(ergun).epsilon(1e-14));
  // Wen-Yu at phi_b = 0.1, slip 0.05 m/s: Re = 0.9 * 1700 * 0.05 * 8e-4 / 0.02 = 3.06.
  const double Re = 0.9 * 1700 * 0.05 * 8e-4 / 0.02;
  const double cd = 24.0 / Re * (1.0 + 0.15 * std::pow(Re, 0.687));
  const double wy = 0.75 * cd * 0.1 * 0.9 * 1700 * 0.05 / 8e-4 * std::pow(0.9, -2.65);
  CHECK(bead_drag::beta(bead_drag::Law::gidaspow, 0.1, rho_f, mu_f, d, 0.05) == test::near(wy).epsilon(1e-13));
  CHECK(bead_drag::sphere_cd(Re) == test::near(cd).epsilon(1e-14));
  CHECK(bead_drag::sphere_cd(2000.0) == 0.44);
  // The Stokes limit: 18 mu phi eps^-2.65 / d^2, Stokes' drag on each of the phi / (pi d^3 / 6) beads.
  const double stokes = 18.0 * mu_f * 0.01 * std::pow(0.99, -2.65) / (d * d);
  CHECK(bead_drag::beta(bead_drag::Law::wen_yu, 0.01, rho_f, mu_f, d, 1e-12) == test::near(stokes).epsilon(1e-7));  // (0.15 Re^0.687 = 1.5e-8)
  // The switch: Wen-Yu at 0.2, Ergun just above.
  CHECK(bead_drag::beta(bead_drag::Law::gidaspow, 0.2, rho_f, mu_f, d, 0.01) ==
        test::near(bead_drag::wen_yu(0.2, rho_f, mu_f, d, 0.01)).epsilon(1e-15));
  CHECK(bead_drag::beta(bead_drag::Law::gidaspow, 0.2001, rho_f, mu_f, d, 0.01) ==
        test::near(bead_drag::ergun(0.2001, rho_f, mu_f, d, 0.01)).epsilon(1e-15));
  // Wen-Yu above Re = 1000: C_d = 0.44 (slip 20 m/s: Re = 0.9 * 1700 * 20 * 8e-4 / 0.02 = 1224).
  const double fast = 0.75 * 0.44 * 0.1 * 0.9 * 1700 * 20.0 / 8e-4 * std::pow(0.9, -2.65);
  CHECK(bead_drag::beta(bead_drag::Law::gidaspow, 0.1, rho_f, mu_f, d, 20.0) == test::near(fast).epsilon(1e-13));
  // No beads, no drag.
  CHECK(bead_drag::beta(bead_drag::Law::gidaspow, 0.0, rho_f, mu_f, d, 0.01) == 0.0);
}
