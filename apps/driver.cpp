#include "apps/driver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>

#include "apps/common_keys.hpp"
#include "apps/restart.hpp"
#include "core/atomic_file.hpp"
#include "core/diagnostics.hpp"
#include "core/parallel.hpp"
#include "core/profile.hpp"
#include "core/progress.hpp"
#include "core/snapshot.hpp"

namespace slurry {

namespace {

// A checkpoint's model numbers (written as "model." + checkpoint_reals()' keys), as the model named them.
std::map<std::string, double> model_reals(const Snapshot& s) {
  std::map<std::string, double> reals;
  for (const auto& [k, v] : s.meta.reals)
    if (k.rfind("model.", 0) == 0) reals[k.substr(6)] = v;
  return reals;
}

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

// Installs the SIGINT/SIGTERM handler for the duration of a run.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

std::string snapshot_name(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "snapshot_%06d.h5", index);
  return buf;
}


std::string num(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

// The profile of this run (`steps` steps) into a CSV file; the log lines of its top entries.
std::vector<std::string> write_profile(const std::string& file, long long steps) {
  const auto entries = profile::report();
  const double per = steps > 0 ? 1.0 / double(steps) : 0.0;
  std::ostringstream csv;
  csv.precision(9);
  csv << "name,calls,seconds,seconds_per_step\n";
  for (const auto& e : entries) csv << '"' << e.name << "\"," << e.calls << "," << e.seconds << "," << e.seconds * per << "\n";
  write_text_atomic(file, csv.str());
  std::vector<std::string> lines = {"profile (inclusive wall time per launch or region, over " + std::to_string(steps) +
                                    " steps; all in " + file + "):"};
  for (std::size_t e = 0; e < entries.size() && e < 12; ++e) {
    char line[200];
    std::snprintf(line, sizeof line, "  %-34s %8ld calls %10.3f s %9.3f ms/step", entries[e].name, entries[e].calls,
                  entries[e].seconds, 1e3 * entries[e].seconds * per);
    lines.push_back(line);
  }
  return lines;
}

// The run itself, from `checkpoint` (already checked against the scene) or from t = 0.
RunOutcome run(LoadedScene& loaded, const RunOptions& opt, const Snapshot* checkpoint) {
  Scene& scene = loaded.scene;
  Model& model = *loaded.model;
  const TimeControl& tc = loaded.time;
  const OutputControl& oc = loaded.output;
  const RunControl& rc = loaded.run;

  namespace fs = std::filesystem;
  const fs::path out = opt.out_dir.empty() ? fs::path("results") : fs::path(opt.out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return {exit_failure, 0, 0.0, "cannot create the output folder " + out.string() + ": " + ec.message()};

  FieldStore& store = model.fields();
  const Grid& grid = store.grid();
  const std::string scene_text = scene.to_toml();
  write_text_atomic((out / "scene.toml").string(), scene_text);

  std::FILE* log = opt.quiet ? nullptr : stderr;
  Progress progress(0.0, tc.t_end, log ? log : stderr, oc.log_interval);
  auto say = [&](const std::string& line) {
    if (log) progress.message(line);
  };

  double t = 0.0;
  long long step = 0;
  int next_out = 0;
  std::vector<XdmfEntry> entries;
  const std::vector<std::string> state = model.state_fields();

  auto meta = [&](const std::string& kind, const std::string& finished = "") {
    SnapshotMeta m;
    m.kind = kind;
    m.finished = finished;
    if (!finished.empty()) m.reals["t_end"] = tc.t_end;  // what "a later time.t_end" is measured against
    m.model = model.name();
    m.time = t;
    m.step = step;
    m.scene_toml = scene_text;
    m.ints["next_output"] = next_out;
    if (kind == "checkpoint")
      for (const auto& [k, v] : model.checkpoint_reals()) m.reals["model." + k] = v;
    return m;
  };
  auto write_checkpoint = [&](const std::string& file, const std::string& finished = "") {
    write_snapshot((out / file).string(), store, state, meta("checkpoint", finished));
    model.checkpointed();
  };
  // A vector is written when all its components are output fields.
  std::vector<SnapshotVector> vectors;
  for (const auto& vec : model.output_vectors()) {
    bool all = true;
    for (const auto& c : vec.components)
      all = all && (c.empty() || std::find(oc.fields.begin(), oc.fields.end(), c) != oc.fields.end());
    if (all) vectors.push_back(vec);
  }
  std::vector<XdmfArray> arrays;
  for (const auto& f : oc.fields) arrays.push_back({f, store[f].unit(), false});
  for (const auto& vec : vectors) arrays.push_back({vec.name, store[vec.components[0]].unit(), true});
  auto write_output = [&]() {
    const std::string file = snapshot_name(next_out);
    ++next_out;  // the file records the index of the next snapshot
    write_snapshot((out / file).string(), store, oc.fields, meta("snapshot"), vectors);
    entries.push_back({file, t, arrays});
    write_xdmf((out / "slurry.xmf").string(), grid, entries);
  };

  model.set_output_dir(out.string());
  if (checkpoint) {
    const Snapshot& s = *checkpoint;
    for (const auto& f : state) load_field(s, f, store[f]);
    t = s.meta.time;
    step = s.meta.step;
    model.restarted(step);
    model.restore_reals(model_reals(s));
    next_out = int(s.meta.ints.count("next_output") ? s.meta.ints.at("next_output") : 0);
    for (int k = 0; k < next_out; ++k) {
      const fs::path f = out / snapshot_name(k);
      if (!fs::exists(f)) continue;
      try {
        const Snapshot old = read_snapshot(f.string());
        entries.push_back({snapshot_name(k), old.meta.time, arrays});
      } catch (const std::exception&) {
        // An unreadable old snapshot is left out of the index; the run itself is unaffected.
      }
    }
    say("restarted from " + opt.restart + " at step " + std::to_string(step) + ", t = " + num(t) + " s");
  } else {
    model.initialise();
    for (std::size_t f = 0; f < loaded.perturb.fields.size(); ++f)
      apply_perturbation(store[loaded.perturb.fields[f]].view(), grid, loaded.perturb, int(f));
    model.prepare();
  }

  {
    std::ostringstream o;
    o << model.name() << " on " << geometry_name(grid.geometry) << " " << grid.n[0] << " x " << grid.n[1];
    if (grid.dim == 3) o << " x " << grid.n[2];
    o << " (" << grid.cells() << " cells), fields";
    for (const auto& f : store.names()) o << " " << f;
    o << " (" << num(double(store.bytes()) / 1048576.0) << " MiB), " << max_threads() << " threads";
    say(o.str());
    for (const auto& w : model.warnings()) say("warning: " + w);
  }

  // Blow-up reference: a field may reach its scale or its initial magnitude, whichever is larger.
  std::map<std::string, double> reference;
  for (const auto& f : state) {
    const FieldHealth h = field_health(store[f].view(), grid);
    if (!h.finite)
      return {exit_blowup, step, t, "the initial state of field '" + f + "' is not finite at " + cell_text(grid, h.bad_cell)};
    reference[f] = std::max(model.reference_scale(f), h.max_abs);
  }

  if (!checkpoint) write_output();
  const long long first_step = step;
  // The next snapshot time after t: the next multiple of output.interval, the next of
  // output.times, or t_end, whichever comes first.
  auto next_output_time = [&](double now) {
    const double eps = 1e-12 * std::max(1.0, tc.t_end);
    double next = tc.t_end;
    if (oc.interval > 0) {
      const double k = std::floor((now + eps) / oc.interval) + 1.0;
      next = std::min(next, k * oc.interval);
    }
    for (double tau : oc.times)
      if (tau > now + eps) next = std::min(next, tau);
    return next;
  };

  StopSignals signals;
  if (opt.profile) {
    profile::reset();
    profile::enabled = true;
  }
  auto last_checkpoint = std::chrono::steady_clock::now();
  const double t_scale = std::max(1.0, tc.t_end);
  std::string finished;  // why the run ended, marked on its final checkpoint

  while (t < tc.t_end && step < tc.max_steps) {
    const double t_target = next_output_time(t);
    DtLimit lim = model.stable_dt(t);
    double dt = lim.dt;
    if (!(dt > 0)) return {exit_blowup, step, t, "no valid time step at t = " + num(t) + " s (" + lim.what + " gives dt = " + num(dt) + ")", first_step};
    const double remaining = t_target - t;
    bool landing = false;
    if (dt >= remaining * (1 - 1e-12) || remaining <= 1e-12 * t_scale) {
      dt = remaining;
      landing = true;
    } else if (2 * dt > remaining && lim.what != "fixed dt") {
      dt = 0.5 * remaining;  // two equal steps instead of a full one and a sliver
    }

    model.step(t, dt);

    if (const std::string bad = model.candidate_problem(); !bad.empty()) {
      write_checkpoint("last_good.h5");
      std::ostringstream why;
      why << "invalid state at step " << step + 1 << ", t = " << num(t + dt) << " s (dt = " << num(dt) << " s, " << lim.what
          << "): " << bad << "; the last good state (step " << step << ", t = " << num(t) << " s) is in "
          << (out / "last_good.h5").string();
      if (log) progress.message("error: " + why.str());
      return {exit_blowup, step, t, why.str(), first_step};
    }

    if ((step + 1) % rc.check_interval == 0 || landing) {
      for (const auto& [name, cand] : model.candidates()) {
        const FieldHealth h = field_health(store[cand].view(), grid);
        const double limit = rc.blowup_growth * reference[name];
        if (h.finite && h.max_abs <= limit) continue;
        write_checkpoint("last_good.h5");
        std::ostringstream why;
        why << "blow-up at step " << step + 1 << ", t = " << num(t + dt) << " s (dt = " << num(dt)
            << " s, " << lim.what << "): field '" << name << "' ";
        if (!h.finite)
          why << "is not finite at " << cell_text(grid, h.bad_cell);
        else
          why << "reached |" << name << "| = " << num(h.max_abs) << " at " << cell_text(grid, h.max_cell)
              << ", more than run.blowup_growth = " << num(rc.blowup_growth) << " times its scale "
              << num(reference[name]);
        why << "; the last good state (step " << step << ", t = " << num(t) << " s) is in "
            << (out / "last_good.h5").string();
        if (log) progress.message("error: " + why.str());
        return {exit_blowup, step, t, why.str(), first_step};
      }
    }
    model.commit();
    t = landing ? t_target : t + dt;
    // A fixed dt that divides the interval up to rounding lands there instead of taking a sliver step.
    if (!landing && t_target - t <= 1e-9 * dt) {
      t = t_target;
      landing = true;
    }
    ++step;
    if (log) progress.update(step, t, dt, lim.what);

    if (landing && std::fabs(t - t_target) <= 1e-12 * t_scale) write_output();

    if (g_stop_signal) {
      write_checkpoint("checkpoint.h5");
      const std::string why = std::string(g_stop_signal == SIGINT ? "interrupted" : "terminated") +
                              " at step " + std::to_string(step) + ", t = " + num(t) + " s; resume with --restart " +
                              (out / "checkpoint.h5").string();
      say(why);
      return {exit_interrupted, step, t, why, first_step};
    }
    std::string why_done;
    if (model.finished(why_done)) {
      say(why_done + " at step " + std::to_string(step) + ", t = " + num(t) + " s");
      if (entries.empty() || entries.back().time != t) write_output();
      finished = "steady";
      break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_checkpoint).count() >= oc.checkpoint_wall) {
      write_checkpoint("checkpoint.h5");
      last_checkpoint = now;
    }
  }

  if (finished.empty() && t >= tc.t_end) finished = "t_end";
  write_checkpoint("checkpoint.h5", finished);
  if (opt.profile) {
    profile::enabled = false;
    for (const auto& line : write_profile((out / "profile.csv").string(), step - first_step)) say(line);
  }
  model.write_files(out.string());
  if (t < tc.t_end && step >= tc.max_steps) say("stopped at time.max_steps = " + std::to_string(tc.max_steps) + ", t = " + num(t) + " s");
  const auto results = model.results(t);
  if (!results.empty()) {
    std::ostringstream csv;
    csv.precision(17);
    csv << "name,value,unit\n";
    for (const auto& r : results) {
      csv << r.name << "," << r.value << "," << r.unit << "\n";
      say(r.name + " = " + num(r.value) + (r.unit == "1" ? "" : " " + r.unit));
    }
    write_text_atomic((out / "summary.csv").string(), csv.str());
  }
  if (log) progress.finish(step, t);
  return {exit_ok, step, t, "", first_step};
}

}  // namespace

RunOutcome run_scene(LoadedScene& loaded, const RunOptions& opt) {
  // A restart is checked before anything is written, so that a checkpoint that is refused, or a
  // run that is already finished, leaves the output folder (often the checkpoint's own) as it was.
  std::optional<Snapshot> checkpoint;
  if (!opt.restart.empty()) {
    const Model& model = *loaded.model;
    try {
      checkpoint = read_snapshot(opt.restart);
    } catch (const std::runtime_error& e) {
      return {exit_invalid, 0, 0.0, std::string("cannot restart from ") + e.what() + "; nothing was written"};
    }
    const std::string bad = restart_mismatch(opt.restart, *checkpoint, model.name(), loaded.model->fields().grid(),
                                             model.state_fields());
    if (!bad.empty()) return {exit_invalid, 0, 0.0, bad + "; nothing was written"};
    const std::string stale = model.restart_refusal(model_reals(*checkpoint));
    if (!stale.empty()) return {exit_invalid, 0, 0.0, opt.restart + " " + stale + "; nothing was written"};
    const std::string done = nothing_left(*checkpoint, loaded.time);
    if (!done.empty()) return {exit_ok, checkpoint->meta.step, checkpoint->meta.time, done, checkpoint->meta.step};
  }
  try {
    return run(loaded, opt, checkpoint ? &*checkpoint : nullptr);
  } catch (const SceneError& e) {
    // A problem of the scene only its set-up can see (the mill's settled bed above the liquid).
    std::string what;
    for (const auto& p : e.problems()) what += (what.empty() ? "" : "; ") + p;
    return {exit_invalid, 0, 0.0, "invalid scene: " + what};
  } catch (const std::runtime_error& e) {
    // A file that could not be written (a full disk, a read-only folder): the files already in
    // the folder are complete, the temporary is gone, and the message names the file.
    return {exit_failure, 0, 0.0, e.what()};
  }
}

}  // namespace slurry
