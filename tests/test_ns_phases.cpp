// The incompressible stepper as a momentum phase: several in one field store, the operations a
// model composes (extra force, projection coefficient and source), a step that leaves the time
// level alone until commit(), the pressure in Pa, and restarts that end bit for bit where the
// uninterrupted run does, and the kinetic energy its consistent transport books.
#include <doctest/doctest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <thread>
#include <map>
#include <string>
#include <vector>

#include "core/boundary.hpp"
#include "core/parallel.hpp"
#include "core/snapshot.hpp"
#include "scene_helpers.hpp"
#include "solvers/ns_stepper.hpp"

using namespace slurry;
namespace fs = std::filesystem;

namespace {

const double two_pi = 2 * pi;

Grid periodic_box(int n) { return Grid::make(Geometry::cartesian2, {n, n, 1}, {0, 0, 0}, {two_pi, two_pi, 0}, 2); }

// Taylor-Green (U0 = L0 = 1) into the phase's velocity fields.
void taylor_green(FieldStore& s, const NsStepper& ns) {
  const Grid& g = s.grid();
  const View u = s[ns.velocity()[0]].view(), v = s[ns.velocity()[1]].view();
  for (int j = 0; j < g.n[1]; ++j)
    for (int i = 0; i < g.n[0]; ++i) {
      u(i, j) = -std::cos(g.centre(0, i)) * std::sin(g.centre(1, j));
      v(i, j) = std::sin(g.centre(0, i)) * std::cos(g.centre(1, j));
    }
}

NsOptions tg_options(const std::string& prefix, double nu) {
  NsOptions o;
  o.prefix = prefix;
  o.mu = nu;
  o.pressure.pcg = true;
  o.pressure.tol = 1e-11;
  return o;
}

std::vector<double> interior(const FieldStore& s, const std::string& f) {
  const Grid& g = s.grid();
  const ConstView v = s[f].view();
  std::vector<double> out;
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) out.push_back(v(i, j, k));
  return out;
}

void run_steps(NsStepper& ns, int steps, double dt) {
  for (int n = 0; n < steps; ++n) {
    REQUIRE(ns.step(dt).converged);
    ns.commit();
  }
}

// Runs the slurry binary with `args`; returns its pid.
pid_t spawn_slurry(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  std::string bin = SLURRY_BINARY;
  argv.push_back(bin.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, bin.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  REQUIRE(rc == 0);
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

}  // namespace

TEST_CASE("ns.phases_side_by_side_in_one_store") {
  // Two phases with their own prefixes and viscosities in one store each end exactly where the
  // same phase ends alone: nothing of one is read or written by the other.
  const Grid g = periodic_box(32);
  FieldStore both(g);
  NsStepper a(both, BoundarySet{}, tg_options("a_", 0.05));
  NsStepper b(both, BoundarySet{}, tg_options("b_", 0.2));
  CHECK(a.velocity()[0] == "a_u");
  CHECK(b.field("p") == "b_p");
  for (const auto& f : a.state()) CHECK(f.rfind("a_", 0) == 0);
  taylor_green(both, a);
  taylor_green(both, b);
  a.project_initial();
  b.project_initial();
  for (int n = 0; n < 20; ++n) {  // interleaved, as a model would step them
    a.step(0.02);
    b.step(0.02);
    a.commit();
    b.commit();
  }
  for (const auto& [prefix, nu] : std::vector<std::pair<std::string, double>>{{"a_", 0.05}, {"b_", 0.2}}) {
    FieldStore alone(g);
    NsStepper c(alone, BoundarySet{}, tg_options("", nu));
    taylor_green(alone, c);
    c.project_initial();
    run_steps(c, 20, 0.02);
    for (const auto& f : c.state()) CHECK(interior(alone, f) == interior(both, prefix + f));
  }
  // The two viscosities really differ: the phases are not one field twice.
  CHECK(interior(both, "a_u") != interior(both, "b_u"));
}

TEST_CASE("ns.step_changes_no_state_before_commit") {
  // Heun and BCG, one fluid and two: after step() every time-level field is what it was.
  for (const bool bcg : {false, true}) {
    for (const bool two : {false, true}) {
      CAPTURE(bcg);
      CAPTURE(two);
      const Grid g = Grid::make(Geometry::cartesian2, {24, 24, 1}, {0, 0, 0}, {1, 1, 0}, 2);
      FieldStore s(g);
      BoundarySet bc;
      for (auto& f : bc.face) f.type = BcType::no_slip;
      bc.face[y_hi].velocity = {1.0, 0.0, 0.0};
      NsOptions o;
      o.rho = 1000;
      o.mu = 1.0;
      o.bcg = bcg;
      o.two_fluid = two;
      o.gravity = {0, -9.81, 0};
      o.viscous = ViscousScheme::crank_nicolson;
      o.pressure.pcg = true;
      NsStepper ns(s, bc, o);
      if (two) {
        const View al = s["alpha"].view();
        for (int j = 0; j < 24; ++j)
          for (int i = 0; i < 24; ++i) al(i, j) = g.centre(1, j) < 0.4 + 0.2 * g.centre(0, i) ? 1.0 : 0.0;
      }
      // The time level is what a restart needs, named here independently of the stepper's list.
      std::vector<std::string> expected = {"u", "v", "gp_x", "gp_y", "p", "phi", "U_adv_x", "U_adv_y"};
      if (two) expected.push_back("alpha");
      if (bcg) expected.push_back("phi_adv");
      for (const auto& f : expected) CHECK(std::find(ns.state().begin(), ns.state().end(), f) != ns.state().end());
      CHECK(ns.state().size() == expected.size());
      ns.project_initial();
      run_steps(ns, 3, 2e-3);
      std::map<std::string, std::vector<double>> before;
      for (const auto& f : ns.state()) before[f] = interior(s, f);
      ns.step(2e-3);
      for (const auto& f : ns.state()) {
        CAPTURE(f);
        CHECK(interior(s, f) == before[f]);
      }
      // ... and the candidates are a different, later time level.
      ns.commit();
      CHECK(interior(s, "u") != before["u"]);
      CHECK(interior(s, "p") != before["p"]);
    }
  }
}

TEST_CASE("ns.extra_force_accelerates_as_newton_says") {
  // A uniform extra acceleration a_x on a periodic box at rest: u = a_x t exactly, v = 0. A
  // gradient force (the projection must remove it) alongside leaves that unchanged.
  const Grid g = periodic_box(16);
  FieldStore s(g);
  NsStepper ns(s, BoundarySet{}, tg_options("f_", 0.1));
  s.add("fx", "m/s^2");
  s.add("fy", "m/s^2");
  const View fx = s["fx"].view(), fy = s["fy"].view();
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 16; ++i) {
      fx(i, j) = 2.0 + 0.3 * std::cos(g.centre(0, i));   // the cosine is a gradient: projected away
      fy(i, j) = 0.0;
    }
  ns.set_extra_force({"fx", "fy"});
  ns.project_initial();
  run_steps(ns, 25, 0.02);
  const double t = 25 * 0.02;
  double eu = 0, ev = 0;
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 16; ++i) {
      eu = std::max(eu, std::fabs(s["f_u"].view()(i, j) - 2.0 * t));
      ev = std::max(ev, std::fabs(s["f_v"].view()(i, j)));
    }
  MESSAGE("uniform force: |u - a t| = " << eu << ", |v| = " << ev);
  CHECK(eu < 1e-9);
  CHECK(ev < 1e-9);
  CHECK_THROWS_AS(ns.set_extra_force({"fx"}), std::invalid_argument);
  CHECK_THROWS_AS(ns.set_extra_force({"fx", "nope"}), std::invalid_argument);
}

TEST_CASE("ns.projection_source_sets_the_divergence") {
  // A caller's source S = A sin x sin y [1/s]: the advecting face velocities of every step have
  // sum_f A_f U_f / V = S to the solver's tolerance (Heun and BCG); without the source they
  // would be divergence-free.
  for (const bool bcg : {false, true}) {
    CAPTURE(bcg);
    const Grid g = periodic_box(32);
    FieldStore s(g);
    NsOptions o = tg_options("", 0.1);
    o.bcg = bcg;
    NsStepper ns(s, BoundarySet{}, o);
    const View src = s.add("S", "1/s").view();
    const double A = 0.5;
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 32; ++i) src(i, j) = A * std::sin(g.centre(0, i)) * std::sin(g.centre(1, j));
    ns.set_projection_source("S");
    ns.project_initial();
    run_steps(ns, 5, 0.02);
    const ConstView ux = s["U_adv_x"].view(), uy = s["U_adv_y"].view();
    double err = 0;
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 32; ++i) {
        const double div = (ux(i + 1, j) - ux(i, j)) / g.h[0] + (uy(i, j + 1) - uy(i, j)) / g.h[1];
        err = std::max(err, std::fabs(div - src(i, j)));
      }
    MESSAGE("max |div U - S| = " << err << " 1/s (S up to " << A << ")");
    CHECK(err < 1e-7 * A);
    CHECK_THROWS_AS(ns.set_projection_source("nope"), std::invalid_argument);
  }
}

TEST_CASE("ns.pressure_with_the_callers_coefficient") {
  // A stratified column at rest: the caller's beta = 1 / rho(y), rho = 1000 + 500 y / H. The
  // fluid stays at rest and p is the hydrostatic integral of that rho (exact for linear rho:
  // the face values are the midpoint rule), not the phase's own rho0 g depth.
  const int n = 32;
  const double H = 1.0, g0 = 9.81;
  const Grid g = Grid::make(Geometry::cartesian2, {8, n, 1}, {0, 0, 0}, {0.25, H, 0}, 2);
  FieldStore s(g);
  BoundarySet bc;
  for (auto& f : bc.face) f.type = BcType::no_slip;
  bc.face[x_lo].type = bc.face[x_hi].type = BcType::periodic;
  NsOptions o;
  o.rho = 1000;
  o.mu = 1e-3;
  o.gravity = {0, -g0, 0};
  o.viscous = ViscousScheme::crank_nicolson;
  o.pressure.pcg = true;
  o.pressure.tol = 1e-12;
  NsStepper ns(s, bc, o);
  auto rho = [&](double y) { return 1000.0 + 500.0 * y / H; };
  const View bx = s.add("bx", "m^3/kg").view(), by = s.add("by", "m^3/kg").view();
  for (int j = -2; j < n + 2; ++j)
    for (int i = -2; i < 8 + 2; ++i) {
      bx(i, j) = 1.0 / rho(g.centre(1, j));
      by(i, j) = 1.0 / rho(g.face(1, j));
    }
  ns.set_projection_coefficient({"bx", "by"});
  ns.project_initial();
  run_steps(ns, 20, 1e-3);
  const ConstView p = s["p"].view();
  double err = 0, umax = 0;
  for (int j = 0; j < n; ++j) {
    // p(y_j) - p(y_top) = g sum over the faces between: rho(face) h
    double exact = 0;
    for (int m = j + 1; m < n; ++m) exact += g0 * rho(g.face(1, m)) * g.h[1];
    for (int i = 0; i < 8; ++i) {
      err = std::max(err, std::fabs((p(i, j) - p(i, n - 1)) - exact));
      umax = std::max({umax, std::fabs(s["u"].view()(i, j)), std::fabs(s["v"].view()(i, j))});
    }
  }
  const double scale = g0 * 1250.0 * H;
  MESSAGE("stratified column: max |p - hydrostatic| = " << err << " Pa of " << scale << " Pa; max |u| = " << umax << " m/s");
  CHECK(err < 1e-8 * scale);
  CHECK(umax < 1e-10);
}

TEST_CASE("ns.pressure_taylor_green_second_order") {
  // p = -(rho U0^2 / 4)(cos 2x + cos 2y) exp(-4 nu t) up to a constant, for Heun and BCG.
  for (const bool bcg : {false, true}) {
    CAPTURE(bcg);
    double err[3] = {0, 0, 0};
    const int ns_[3] = {32, 64, 128};
    const double nu = 0.05, t_end = 0.5;
    for (int r = 0; r < 3; ++r) {
      const int n = ns_[r];
      const Grid g = periodic_box(n);
      FieldStore s(g);
      NsOptions o = tg_options("", nu);
      o.bcg = bcg;
      o.viscous = ViscousScheme::crank_nicolson;
      NsStepper ns(s, BoundarySet{}, o);
      taylor_green(s, ns);
      ns.project_initial();
      const int steps = 10 * n / 32 * 4;   // dt proportional to h (CFL 0.4 at 32^2 ~ 0.078)
      run_steps(ns, steps, t_end / steps);
      const ConstView p = s["p"].view();
      const double decay = std::exp(-4 * nu * t_end);
      double mean_p = 0, mean_e = 0;
      auto exact = [&](int i, int j) { return -0.25 * (std::cos(2 * g.centre(0, i)) + std::cos(2 * g.centre(1, j))) * decay; };
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          mean_p += p(i, j);
          mean_e += exact(i, j);
        }
      mean_p /= n * n;
      mean_e /= n * n;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) err[r] = std::max(err[r], std::fabs((p(i, j) - mean_p) - (exact(i, j) - mean_e)));
    }
    const double order = std::log2(err[1] / err[2]);  // 32 -> 64: 1.59 (Heun), 1.79 (BCG): not yet asymptotic
    const std::string name = bcg ? "BCG" : "Heun";
    MESSAGE(name << ": pressure error " << err[0] << " (32^2), " << err[1] << " (64^2) " << err[2] << " Pa (128^2); order " << order);
    CHECK(err[2] < 2.5e-3 * 0.5);   // of the amplitude 0.5 Pa; measured 1.03e-3 (Heun), 1.05e-3 (BCG)
    CHECK(order > 1.85);            // measured 1.89 (Heun), 1.95 (BCG)
  }
}

TEST_CASE("ns.restart_ends_bit_for_bit") {
  // Stopped at an odd step and resumed from its checkpoint, each kind of NS run ends with every
  // field of its checkpoint identical to the uninterrupted run's.
  struct Case {
    const char* name;
    const char* scene;
    std::vector<std::string> sets;
  };
  const std::vector<Case> cases = {
      {"heun_one_fluid", "taylor_green.toml", {"grid.n=[24,24]", "time.t_end=0.6", "time.cfl=0.2", "output.interval=0"}},
      {"bcg_one_fluid", "taylor_green.toml",
       {"grid.n=[24,24]", "time.t_end=0.6", "time.cfl=0.2", "output.interval=0", "ns.scheme=bcg", "ns.viscous=crank_nicolson"}},
      {"heun_two_fluids", "dam_break.toml", {"grid.n=[40,15]", "time.t_end=0.03", "output.interval=0"}},
      {"bcg_two_fluids", "dam_break.toml", {"grid.n=[40,15]", "time.t_end=0.03", "output.interval=0", "ns.scheme=bcg"}},
      {"axisymmetric_swirl", "couette.toml", {"time.t_end=0.6", "ns.steady_tol=0", "ns.viscous=crank_nicolson"}},
      // An outflow's last faces (gp and U_adv at x_hi, which no cell holds) ride in _last fields.
      {"inflow_outflow", "channel.toml", {"grid.n=[32,8]", "time.t_end=3", "ns.steady_tol=0", "output.interval=0"}},
  };
  for (const Case& c : cases) {
    const std::string case_name = c.name;
    CAPTURE(case_name);
    const std::string file = std::string(SLURRY_SOURCE_DIR) + "/scenes/" + c.scene;
    const auto dir = test::scratch_dir(std::string("ns_restart_") + c.name);
    const test::Ran full = test::run_file(file, c.sets, (dir / "full").string());
    REQUIRE(full.outcome.code == exit_ok);
    REQUIRE(full.outcome.step > 8);
    auto first = c.sets;
    first.push_back("time.max_steps=" + std::to_string(full.outcome.step / 2 | 1));
    const test::Ran part = test::run_file(file, first, (dir / "split").string());
    REQUIRE(part.outcome.code == exit_ok);
    REQUIRE(part.outcome.step == (full.outcome.step / 2 | 1));
    const test::Ran rest = test::run_file(file, c.sets, (dir / "split").string(), (dir / "split" / "checkpoint.h5").string());
    REQUIRE(rest.outcome.code == exit_ok);
    CHECK(rest.outcome.first_step == part.outcome.step);  // it did resume, not start again
    CHECK(rest.outcome.step == full.outcome.step);
    CHECK(rest.outcome.t == full.outcome.t);
    const Snapshot a = read_snapshot((dir / "full" / "checkpoint.h5").string());
    const Snapshot b = read_snapshot((dir / "split" / "checkpoint.h5").string());
    REQUIRE(a.fields.size() == b.fields.size());
    CHECK(a.fields.count("p") == 1);
    for (const auto& [name, f] : a.fields) {
      CAPTURE(name);
      CHECK(f.values == b.fields.at(name).values);
    }
  }
}

TEST_CASE("ns.sigkill_then_restart_ends_bit_for_bit") {
  // A two-fluid run killed outright at a random moment (after its first checkpoint), resumed
  // from the last checkpoint it wrote, ends identical to the run that was never interrupted.
  const auto dir = test::scratch_dir("ns_sigkill");
  const std::string scene = std::string(SLURRY_SOURCE_DIR) + "/scenes/dam_break.toml";
  const std::vector<std::string> sets = {"--set", "grid.n=[80,30]", "--set", "time.t_end=0.15", "--set", "output.interval=0.05",
                                         "--set", "output.checkpoint_wall=0.02", "--threads", "1"};
  auto args = [&](const std::string& out, const std::string& restart) {
    std::vector<std::string> a = {"run", scene, "--out", out};
    a.insert(a.end(), sets.begin(), sets.end());
    if (!restart.empty()) {
      a.push_back("--restart");
      a.push_back(restart);
    }
    return a;
  };
  const auto t0 = std::chrono::steady_clock::now();
  REQUIRE(wait_exit(spawn_slurry(args((dir / "full").string(), ""))) == 0);
  const double full_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::random_device rd;
  const unsigned seed = rd();
  std::mt19937 rng(seed);
  const fs::path kill_dir = dir / "killed", ckpt = kill_dir / "checkpoint.h5";
  const pid_t pid = spawn_slurry(args(kill_dir.string(), ""));
  for (int n = 0; n < 2000 && !fs::exists(ckpt); ++n) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  const double delay = std::uniform_real_distribution<double>(0.0, 0.6 * full_s)(rng);
  MESSAGE("uninterrupted run " << full_s << " s; SIGKILL " << delay << " s after the first checkpoint (seed " << seed << ")");
  std::this_thread::sleep_for(std::chrono::duration<double>(delay));
  kill(pid, SIGKILL);
  const int killed = wait_exit(pid);
  REQUIRE(fs::exists(ckpt));
  REQUIRE(killed == -SIGKILL);  // the delay is at most 0.6 of the uninterrupted run
  const Snapshot at_kill = read_snapshot(ckpt.string());   // complete and readable
  MESSAGE("resuming from step " << at_kill.meta.step << ", t = " << at_kill.meta.time << " s");
  REQUIRE(at_kill.meta.step > 0);
  // A run that started again from t = 0 would end the same: that it resumed shows in the first
  // snapshot, which a fresh start rewrites (a new file: every file is renamed into place).
  struct stat before {}, after {};
  REQUIRE(stat((kill_dir / "snapshot_000000.h5").c_str(), &before) == 0);
  REQUIRE(wait_exit(spawn_slurry(args(kill_dir.string(), ckpt.string()))) == 0);
  REQUIRE(stat((kill_dir / "snapshot_000000.h5").c_str(), &after) == 0);
  CHECK(before.st_ino == after.st_ino);

  const Snapshot a = read_snapshot((dir / "full" / "checkpoint.h5").string());
  const Snapshot b = read_snapshot(ckpt.string());
  CHECK(at_kill.meta.step < a.meta.step);
  CHECK(a.meta.step == b.meta.step);
  CHECK(a.meta.time == b.meta.time);
  REQUIRE(a.fields.size() == b.fields.size());
  for (const auto& [name, f] : a.fields) {
    CAPTURE(name);
    CHECK(f.values == b.fields.at(name).values);
  }
  // The snapshots written after the restart match too.
  const Snapshot sa = read_snapshot((dir / "full" / "snapshot_000003.h5").string());
  const Snapshot sb = read_snapshot((kill_dir / "snapshot_000003.h5").string());
  CHECK(sa.fields.at("u").values == sb.fields.at("u").values);
  CHECK(sa.fields.at("p").values == sb.fields.at("p").values);
}

TEST_CASE("ns.pressure_hydrostatic_pool_two_fluids") {
  // Suspension (1700 kg/m^3) 0.1 m deep under 0.1 m of air (1.2 kg/m^3), at rest: after 200 steps
  // p(y) - p(top) is rho g depth on both sides of the interface, the air's weight above it and
  // the suspension's below (the interface on a face: exact to round-off).
  const auto dir = test::scratch_dir("ns_pool_pressure");
  const test::Ran r = test::run_file(std::string(SLURRY_SOURCE_DIR) + "/scenes/dam_break.toml",
                                     {"grid.n=[16,32]", "grid.hi=[0.1,0.2]", "ns.liquid_lo=[0.0,0.0]", "ns.liquid_hi=[0.1,0.1]",
                                      "ns.rho=1700", "ns.mu=0.02", "time.max_steps=200", "time.t_end=100", "output.interval=0"},
                                     dir.string());
  REQUIRE(r.outcome.code == exit_ok);
  REQUIRE(r.outcome.step == 200);
  const Snapshot s = read_snapshot((dir / "checkpoint.h5").string());
  const std::vector<double>& p = s.fields.at("p").values;
  const double g0 = 9.81, h = 0.2 / 32, top = 0.2;
  auto exact = [&](double y) {  // p(y) - p(top) with p(top) = 0
    return y >= 0.1 ? 1.2 * g0 * (top - y) : 1.2 * g0 * 0.1 + 1700 * g0 * (0.1 - y);
  };
  double err = 0;
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 16; ++i) {
      const double y = (j + 0.5) * h, y_top = 0.2 - 0.5 * h;
      err = std::max(err, std::fabs((p[std::size_t(j * 16 + i)] - p[std::size_t(31 * 16 + i)]) - (exact(y) - exact(y_top))));
    }
  MESSAGE("pool: max |p - rho g depth| = " << err << " Pa (bottom " << exact(0.5 * h) << " Pa)");
  CHECK(err < 1e-9 * 1700 * g0 * 0.1);
  CHECK(r.results.at("max_speed") < 1e-10);  // measured 2.7e-12 m/s
}

TEST_CASE("ns.vof_time_step_is_the_sweeps_bound_on_axisymmetric_grids") {
  // Liquid flowing out of the axis: U_r on the face r = h, from the first radial cell, whose
  // A / V is 2 / h. The stepper's dt must keep that swept fraction <= 0.4 (a bound from the cell
  // velocity |u| / h allows 0.8, where the sweeps' boundedness is no longer guaranteed), and
  // alpha, advanced with that dt, stays in [0, 1].
  const int nr = 16, nz = 16;
  const double h = 0.01;
  const Grid g = Grid::make(Geometry::axisymmetric, {nr, nz, 1}, {0, 0, 0}, {nr * h, nz * h, 0}, 2);
  FieldStore s(g);
  BoundarySet bc;
  bc.face[x_lo].type = BcType::axis;
  bc.face[x_hi].type = bc.face[y_lo].type = bc.face[y_hi].type = BcType::no_slip;
  NsOptions o;
  o.two_fluid = true;
  o.rho = 1000;
  o.mu = 1e-3;
  o.viscous = ViscousScheme::crank_nicolson;
  NsStepper ns(s, bc, o);
  // A radial jet from the axis in a band of rows, returning along the outer wall: the state's
  // face velocities as the VOF will see them, and cell velocities their means.
  const double U0 = 1.0;
  const View Ur = s["U_adv_x"].view(), u = s["u"].view(), al = s["alpha"].view();
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i <= nr; ++i) Ur(i, j) = (i >= 1 && i <= 2 && j >= 6 && j < 10) ? U0 : 0.0;
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nr; ++i) {
      u(i, j) = 0.5 * (Ur(i, j) + Ur(i + 1, j));
      al(i, j) = i < 1 ? 1.0 : 0.0;   // liquid in the axis cells only: the jet empties them
    }
  const StableDt lim = ns.stable_dt(0.9);
  CHECK(std::string(lim.limit) == "VOF sweep fraction 0.4");
  const double swept = U0 * lim.dt * g.face_area(0, 1, 0, 0) / g.cell_volume(0, 0, 0);
  double umax = 0;
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nr; ++i) umax = std::max(umax, std::fabs(u(i, j)));
  const double dt_cell = 0.4 * h / umax;   // the old bound, from the cell velocities
  MESSAGE("dt = " << lim.dt << " s, swept fraction of the first radial cell " << swept << "; |u|/h would allow dt = " << dt_cell << " s");
  CHECK(swept <= 0.4 * (1 + 1e-12));
  CHECK(swept >= 0.4 * (1 - 1e-12));   // and it is that face that binds
  VofAdvection vof(s, "alpha", bc, {});
  s.add("alpha_out", "1");
  auto range = [&](double dt) {
    vof.advance("alpha", "alpha_out", s["U_adv_x"].view(), s["U_adv_y"].view(), ConstView{}, dt);
    double amin = 1, amax = 0;
    for (int j = 0; j < nz; ++j)
      for (int i = 0; i < nr; ++i) {
        amin = std::min(amin, s["alpha_out"].view()(i, j));
        amax = std::max(amax, s["alpha_out"].view()(i, j));
      }
    return std::pair<double, double>{amin, amax};
  };
  const auto ok = range(lim.dt);
  CHECK(ok.first >= -1e-12);
  CHECK(ok.second <= 1 + 1e-12);
  // (This one sweep stays in [0, 1] even at the old dt, swept fraction 0.8: THINC with the
  // Weymouth-Yue term is bounded there in practice, guaranteed only at <= 1/2; what the test can
  // catch is the bound itself, above.)
  CHECK(lim.dt < 0.75 * dt_cell);
}

namespace {
// The suspension (1200 kg/m^3) of the transport ledgers' streams: two fluids, the consistent
// momentum transport, no viscosity to speak of, gravity 1 m/s^2 along the stream.
NsOptions ledger_stream_options() {
  NsOptions o;
  o.rho = 1200;
  o.mu = 1e-12;
  o.two_fluid = true;
  o.momentum = MomentumTransport::consistent;
  o.gravity = {1.0, 0, 0};
  o.pressure.pcg = true;
  return o;
}
}  // namespace

TEST_CASE("ns.consistent_transport_books_upwinds_kinetic_energy_loss") {
  // NsStepper::last_transport_energy against explicit upwind's exact discrete loss: suspension
  // filling a periodic box streams at u = U with a transverse v = A sin(2 pi x / L), and gravity
  // along the stream accelerates it (its work, 370-580 times the loss here, is the stages', not
  // the transport's). The sweeps carry v with the mass through the x faces only (the y faces'
  // flux is the same on every row), so with upwind slopes each step takes v_i -> v_i - c (v_i -
  // v_{i-1}), c = U^n dt / h by the step's face velocities, and the kinetic energy by 1/2 rho c
  // (1 - c) sum (v_i - v_{i-1})^2 V exactly. A ledger of the whole step, or of the stages'
  // velocity, books gravity's work too. With van Leer's slopes the ledger is the change of v's
  // kinetic energy (viscosity 1e-12 of the scheme's; gravity does no work on v).
  const int n = 32;
  const double L = 1.0, U = 1.0, A = 0.1, h = L / n;
  for (const Reconstruction r : {Reconstruction::upwind, Reconstruction::van_leer}) {
    for (const double c : {0.1, 0.4}) {
      CAPTURE(int(r));
      CAPTURE(c);
      const Grid g = Grid::make(Geometry::cartesian2, {n, 4, 1}, {0, 0, 0}, {L, 4 * h, 0}, 2);
      FieldStore s(g);
      BoundarySet bc;
      for (auto& f : bc.face) f.type = BcType::periodic;
      NsOptions o = ledger_stream_options();
      o.advection = r;
      NsStepper ns(s, bc, o);
      const View al = s["alpha"].view(), u = s["u"].view(), v = s["v"].view();
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < n; ++i) {
          al(i, j) = 1.0;
          u(i, j) = U;
          v(i, j) = A * std::sin(2 * pi * g.centre(0, i) / L);
        }
      ns.project_initial();
      auto kinetic = [&](const char* q) {
        const ConstView a = s[q].cview();
        double e = 0;
        for (int j = 0; j < 4; ++j)
          for (int i = 0; i < n; ++i) e += 0.5 * o.rho * a(i, j) * a(i, j) * g.cell_volume(i, j, 0);
        return e;
      };
      const double dt = c * h / U;
      double ledger = 0, upwind = 0, change_v = 0, change = 0;
      for (int step = 0; step < 8; ++step) {
        const ConstView b = s["v"].cview(), Uf = s["U_adv_x"].cview();
        for (int j = 0; j < 4; ++j)
          for (int i = 0; i < n; ++i) {
            const double dv = b(i, j) - b((i + n - 1) % n, j), ci = Uf(i, j) * dt / h;
            upwind += 0.5 * o.rho * ci * (1.0 - ci) * dv * dv * g.cell_volume(i, j, 0);
          }
        const double before_v = kinetic("v"), before = before_v + kinetic("u");
        ns.step(dt);
        ledger += ns.last_transport_energy();
        ns.commit();
        change_v += kinetic("v") - before_v;
        change += kinetic("v") + kinetic("u") - before;
      }
      MESSAGE(std::string(r == Reconstruction::upwind ? "upwind" : "van Leer") << ", c " << c << ": ledger " << ledger
                                                                               << " J/m, upwind's exact " << -upwind << ", v's kinetic energy's change "
                                                                               << change_v << ", the whole step's " << change);
      if (r == Reconstruction::upwind) {
        CHECK(upwind > 1e-3);
        CHECK(-ledger == doctest::Approx(upwind).epsilon(1e-9));
      }
      CHECK(std::fabs(ledger - change_v) < 1e-6 * upwind);
      CHECK(std::fabs(change - ledger) > 100.0 * upwind);  // (the test sees a whole step's ledger)
    }
  }
}

TEST_CASE("ns.transport_ledger_weighs_the_carried_velocity_with_the_new_mixture") {
  // As above, but the two fluids are mixed along the stream (alpha = 1/2 + sin / 4, densities
  // 1200 and 600 kg/m^3), so the mass each cell holds changes as it moves. u stays uniform, and
  // the transport keeps the mass, so the ledger is the change of v's kinetic energy with each
  // time level's own mixture density; weighted with rho^n at both levels it would miss
  // sum 1/2 (rho^{n+1} - rho^n) v^2 V, which the test checks it can see.
  const int n = 32;
  const double L = 1.0, U = 1.0, A = 0.1, h = L / n, c = 0.4, dt = c * h / U;
  const Grid g = Grid::make(Geometry::cartesian2, {n, 4, 1}, {0, 0, 0}, {L, 4 * h, 0}, 2);
  FieldStore s(g);
  BoundarySet bc;
  for (auto& f : bc.face) f.type = BcType::periodic;
  NsOptions o = ledger_stream_options();
  o.rho_air = 600;
  o.mu_air = 1e-12;
  NsStepper ns(s, bc, o);
  const View al = s["alpha"].view(), u = s["u"].view(), v = s["v"].view();
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < n; ++i) {
      al(i, j) = 0.5 + 0.25 * std::sin(2 * pi * g.centre(0, i) / L);
      u(i, j) = U;
      v(i, j) = A * std::sin(2 * pi * g.centre(0, i) / L + 1.0);
    }
  ns.project_initial();
  auto v_energy = [&] {
    const ConstView a = s["alpha"].cview(), b = s["v"].cview();
    double e = 0;
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < n; ++i) e += 0.5 * (a(i, j) * o.rho + (1 - a(i, j)) * o.rho_air) * b(i, j) * b(i, j) * g.cell_volume(i, j, 0);
    return e;
  };
  double ledger = 0, change = 0, level = 0;
  for (int step = 0; step < 8; ++step) {
    const std::vector<double> a0 = interior(s, "alpha");
    const double before = v_energy();
    ns.step(dt);
    ledger += ns.last_transport_energy();
    ns.commit();
    change += v_energy() - before;
    const ConstView a1 = s["alpha"].cview(), b = s["v"].cview();
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < n; ++i)
        level += 0.5 * (a1(i, j) - a0[std::size_t(j * n + i)]) * (o.rho - o.rho_air) * b(i, j) * b(i, j) * g.cell_volume(i, j, 0);
  }
  MESSAGE("ledger " << ledger << " J/m, v's kinetic energy's change " << change << ", the density's change's share " << level);
  CHECK(std::fabs(ledger - change) < 1e-6 * std::fabs(level));
  CHECK(std::fabs(level) > 1e-2 * std::fabs(change));
}
