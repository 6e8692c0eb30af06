// Verification of the advection kernels and stepper on the advect scene: observed orders of
// convergence against the exact translated solution, boundedness of the square, and the failure
// of the unlimited scheme that the limiters exist to prevent.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>

#include "core/parallel.hpp"
#include "core/snapshot.hpp"
#include "scene_helpers.hpp"

using namespace slurry;
using namespace slurry::test;

namespace {

std::vector<double> l1_errors(const std::string& scheme, const std::vector<int>& grids, const std::string& text,
                              std::vector<std::string> extra = {}) {
  std::vector<double> e;
  const auto dir = scratch_dir("advect_order");
  for (int n : grids) {
    auto sets = extra;
    sets.push_back("advect.scheme=" + scheme);
    sets.push_back("grid.n=[" + std::to_string(n) + "," + std::to_string(n) + "]");
    const Ran r = run_text(text, sets, dir.string());
    REQUIRE(r.outcome.code == exit_ok);
    e.push_back(r.results.at("error_l1"));
  }
  return e;
}

double order(double coarse, double fine) { return std::log2(coarse / fine); }

}  // namespace

TEST_CASE("advect.upwind_first_order") {
  const auto e = l1_errors("upwind", {64, 128, 256}, advect_base);
  MESSAGE("upwind L1 errors " << e[0] << " " << e[1] << " " << e[2] << ", orders " << order(e[0], e[1]) << " "
                              << order(e[1], e[2]));
  CHECK(e[1] < e[0]);
  // Upwind's numerical diffusion is still large on the coarse grids; the order climbs to 1.
  CHECK(order(e[1], e[2]) > 0.8);
  CHECK(order(e[1], e[2]) < 1.2);
}

TEST_CASE("advect.muscl_second_order") {
  for (const auto& [scheme, min_order] : std::vector<std::pair<std::string, double>>{
           {"van_leer", 1.75}, {"minmod", 1.6}, {"superbee", 1.5}}) {
    const auto e = l1_errors(scheme, {64, 128, 256}, advect_base);
    MESSAGE(scheme << " L1 errors " << e[0] << " " << e[1] << " " << e[2] << ", orders " << order(e[0], e[1])
                   << " " << order(e[1], e[2]));
    // Limiters clip smooth extrema to first order locally, so L1 approaches 2 from below.
    CHECK(order(e[1], e[2]) > min_order);
    CHECK(order(e[1], e[2]) < 2.3);
  }
}

TEST_CASE("advect.vortex_returns_at_second_order") {
  const char* vortex = R"(
[scene]
model = "advect"
[grid]
n = [64, 64]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
[boundary]
x_lo.type = "outflow"
x_hi.type = "outflow"
y_lo.type = "outflow"
y_hi.type = "outflow"
[advect]
velocity = "vortex"
period = 2.0
blob = { center = [0.5, 0.75], sigma = 0.1 }
square = { half_width = 0.0 }
[time]
t_end = 2.0
)";
  const auto dir = scratch_dir("vortex");
  std::vector<double> e;
  for (int n : {64, 128, 256}) {
    const Ran r = run_text(vortex, {"grid.n=[" + std::to_string(n) + "," + std::to_string(n) + "]"}, dir.string());
    REQUIRE(r.outcome.code == exit_ok);
    e.push_back(r.results.at("error_l1"));
    // No velocity crosses the walls, and the scheme is conservative: mass to round-off.
    CHECK(std::fabs(r.results.at("mass") - r.initial.at("mass")) <= 1e-12 * r.initial.at("mass"));
    // van Leer in a deforming flow is not strictly bounded (see advection_kernels.hpp): the
    // undershoot is measured, small, and must stay so.
    CHECK(r.results.at("c_min") >= -1e-5);
  }
  MESSAGE("vortex L1 errors " << e[0] << " " << e[1] << " " << e[2] << ", orders " << order(e[0], e[1]) << " " << order(e[1], e[2]));
  // Measured 1.71 (64 -> 128), 2.05 (128 -> 256): the limiter's clipping of the stretched blob
  // is pre-asymptotic on the coarse pair; the finest pair is asserted within 0.2 of 2.
  CHECK(order(e[1], e[2]) > 1.8);
  CHECK(order(e[1], e[2]) < 2.2);
  // minmod (|s| <= min(|a|, |b|)) and upwind keep the maximum principle in the vortex too.
  for (const std::string scheme : {"minmod", "upwind"}) {
    const Ran r = run_text(vortex, {"advect.scheme=" + scheme}, dir.string());
    INFO(scheme);
    REQUIRE(r.outcome.code == exit_ok);
    CHECK(r.outcome.t == test::near(2.0));  // the whole period: the bounds of a run cut short prove nothing
    CHECK(r.results.at("c_min") >= -1e-15);
    CHECK(r.results.at("c_max") <= 1.0 + 1e-15);
  }
}

TEST_CASE("advect.square_bounded_by_tvd_not_by_central") {
  // One full period of the blob and the square (the shipped scene at 128^2).
  const std::string scene = std::string(SLURRY_SOURCE_DIR) + "/scenes/advect.toml";
  const auto dir = scratch_dir("bounds");
  for (const std::string scheme : {"upwind", "minmod", "van_leer", "superbee"}) {
    LoadedScene l = load_scene_file(scene, {"grid.n=[128,128]", "output.interval=0", "advect.scheme=" + scheme});
    RunOptions opt;
    opt.out_dir = dir.string();
    opt.quiet = true;
    const RunOutcome o = run_scene(l, opt);
    INFO(scheme);
    REQUIRE(o.code == exit_ok);
    CHECK(o.t == test::near(l.time.t_end));  // the whole period
    std::map<std::string, double> r;
    for (const auto& x : l.model->results(o.t)) r[x.name] = x.value;
    CHECK(r.at("c_min") >= -1e-14);
    CHECK(r.at("c_max") <= 1.0 + 1e-14);
  }
  // The unlimited central reconstruction over- and undershoots at the square's edges.
  LoadedScene l = load_scene_file(scene, {"grid.n=[128,128]", "output.interval=0", "advect.scheme=central"});
  RunOptions opt;
  opt.out_dir = dir.string();
  opt.quiet = true;
  const RunOutcome o = run_scene(l, opt);
  REQUIRE(o.code == exit_ok);
  std::map<std::string, double> r;
  for (const auto& x : l.model->results(o.t)) r[x.name] = x.value;
  MESSAGE("central: c in [" << r.at("c_min") << ", " << r.at("c_max") << "]");
  CHECK((r.at("c_min") < -0.05 || r.at("c_max") > 1.05));
}

TEST_CASE("advect.three_dimensional_and_axisymmetric") {
  const auto dir = scratch_dir("advect3");
  // 3-D translation on a periodic cube.
  const Ran r3 = run_text(advect_base,
                          {"grid.geometry=cartesian3", "grid.n=[32,32,32]", "grid.lo=[0.0,0.0,0.0]",
                           "grid.hi=[1.0,1.0,1.0]", "advect.u=[1.0,0.5,0.25]", "advect.blob.center=[0.5,0.5,0.5]",
                           "advect.square.center=[0.5,0.5,0.5]", "time.t_end=0.25"},
                          dir.string());
  REQUIRE(r3.outcome.code == exit_ok);
  CHECK(r3.results.at("error_l1") < 2e-3);
  CHECK(std::fabs(r3.results.at("mass") - r3.initial.at("mass")) <= 1e-12 * r3.initial.at("mass"));

  // Axisymmetric: a ring translated along z through a periodic tube; the metric (V, A ~ r) must
  // not disturb a purely axial flow, and mass (with the 2 pi r weight) is conserved.
  std::vector<double> e;
  for (int n : {32, 64, 128}) {
    const Ran ra = run_text(advect_base,
                            {"grid.geometry=axisymmetric", "grid.n=[" + std::to_string(n) + "," + std::to_string(n) + "]",
                             "boundary.x_lo.type=axis", "boundary.x_hi.type=outflow", "advect.u=[0.0,1.0]",
                             "advect.blob.center=[0.3,0.5]"},
                            dir.string());
    REQUIRE(ra.outcome.code == exit_ok);
    CHECK(std::fabs(ra.results.at("mass") - ra.initial.at("mass")) <= 1e-12 * ra.initial.at("mass"));
    e.push_back(ra.results.at("error_l1"));
  }
  MESSAGE("axisymmetric L1 errors " << e[0] << " " << e[1] << " " << e[2] << ", orders " << order(e[0], e[1]) << " " << order(e[1], e[2]));
  // van Leer approaches 2 from below: measured 1.61, 1.75.
  CHECK(order(e[1], e[2]) > 1.65);
  CHECK(order(e[1], e[2]) < 2.2);
}

TEST_CASE("advect.thread_count_does_not_change_results") {
  const auto dir = scratch_dir("threads");
  std::vector<std::vector<double>> fields;
  for (int threads : {1, 2}) {
    ThreadLimit limit(threads);
    const auto out = dir / std::to_string(threads);
    const Ran r = run_text(advect_base, {"grid.n=[96,96]", "advect.square.half_width=0.2"}, out.string());
    REQUIRE(r.outcome.code == exit_ok);
    fields.push_back(read_snapshot((out / "checkpoint.h5").string()).fields.at("c").values);
  }
  CHECK(fields[0] == fields[1]);
}
