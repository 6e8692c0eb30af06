// The run loop: restart equality, output times, blow-up detection and its robust counterpart.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sys/stat.h>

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
    CHECK(sa.meta.time == test::near(0.1 * k).epsilon(1e-14));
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
  CHECK(bad.outcome.message.find(ckpt.string() + " was written for grid.n = [48, 48], the scene has [32, 32]") !=
        std::string::npos);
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

namespace {
// Every entry of a folder with its inode, size and modification time: a file rewritten, even with
// the same bytes, changes (rename gives it a new inode).
std::map<std::string, std::string> folder_state(const fs::path& dir) {
  std::map<std::string, std::string> st;
  for (const auto& e : fs::directory_iterator(dir)) {
    struct stat s {};
    ::stat(e.path().c_str(), &s);
    st[e.path().filename().string()] = std::to_string(s.st_ino) + " " + std::to_string(s.st_size) + " " +
                                       std::to_string(s.st_mtim.tv_sec) + "." + std::to_string(s.st_mtim.tv_nsec);
  }
  return st;
}
}  // namespace

TEST_CASE("run.restart_refuses_a_checkpoint_of_another_state") {
  // What must match is what the state means: model, grid (geometry, n, lo, hi) and the state
  // fields. The check comes before anything is written, into the checkpoint's own folder or
  // into a new one; a parameter (here the scheme) may change.
  const auto dir = scratch_dir("mismatch");
  const std::vector<std::string> sets = {"grid.n=[16,16]", "time.t_end=0.2", "output.interval=0.05"};
  auto part = sets;
  part.push_back("time.max_steps=5");
  REQUIRE(run_text(advect_base, part, (dir / "a").string()).outcome.code == exit_ok);
  const std::string ck = (dir / "a" / "checkpoint.h5").string();
  fs::copy_file(ck, dir / "a" / "damaged.h5");
  {
    std::fstream f(dir / "a" / "damaged.h5", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(fs::file_size(ck) / 2));
    f << std::string(64, 'Z');
  }
  const auto before = folder_state(dir / "a");
  struct Case {
    std::vector<std::string> extra;
    std::string file, scene, message;
  };
  const std::string couette = std::string(SLURRY_SOURCE_DIR) + "/scenes/couette.toml";
  const std::vector<Case> cases = {
      {{"grid.n=[32,16]"}, ck, "", ck + " was written for grid.n = [16, 16], the scene has [32, 16]"},
      {{"grid.lo=[-1.0,0.0]"}, ck, "", ck + " was written for grid.lo = [0, 0], the scene has [-1, 0]"},
      {{"grid.n=[8,8]", "grid.hi=[1.0,2.0]"}, ck, "",
       ck + " was written for grid.n = [16, 16], the scene has [8, 8]; and for grid.hi = [1, 1], the scene has [1, 2]"},
      {{}, ck, couette, ck + " was written for scene.model = \"advect\", the scene has \"ns\""},
      {{}, (dir / "a" / "damaged.h5").string(), "", "cannot restart from " + (dir / "a" / "damaged.h5").string() + ": damaged"},
      {{}, (dir / "a" / "snapshot_000000.h5").string(), "", "snapshot_000000.h5 is a snapshot, not a checkpoint"},
      {{}, (dir / "none.h5").string(), "", "cannot restart from " + (dir / "none.h5").string() + ": no such file"},
  };
  for (const auto& c : cases) {
    auto with = sets;
    with.insert(with.end(), c.extra.begin(), c.extra.end());
    for (const fs::path& out : {dir / "a", dir / "new"}) {
      CAPTURE(c.message);
      const Ran r = c.scene.empty() ? run_text(advect_base, with, out.string(), c.file)
                                    : run_file(c.scene, {"grid.n=[16,4]"}, out.string(), c.file);
      CHECK(r.outcome.code == exit_invalid);
      CHECK(r.outcome.message.find(c.message) != std::string::npos);
      CHECK(r.outcome.message.find("nothing was written") != std::string::npos);
    }
    CHECK(folder_state(dir / "a") == before);
    CHECK(!fs::exists(dir / "new"));
  }
  // ns: one fluid against two (the state fields), swirl against none, another geometry.
  REQUIRE(run_file(couette, {"grid.n=[16,4]", "time.max_steps=3"}, (dir / "c").string()).outcome.code == exit_ok);
  const std::string cc = (dir / "c" / "checkpoint.h5").string();
  const auto before_c = folder_state(dir / "c");
  const Ran swirl = run_file(couette, {"grid.n=[16,4]", "ns.swirl=false"}, (dir / "c").string(), cc);
  CHECK(swirl.outcome.code == exit_invalid);
  CHECK(swirl.outcome.message.find(cc + " was written for the state fields [U_adv_x, U_adv_y, gp_x, gp_y, p, phi, u, v, w], "
                                        "the scene has [U_adv_x, U_adv_y, gp_x, gp_y, p, phi, u, v]") != std::string::npos);
  const Ran two = run_file(couette, {"grid.n=[16,4]", "ns.two_fluid=true", "ns.mu=0.1", "ns.liquid_lo=[0.5,0.0]",
                                     "ns.liquid_hi=[0.75,0.125]"},
                           (dir / "c").string(), cc);
  CHECK(two.outcome.code == exit_invalid);
  MESSAGE(two.outcome.message);
  CHECK(two.outcome.message.find("alpha") != std::string::npos);
  const Ran geo = run_file(std::string(SLURRY_SOURCE_DIR) + "/scenes/taylor_green.toml", {"grid.n=[16,4]"},
                           (dir / "c").string(), cc);
  CHECK(geo.outcome.code == exit_invalid);
  CHECK(geo.outcome.message.find(cc + " was written for grid.geometry = \"axisymmetric\", the scene has \"cartesian2\"") !=
        std::string::npos);
  CHECK(folder_state(dir / "c") == before_c);
  // A parameter that does not change what the state means may change.
  const Ran upwind = run_text(advect_base, {"grid.n=[16,16]", "time.t_end=0.2", "output.interval=0.05", "advect.scheme=upwind"},
                              (dir / "a").string(), ck);
  CHECK(upwind.outcome.code == exit_ok);
  CHECK(upwind.outcome.first_step == 5);
}

TEST_CASE("run.finished_run_stays_finished") {
  const auto dir = scratch_dir("finished");
  // A run that reached t_end: nothing to do, nothing rewritten.
  const std::vector<std::string> sets = {"grid.n=[16,16]", "time.t_end=0.2", "output.interval=0.05"};
  const Ran done = run_text(advect_base, sets, (dir / "a").string());
  REQUIRE(done.outcome.code == exit_ok);
  const std::string ck = (dir / "a" / "checkpoint.h5").string();
  CHECK(read_snapshot(ck).meta.finished == "t_end");
  const auto before = folder_state(dir / "a");
  const Ran again = run_text(advect_base, sets, (dir / "a").string(), ck);
  CHECK(again.outcome.code == exit_ok);
  CHECK(again.outcome.step == done.outcome.step);
  CHECK(again.outcome.message.find("already finished (time.t_end = 0.2 s reached at step " +
                                   std::to_string(done.outcome.step)) != std::string::npos);
  CHECK(folder_state(dir / "a") == before);
  CHECK(run_text(advect_base, sets, (dir / "elsewhere").string(), ck).outcome.code == exit_ok);
  CHECK(!fs::exists(dir / "elsewhere"));

  // A later time.t_end continues it, to the same state as a run to that end in one go.
  auto later = sets;
  later[1] = "time.t_end=0.3";
  const Ran more = run_text(advect_base, later, (dir / "a").string(), ck);
  CHECK(more.outcome.code == exit_ok);
  CHECK(more.outcome.first_step == done.outcome.step);
  const Ran whole = run_text(advect_base, later, (dir / "whole").string());
  CHECK(more.outcome.step == whole.outcome.step);
  CHECK(read_snapshot(ck).fields.at("c").values ==
        read_snapshot((dir / "whole" / "checkpoint.h5").string()).fields.at("c").values);
  CHECK(fs::exists(dir / "a" / "snapshot_000006.h5"));

  // A run that reached its steady state (the defect: one more step, one more snapshot).
  const std::string couette = std::string(SLURRY_SOURCE_DIR) + "/scenes/couette.toml";
  const Ran steady = run_file(couette, {"grid.n=[16,4]"}, (dir / "c").string());
  REQUIRE(steady.outcome.code == exit_ok);
  REQUIRE(steady.outcome.t < 50.0);  // stopped by the steady state, not t_end
  const std::string cc = (dir / "c" / "checkpoint.h5").string();
  const Snapshot marked = read_snapshot(cc);
  CHECK(marked.meta.finished == "steady");
  CHECK(marked.meta.reals.at("t_end") == 50.0);
  const auto before_c = folder_state(dir / "c");
  const Ran still = run_file(couette, {"grid.n=[16,4]"}, (dir / "c").string(), cc);
  CHECK(still.outcome.code == exit_ok);
  CHECK(still.outcome.step == steady.outcome.step);
  CHECK(still.outcome.message.find("already finished (steady state at step " + std::to_string(steady.outcome.step)) !=
        std::string::npos);
  CHECK(folder_state(dir / "c") == before_c);
  // Another parameter is no request for more: still finished. A later t_end is.
  CHECK(run_file(couette, {"grid.n=[16,4]", "ns.mu=0.2"}, (dir / "c").string(), cc).outcome.message.find("already finished") !=
        std::string::npos);
  const Ran on = run_file(couette, {"grid.n=[16,4]", "time.t_end=60"}, (dir / "c").string(), cc);
  CHECK(on.outcome.code == exit_ok);
  CHECK(on.outcome.first_step == steady.outcome.step);
  CHECK(on.outcome.step > steady.outcome.step);

  // A checkpoint from before the mark (as the finished one, unmarked) is finished by t >= t_end.
  {
    Snapshot old = read_snapshot(ck);
    old.meta.finished.clear();
    old.meta.reals.erase("t_end");
    FieldStore store(old.grid);
    for (const auto& [name, f] : old.fields) {
      store.add(name, f.unit);
      load_field(old, name, store[name]);
    }
    fs::create_directories(dir / "old");
    write_snapshot((dir / "old" / "checkpoint.h5").string(), store, {"c"}, old.meta);
  }
  const Ran unmarked = run_text(advect_base, later, (dir / "old").string(), (dir / "old" / "checkpoint.h5").string());
  CHECK(unmarked.outcome.code == exit_ok);
  CHECK(unmarked.outcome.message.find("already finished (time.t_end = 0.3 s reached") != std::string::npos);
  CHECK(folder_state(dir / "old").size() == 1);

  // One stopped by time.max_steps is finished for the same time.max_steps, goes on with a larger one.
  auto capped = sets;
  capped.push_back("time.max_steps=5");
  REQUIRE(run_text(advect_base, capped, (dir / "m").string()).outcome.code == exit_ok);
  const std::string cm = (dir / "m" / "checkpoint.h5").string();
  CHECK(read_snapshot(cm).meta.finished.empty());
  const auto before_m = folder_state(dir / "m");
  const Ran capped_again = run_text(advect_base, capped, (dir / "m").string(), cm);
  CHECK(capped_again.outcome.message.find("already at time.max_steps = 5") != std::string::npos);
  CHECK(folder_state(dir / "m") == before_m);
  const Ran rest = run_text(advect_base, sets, (dir / "m").string(), cm);
  CHECK(rest.outcome.first_step == 5);
  CHECK(rest.outcome.step == done.outcome.step);
}

TEST_CASE("run.output_times_add_snapshots") {
  // output.times puts snapshots at given times besides output.interval's: interval 0.2 and times
  // [0.05, 0.3, 0.4] to t_end = 0.5 give 0, 0.05, 0.2, 0.3, 0.4 (shared), 0.5; a restart resumes
  // the schedule from its time.
  const auto dir = scratch_dir("output_times");
  const std::vector<std::string> sets = {"grid.n=[16,16]", "output.interval=0.2", "output.times=[0.05, 0.3, 0.4]"};
  const Ran r = run_text(advect_base, sets, (dir / "a").string());
  REQUIRE(r.outcome.code == exit_ok);
  const double expect[] = {0.0, 0.05, 0.2, 0.3, 0.4, 0.5};
  for (int k = 0; k < 6; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "snapshot_%06d.h5", k);
    REQUIRE(fs::exists(dir / "a" / name));
    CHECK(read_snapshot((dir / "a" / name).string()).meta.time == test::near(expect[k]).epsilon(1e-12));
  }
  CHECK_FALSE(fs::exists(dir / "a" / "snapshot_000006.h5"));
  // Split at step 5 (between 0.05 and 0.2) and resumed: the same files at the same times.
  auto first = sets;
  first.push_back("time.max_steps=5");
  REQUIRE(run_text(advect_base, first, (dir / "b").string()).outcome.code == exit_ok);
  REQUIRE(run_text(advect_base, sets, (dir / "b").string(), (dir / "b" / "checkpoint.h5").string()).outcome.code == exit_ok);
  for (int k = 0; k < 6; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "snapshot_%06d.h5", k);
    const Snapshot sa = read_snapshot((dir / "a" / name).string()), sb = read_snapshot((dir / "b" / name).string());
    CHECK(sa.meta.time == sb.meta.time);
    CHECK(sa.fields.at("c").values == sb.fields.at("c").values);
  }
  // A time that is not positive is refused.
  CHECK_THROWS(load_scene(parse_scene_text(advect_base, "t.toml", {"output.times=[0.0]"})));
}
