// The bounded, conservative volume-fraction transport: THINC face fluxes (kernels/vof_kernels.hpp)
// and the split sweeps with the Weymouth-Yue correction (solvers/vof_advection.hpp), on Zalesak's
// slotted disk and against the unlimited central scheme on a step.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>
#include <random>

#include "kernels/vof_kernels.hpp"
#include "scene_helpers.hpp"

using namespace slurry;
using namespace slurry::test;

TEST_CASE("vof.thinc_flux_bounds_and_cell_average") {
  // The reconstruction integrates to alpha over its cell, and the exact swept volume (before the
  // kernel's clamp) never carries more fluid or more air than the donor holds: the clamp only
  // removes rounding. Random donors, both flow directions, interface and upwind cells alike.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int interface_cases = 0;
  double worst = 0.0;  // the largest step outside the bounds, before clamping
  for (int n = 0; n < 20000; ++n) {
    const double a = U(rng), s = U(rng) < 0.5 ? -1.0 : 1.0, beta = 0.01 + 10 * U(rng);
    CHECK(vof::thinc_integral(a, s, beta, 0.0, 1.0) == test::near(a).epsilon(1e-11));
    const double c = 0.5 * U(rng), up = U(rng), down = U(rng), u = U(rng) < 0.5 ? 1.0 : -1.0;
    // The donor is am for u > 0 and ap for u < 0; up/down its upwind and downwind neighbours.
    const double f = u > 0 ? vof::thinc_swept_volume(up, a, down, 0.0, u, c, beta)
                           : vof::thinc_swept_volume(0.0, down, a, up, u, c, beta);
    if (vof::thinc_active(up, a, down)) ++interface_cases;
    worst = std::max({worst, std::max(0.0, c - (1.0 - a)) - f, f - std::min(c, a)});
  }
  MESSAGE("unclamped swept volume outside its bounds by at most " << worst << " (" << interface_cases
                                                                  << " THINC cells of 20000)");
  CHECK(interface_cases > 5000);
  CHECK(worst < 1e-14);
  // A half-full interface cell with the fluid on its downstream side gives more than the upwind
  // flux alpha c, with the fluid upstream less: the step stays sharp.
  CHECK(vof::thinc_face_flux(0.0, 0.5, 1.0, 1.0, 1.0, 0.25, 3.5) > 0.5 * 0.25);
  CHECK(vof::thinc_face_flux(1.0, 0.5, 0.0, 0.0, 1.0, 0.25, 3.5) < 0.5 * 0.25);
}

TEST_CASE("vof.slope_weighting_follows_the_normal") {
  // Youngs' gradient of a linear alpha is exact; the steepness along d is beta |n_d| + 0.01.
  const double h[3] = {0.5, 0.25, 2.0};
  const double G[3] = {0.3, -0.4, 1.2};
  for (int dim : {2, 3}) {
    auto at = [&](int i, int j, int k) { return G[0] * i * h[0] + G[1] * j * h[1] + (dim == 3 ? G[2] * k * h[2] : 0.0); };
    double n[3];
    vof::youngs_gradient(at, dim, h, n);
    const double w = dim == 3 ? 32.0 : 8.0;  // the sum of the weights times the 2 of the central difference
    for (int d = 0; d < 3; ++d) CHECK(n[d] == test::near(d < dim ? w * G[d] : 0.0).epsilon(1e-13));
  }
  const double aligned[3] = {2.0, 0.0, 0.0}, diagonal[3] = {1.0, -1.0, 0.0}, none[3] = {0.0, 0.0, 0.0};
  CHECK(vof::slope_weighted_beta(3.5, aligned, 0) == test::near(3.51));
  CHECK(vof::slope_weighted_beta(3.5, aligned, 1) == test::near(0.01));
  CHECK(vof::slope_weighted_beta(3.5, diagonal, 1) == test::near(3.5 / std::sqrt(2.0) + 0.01));
  CHECK(vof::slope_weighted_beta(3.5, none, 0) == 3.5);
}

TEST_CASE("vof.zalesak_mass_bounds_shape") {
  // Zalesak's slotted disk (radius 0.15 about (0.5, 0.75), slot 0.05 x 0.25) in solid-body
  // rotation about the centre, one revolution: fluid volume conserved to 1e-12 relative, alpha in
  // [0, 1], and the shape error E = sum |c - c0| h^2 / sum c0 h^2 checked against the published
  // THINC/QQ figures on the same case and definition (Xie & Xiao 2017, J. Comput. Phys. 349,
  // 415-440, Table 7, beta = 6: 8.96e-2, 3.22e-2, 1.67e-2 at 50^2, 100^2, 200^2). THINC/QQ is an
  // unsplit scheme with a quadratic surface; this split THINC/SW, at the scene's default beta =
  // 3.5 (not the paper's 6: sharper is worse for it, 0.061 at beta = 5 on 100^2, measured once), is
  // asserted within 1.5x (50^2, 100^2) and 1.8x (200^2) of it, and within 8 % above what
  // docs/ns.md quotes (0.111, 0.0432, 0.0278). Without the slope weighting E was 0.16 at 100^2
  // (measured once, before the change).
  const std::string scene = std::string(SLURRY_SOURCE_DIR) + "/scenes/zalesak.toml";
  const int grids[3] = {50, 100, 200};
  const double thinc_qq[3] = {8.96e-2, 3.22e-2, 1.67e-2}, ratio[3] = {1.5, 1.5, 1.8};
  const double quoted[3] = {0.111, 0.0432, 0.0278};
  for (int g = 0; g < 3; ++g) {
    const int n = grids[g];
    const Ran r = run_file(scene, {"grid.n=[" + std::to_string(n) + "," + std::to_string(n) + "]", "output.interval=0"},
                           scratch_dir("zalesak").string());
    REQUIRE(r.outcome.code == exit_ok);
    const double E = r.results.at("shape_error_relative");
    MESSAGE(n << "^2: E = " << E << " (THINC/QQ " << thinc_qq[g] << "), mass change " << r.results.at("mass_change_relative"));
    CHECK(std::fabs(r.results.at("mass_change_relative")) < 1e-12);
    CHECK(r.results.at("c_min") >= -1e-15);
    CHECK(r.results.at("c_max") <= 1.0 + 1e-15);
    CHECK(E < ratio[g] * thinc_qq[g]);
    CHECK(E < 1.08 * quoted[g]);
  }
}

TEST_CASE("vof.zalesak_half_turn_lands_opposite") {
  // Half a revolution about (0.5, 0.5) carries the disk's centroid (0.5, y0) to (0.5, 1 - y0)
  // (a translation, or no motion, lands elsewhere). y0 from the geometry: the disk's centroid 0.75
  // less the slot (0.05 x 0.25, centred at 0.725); the slot's corners outside the disk (about
  // 1e-4 of its area) are neglected: 1e-5 m in y0.
  const double r = 0.15, disk = M_PI * r * r, slot = 0.05 * 0.25;
  const double y0 = (disk * 0.75 - slot * 0.725) / (disk - slot);
  const Ran run = run_file(std::string(SLURRY_SOURCE_DIR) + "/scenes/zalesak.toml", {"time.t_end=0.5", "output.interval=0"},
                           scratch_dir("zalesak_half").string());
  REQUIRE(run.outcome.code == exit_ok);
  MESSAGE("centroid at T/2: (" << run.results.at("centroid_x") << ", " << run.results.at("centroid_y") << "), exact (0.5, "
                               << 1 - y0 << ")");
  // Measured 1.1e-4 m off in x, 2.4e-5 m in y (the disk's band of partly filled cells is not
  // symmetric about the slot after half a turn of splitting errors); asserted 2e-4 and 5e-5.
  CHECK(std::fabs(run.results.at("centroid_x") - 0.5) < 2e-4);
  CHECK(std::fabs(run.results.at("centroid_y") - (1 - y0)) < 5e-5);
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
