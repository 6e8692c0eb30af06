// The run loop: restart equality, output times, blow-up detection and its robust counterpart.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/snapshot.hpp"
#include "scene_helpers.hpp"

using namespace slurry;
using namespace slurry::test;
namespace fs = std::filesystem;

TEST_CASE("run.restart_equals_uninterrupted") {
  const auto dir = scratch_dir("restart");
  const std::vector<std::string> sets = {"grid.n=[48,48]", "advect.square.half_width=0.2", "output.interval=0.1"};
  const Ran full = run_text(advect_base, sets, (dir / "full").string());
  REQUIRE(full.outcome.code == exit_ok);

  // The same run stopped part-way (an odd step, between output times) and resumed.
  auto first = sets;
  first.push_back("time.max_steps=37");
  const Ran part = run_text(advect_base, first, (dir / "split").string());
  REQUIRE(part.outcome.code == exit_ok);
  CHECK(part.outcome.step == 37);
  CHECK(part.outcome.t < 0.5);
  const fs::path ckpt = dir / "split" / "checkpoint.h5";
  const Ran rest = run_text(advect_base, sets, (dir / "split").string(), ckpt.string());
  REQUIRE(rest.outcome.code == exit_ok);
  CHECK(rest.outcome.step == full.outcome.step);
  CHECK(rest.outcome.t == full.outcome.t);

  const Snapshot a = read_snapshot((dir / "full" / "checkpoint.h5").string());
  const Snapshot b = read_snapshot((dir / "split" / "checkpoint.h5").string());
  CHECK(a.fields.at("c").values == b.fields.at("c").values);  // bit for bit
  // Every snapshot of the resumed run matches the uninterrupted one, and the index lists them all.
  for (int k = 0; k <= 5; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "snapshot_%06d.h5", k);
    const Snapshot sa = read_snapshot((dir / "full" / name).string());
    const Snapshot sb = read_snapshot((dir / "split" / name).string());
    CHECK(sa.meta.time == doctest::Approx(0.1 * k).epsilon(1e-14));
    CHECK(sa.meta.time == sb.meta.time);
    CHECK(sa.fields.at("c").values == sb.fields.at("c").values);
  }
  std::ifstream x(dir / "split" / "slurry.xmf");
  std::string xmf((std::istreambuf_iterator<char>(x)), std::istreambuf_iterator<char>());
  CHECK(xmf.find("snapshot_000000.h5") != std::string::npos);
  CHECK(xmf.find("snapshot_000005.h5") != std::string::npos);

  // A checkpoint of another grid is refused.
  auto other = sets;
  other[0] = "grid.n=[32,32]";
  const Ran bad = run_text(advect_base, other, (dir / "bad").string(), ckpt.string());
  CHECK(bad.outcome.code == exit_invalid);
  CHECK(bad.outcome.message.find("another grid") != std::string::npos);
}

TEST_CASE("run.blowup_detected_above_cfl_one") {
  // Upwind with forward Euler is stable for CFL <= 1. At CFL 3 (a fixed dt of 1.5 h / |u|_1)
  // the shortest waves grow by |1 - 2 * 3| = 5 per step: the run must stop with exit 3, name the
  // field and the cell, and leave the last good state.
  const auto dir = scratch_dir("blowup");
  const double h = 1.0 / 64, dt = 3.0 * h / 1.5;  // outflow rate |u|_1 / h = 1.5 / h
  const Ran r = run_text(advect_base,
                         {"advect.scheme=upwind", "advect.square.half_width=0.2", "time.dt=" + std::to_string(dt)},
                         dir.string());
  CHECK(r.outcome.code == exit_blowup);
  MESSAGE(r.outcome.message);
  CHECK(r.outcome.message.find("field 'c'") != std::string::npos);
  CHECK(r.outcome.message.find("cell (") != std::string::npos);
  CHECK(r.outcome.message.find("blow-up at step") != std::string::npos);
  CHECK(r.outcome.step < 200);  // caught early, not after the field became garbage for long
  const Snapshot last = read_snapshot((dir / "last_good.h5").string());
  CHECK(last.meta.kind == "checkpoint");
  CHECK(last.meta.step == r.outcome.step);
  for (double v : last.fields.at("c").values) REQUIRE(std::isfinite(v));

  // The same scene with the adaptive step at CFL 0.9 runs to the end, bounded.
  const Ran ok = run_text(advect_base, {"advect.scheme=upwind", "advect.square.half_width=0.2", "time.cfl=0.9"},
                          (dir / "adaptive").string());
  CHECK(ok.outcome.code == exit_ok);
  CHECK(ok.results.at("c_max") <= 1.0 + 1e-14);
  CHECK(ok.results.at("c_min") >= -1e-14);
}

namespace {
// A model whose state turns NaN in one cell at a chosen step, to test what the driver reports.
class PoisonedModel final : public Model {
 public:
  PoisonedModel(const Grid& g, long long poison_step) : store_(g), poison_(poison_step) {
    store_.add("q", "1");
    store_.add("q_next", "1");
  }
  std::string name() const override { return "advect"; }
  FieldStore& fields() override { return store_; }
  std::vector<std::string> output_fields() const override { return {"q"}; }
  std::vector<std::string> state_fields() const override { return {"q"}; }
  void initialise() override {
    for (double& v : store_["q"].storage()) v = 1.0;
  }
  DtLimit stable_dt(double) override { return {0.01, "test"}; }
  void step(double, double) override {
    store_["q_next"].storage() = store_["q"].storage();
    if (++steps_ == poison_) store_["q_next"].view()(3, 4) = std::nan("");
  }
  std::vector<std::pair<std::string, std::string>> candidates() const override { return {{"q", "q_next"}}; }
  void commit() override { store_.swap("q", "q_next"); }
  double reference_scale(const std::string&) const override { return 1.0; }

 private:
  FieldStore store_;
  long long poison_, steps_ = 0;
};
}  // namespace

TEST_CASE("run.nan_is_named_with_cell_step_and_time") {
  const auto dir = scratch_dir("nan");
  LoadedScene l = load_scene(parse_scene_text(advect_base, "test.toml", {"grid.n=[8,8]"}));
  const Grid g = l.model->fields().grid();
  l.model = std::make_unique<PoisonedModel>(g, 5);
  l.output.fields = {"q"};
  RunOptions opt;
  opt.out_dir = dir.string();
  opt.quiet = true;
  const RunOutcome o = run_scene(l, opt);
  CHECK(o.code == exit_blowup);
  MESSAGE(o.message);
  CHECK(o.message.find("blow-up at step 5, t = 0.05 s") != std::string::npos);
  CHECK(o.message.find("field 'q' is not finite at cell (3, 4)") != std::string::npos);
  const Snapshot last = read_snapshot((dir / "last_good.h5").string());
  CHECK(last.meta.step == 4);
  for (double v : last.fields.at("q").values) CHECK(v == 1.0);
  // A NaN cannot enter through the scene either.
  try {
    load_scene(parse_scene_text(advect_base, "test.toml", {"advect.square.value=nan"}));
    CHECK(false);
  } catch (const SceneError& e) {
    CHECK(std::string(e.what()).find("advect.square.value: value = nan is not a finite number") != std::string::npos);
  }
}
