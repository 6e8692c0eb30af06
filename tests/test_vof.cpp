// The bounded, conservative volume-fraction transport: THINC face fluxes (kernels/vof_kernels.hpp)
// and the split sweeps with the Weymouth-Yue correction (solvers/vof_advection.hpp), on Zalesak's
// slotted disk and against the unlimited central scheme on a step.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "kernels/vof_kernels.hpp"
#include "scene_helpers.hpp"

using namespace slurry;
using namespace slurry::test;

TEST_CASE("vof.thinc_flux_bounds_and_cell_average") {
  // The reconstruction integrates to alpha over its cell, and a swept strip never carries more
  // fluid or more air than the donor holds.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int n = 0; n < 20000; ++n) {
    const double a = U(rng), s = U(rng) < 0.5 ? -1.0 : 1.0, beta = 0.5 + 10 * U(rng);
    CHECK(vof::thinc_integral(a, s, beta, 0.0, 1.0) == doctest::Approx(a).epsilon(1e-11));
    const double c = U(rng), up = U(rng), down = U(rng);
    const double f = vof::thinc_face_flux(up, a, down, U(rng), 1.0, c, beta);
    CHECK(f >= std::max(0.0, c - (1.0 - a)) - 1e-15);
    CHECK(f <= std::min(c, a) + 1e-15);
  }
  // A half-full interface cell with the fluid on its downstream side gives more than the upwind
  // flux alpha c, with the fluid upstream less: the step stays sharp.
  CHECK(vof::thinc_face_flux(0.0, 0.5, 1.0, 1.0, 1.0, 0.25, 3.5) > 0.5 * 0.25);
  CHECK(vof::thinc_face_flux(1.0, 0.5, 0.0, 0.0, 1.0, 0.25, 3.5) < 0.5 * 0.25);
}

TEST_CASE("vof.zalesak_mass_bounds_shape") {
  // One revolution of the slotted disk: fluid volume conserved to 1e-12 relative, alpha in
  // [0, 1], the shape error reported at two resolutions and falling.
  const std::string scene = std::string(SLURRY_SOURCE_DIR) + "/scenes/zalesak.toml";
  std::vector<double> err;
  for (int n : {100, 200}) {
    const Ran r = run_file(scene, {"grid.n=[" + std::to_string(n) + "," + std::to_string(n) + "]", "output.interval=0"},
                           scratch_dir("zalesak").string());
    REQUIRE(r.outcome.code == exit_ok);
    CHECK(std::fabs(r.results.at("mass_change_relative")) < 1e-12);
    CHECK(r.results.at("c_min") >= -1e-15);
    CHECK(r.results.at("c_max") <= 1.0 + 1e-15);
    err.push_back(r.results.at("shape_error_area"));
    MESSAGE(n << "^2: shape error sum|c - c0| h^2 = " << r.results.at("shape_error_area") << " m^2 ("
              << r.results.at("shape_error_relative") << " of the disk's area), mass change "
              << r.results.at("mass_change_relative"));
  }
  CHECK(err[1] < err[0]);
}

TEST_CASE("vof.step_bounds_central_fails_tvd_and_vof_keep") {
  // A square step translated diagonally once round the periodic box: the unlimited central
  // scheme leaves [0, 1] (the weak method fails), the TVD limiters and THINC/VOF stay inside
  // (VOF also conserving the volume to round-off).
  auto run = [](const std::string& scheme) {
    return run_text(advect_base, {"advect.scheme=" + scheme, "grid.n=[64,64]", "advect.blob.amplitude=0", "advect.square.half_width=0.15",
                     "advect.square.center=[0.5,0.5]", "output.interval=0"},
                    scratch_dir("vof_step_" + scheme).string());
  };
  const Ran central = run("central");
  REQUIRE(central.outcome.code == exit_ok);
  MESSAGE("central: c in [" << central.results.at("c_min") << ", " << central.results.at("c_max") << "]");
  CHECK((central.results.at("c_min") < -1e-3 || central.results.at("c_max") > 1.0 + 1e-3));
  for (const std::string s : {"minmod", "van_leer", "superbee", "thinc"}) {
    const Ran r = run(s);
    REQUIRE(r.outcome.code == exit_ok);
    MESSAGE(s << ": c in [" << r.results.at("c_min") << ", " << r.results.at("c_max") << "], L1 error " << r.results.at("error_l1"));
    CHECK(r.results.at("c_min") >= -1e-12);
    CHECK(r.results.at("c_max") <= 1.0 + 1e-12);
    if (s == "thinc") CHECK(std::fabs(r.results.at("mass_change_relative")) < 1e-12);
  }
}
