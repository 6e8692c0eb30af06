// The granular phase (solvers/granular_stepper.hpp) through its scenes: homogeneous cooling
// against the exact T(t) with the integrator's order, steady simple shear against the derived
// friction and temperature (three rates, Bagnold scaling), the settled column against the ODE
// dP_Y/dz = -rho g, mass to round-off, the explicit pressure and dissipation failing where the
// semi-implicit and implicit ones survive, the sheared annulus, the silo's outlet, a 3-D box.

#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/snapshot.hpp"
#include "kernels/granular_laws.hpp"
#include "scene_helpers.hpp"

using namespace slurry;
using slurry::test::Ran;

namespace {

std::string scene(const std::string& name) { return std::string(SLURRY_SOURCE_DIR) + "/scenes/" + name; }

Ran run(const std::string& file, const std::vector<std::string>& sets, const std::string& tag) {
  return slurry::test::run_file(scene(file), sets, slurry::test::scratch_dir("granular_" + tag).string());
}

struct Profile {
  std::vector<double> y, rho, P, T;
};
Profile read_profile(const std::string& dir) {
  std::ifstream in(dir + "/profile.csv");
  Profile p;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    double v[6];
    char comma;
    ss >> v[0] >> comma >> v[1] >> comma >> v[2] >> comma >> v[3] >> comma >> v[4] >> comma >> v[5];
    p.y.push_back(v[0]);
    p.rho.push_back(v[1]);
    p.P.push_back(v[2]);
    p.T.push_back(v[3]);
  }
  return p;
}

// The glass beads of the scenes (d = 1 mm, 2500 kg/m^3, e = 0.9, rho_cp 1600, rho_co 1300, T_o 1).
granular::Material beads() { return granular::kinetic_theory(1e-3, 2500.0, 0.9, 1300.0, 1600.0, 1300.0, 1.0); }

}  // namespace

TEST_CASE("granular.cooling_follows_the_exact_temperature_at_second_order") {
  // Haff's law (kinetic regime, rho = 1000 < rho_co) over seven Haff times, and the dense regime
  // (rho = 1450) up to 3/4 of the finite time at which T reaches 0.
  struct Case {
    std::vector<std::string> sets;
    double dt;
  };
  for (const Case& c : {Case{{}, 2e-3}, Case{{"granular.rho0=1450", "granular.T0=1.0", "time.t_end=1e-3"}, 1e-4}}) {
    std::vector<double> err;
    for (int level = 0; level < 3; ++level) {
      std::vector<std::string> sets = c.sets;
      sets.push_back("time.dt=" + std::to_string(c.dt / (1 << level)));
      const Ran r = run("cooling.toml", sets, "cooling" + std::to_string(level));
      REQUIRE(r.outcome.code == 0);
      CHECK(r.results.at("cooling_T_exact") > 1e-3 * r.initial.at("T_mean"));  // far from the floor
      CHECK(std::fabs(r.results.at("mass_change_relative")) < 1e-14);
      err.push_back(std::fabs(r.results.at("cooling_error_relative")));
    }
    const double order1 = std::log2(err[0] / err[1]), order2 = std::log2(err[1] / err[2]);
    MESSAGE("cooling errors " << err[0] << " " << err[1] << " " << err[2] << ", orders " << order1 << " " << order2);
    CHECK(order2 > 1.9);
    CHECK(order2 < 2.1);
    CHECK(err[2] < 3e-3);
  }
}

TEST_CASE("granular.shear_friction_and_bagnold_scaling_at_three_rates") {
  // Kinetic regime: T = 2 eta0 gamma^2 / (3 eps0 rho^3) and tau / P = sqrt(3 eta0 eps0 rho / 2),
  // reached from T0 = 1e-4 (15 to 230 times too cold); P = P_K then scales as gamma^2.
  std::vector<double> P;
  const granular::Material m = beads();
  for (double U : {0.25, 0.5, 1.0}) {
    const std::string u = std::to_string(U);
    const Ran r = run("shear_cell.toml", {"boundary.y_hi.velocity=[" + u + ",0.0]", "boundary.y_lo.velocity=[-" + u + ",0.0]"},
                      "shear" + u);
    REQUIRE(r.outcome.code == 0);
    const double gamma = r.results.at("shear_rate");
    CHECK(gamma == doctest::Approx(2 * U / 0.01).epsilon(1e-3));
    CHECK(r.results.at("shear_friction_theory") == doctest::Approx(granular::steady_shear_friction(m, 1000.0)).epsilon(1e-4));
    CHECK(r.results.at("shear_friction") == doctest::Approx(r.results.at("shear_friction_theory")).epsilon(1e-3));
    CHECK(r.results.at("T_mean") == doctest::Approx(r.results.at("shear_T_theory")).epsilon(2e-3));
    CHECK(r.results.at("T_mean") > 10 * r.initial.at("T_mean"));  // found by the balance, not the start
    CHECK(std::fabs(r.results.at("mass_change_relative")) < 1e-13);
    P.push_back(r.results.at("P_mean"));
  }
  MESSAGE("P at gamma 50, 100, 200 1/s: " << P[0] << " " << P[1] << " " << P[2] << " Pa");
  CHECK(P[1] / P[0] == doctest::Approx(4.0).epsilon(5e-3));
  CHECK(P[2] / P[1] == doctest::Approx(4.0).epsilon(5e-3));
}

TEST_CASE("granular.dense_shear_friction_is_rate_independent") {
  // Above rho_co the same friction holds with P = P_K + P_Y; P_Y does not scale with the rate.
  std::vector<double> mu, P;
  for (double U : {0.25, 1.0}) {
    const std::string u = std::to_string(U);
    const Ran r = run("shear_cell.toml",
                      {"granular.rho0=1400", "boundary.y_hi.velocity=[" + u + ",0.0]", "boundary.y_lo.velocity=[-" + u + ",0.0]"},
                      "dense" + u);
    REQUIRE(r.outcome.code == 0);
    CHECK(r.results.at("shear_friction") == doctest::Approx(r.results.at("shear_friction_theory")).epsilon(2e-3));
    mu.push_back(r.results.at("shear_friction"));
    P.push_back(r.results.at("P_mean"));
  }
  CHECK(mu[1] == doctest::Approx(mu[0]).epsilon(2e-3));
  CHECK(P[1] / P[0] < 4.0);  // not Bagnold: the yield part is rate-independent
  CHECK(P[1] / P[0] > 1.0);
}

TEST_CASE("granular.settled_column_matches_the_hydrostatic_ode") {
  const std::string out = slurry::test::scratch_dir("granular_column").string();
  const Ran r = slurry::test::run_file(scene("column.toml"), {}, out);
  REQUIRE(r.outcome.code == 0);
  CHECK(std::fabs(r.results.at("mass_change_relative")) < 1e-13);
  CHECK(r.results.at("rho_max_over_rho_cp") < 1.0);   // also at the impact, where it peaks
  CHECK(r.results.at("rho_max_over_rho_cp") > 0.85);  // (it does come close)
  // The ODE dP_Y/dz = -rho g from rho = rho_co at the surface z_s down, z_s set by the mass.
  const granular::Material m = beads();
  const double g = 9.81;
  const Profile p = read_profile(out);
  const double h = p.y[1] - p.y[0];
  double M = 0;
  for (double x : p.rho) M += x * h;
  auto slope = [&](double rho) { return -rho * g / granular::pressure_density_derivative(m, rho, 0.0); };
  auto integrate = [&](double zs, std::vector<double>* at) {  // RK4 from zs down to 0; mass; samples at p.y
    const int n = 4000;
    const double dz = -zs / n;
    double rho = m.rho_co * (1 + 1e-12), z = zs, mass = 0;  // (dP_Y/drho jumps at rho_co)
    std::size_t next = p.y.size();
    while (next > 0 && p.y[next - 1] > zs) --next;
    for (int s = 0; s < n; ++s) {
      const double k1 = slope(rho), k2 = slope(rho + 0.5 * dz * k1), k3 = slope(rho + 0.5 * dz * k2), k4 = slope(rho + dz * k3);
      const double r1 = rho + dz / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      mass += -dz * 0.5 * (rho + r1);
      while (at && next > 0 && p.y[next - 1] >= z + dz) {
        const double w = (p.y[next - 1] - z) / dz;
        (*at)[next - 1] = rho + w * (r1 - rho);
        --next;
      }
      rho = r1;
      z += dz;
    }
    return mass;
  };
  double lo = 0.01, hi = 0.1;
  for (int it = 0; it < 60; ++it) {
    const double zs = 0.5 * (lo + hi);
    (integrate(zs, nullptr) > M ? hi : lo) = zs;
  }
  const double zs = 0.5 * (lo + hi);
  std::vector<double> ode(p.y.size(), 0.0);
  integrate(zs, &ode);
  double worst = 0;
  int compared = 0;
  for (std::size_t j = 0; j < p.y.size(); ++j) {
    if (p.y[j] > zs - 2 * h) continue;  // the surface cell and its neighbour
    worst = std::max(worst, std::fabs(p.rho[j] - ode[j]) / ode[j]);
    CHECK(p.T[j] < 1e-5);  // at rest: cold
    ++compared;
  }
  MESSAGE("surface at " << zs << " m; worst relative density deviation from the ODE " << worst << " over " << compared << " cells");
  CHECK(compared > 20);
  CHECK(worst < 1e-3);  // measured 1.5e-4, 5.4e-4, 1.4e-4 at 20, 40, 80 cells: set by the partly filled surface cell
  CHECK(p.rho[0] > m.rho_co + 50);  // compacted at the bottom (the ODE is not trivially met)
}

TEST_CASE("granular.mass_is_conserved_to_round_off_in_a_closed_box") {
  // A collapsing block in a closed box (no_slip and free-slip walls, Coulomb floor): grains fall,
  // spread and compact; mass to round-off, rho in [0, rho_cp).
  const Ran r = run("silo.toml",
                    {"granular.outlet=[]", "grid.n=[24,24]", "grid.hi=[0.1,0.1]", "granular.fill_lo=[0.0,0.0]",
                     "granular.fill_hi=[0.04,0.08]", "boundary.x_hi.type=free_slip", "granular.coulomb_walls=[\"y_lo\"]",
                     "time.t_end=0.3"},
                    "box");
  REQUIRE(r.outcome.code == 0);
  CHECK(std::fabs(r.results.at("mass_change_relative")) < 1e-13);
  CHECK(r.results.at("rho_min_over_run") >= 0.0);
  CHECK(r.results.at("rho_max_over_rho_cp") < 1.0);
}

TEST_CASE("granular.explicit_pressure_blows_up_near_close_packing_where_semi_implicit_survives") {
  // A packed column (rho0 = 1500, c = 14 m/s) at dt = 1e-3 s, 5.5 times the acoustic limit h / c.
  const std::vector<std::string> base = {"granular.rho0=1500", "granular.fill_hi=[0.01,0.1]", "time.dt=1e-3", "time.t_end=0.3"};
  auto with = [&](const std::string& p) {
    std::vector<std::string> s = base;
    s.push_back("granular.pressure=" + p);
    return s;
  };
  const Ran bad = run("column.toml", with("explicit"), "explicit");
  CHECK(bad.outcome.code == 3);
  CHECK(bad.outcome.message.find("close packing") != std::string::npos);
  CHECK(bad.outcome.message.find("c dt < h") != std::string::npos);
  const Ran good = run("column.toml", with("semi_implicit"), "semi");
  REQUIRE(good.outcome.code == 0);
  CHECK(good.results.at("rho_max_over_rho_cp") < 1.0);
  CHECK(std::fabs(good.results.at("mass_change_relative")) < 1e-13);
  // Within its acoustic limit the explicit pressure runs: the failure above is the CFL's.
  std::vector<std::string> small = with("explicit");
  small[2] = "time.dt=1e-4";
  small[3] = "time.t_end=0.02";
  CHECK(run("column.toml", small, "explicit_small").outcome.code == 0);
}

TEST_CASE("granular.explicit_dissipation_fails_when_eps_dt_exceeds_one_where_implicit_survives") {
  // Homogeneous cooling at dt = 0.05 s, eps dt = 3.5 at the start.
  const std::vector<std::string> base = {"time.dt=0.05", "time.t_end=0.5"};
  std::vector<std::string> ex = base, im = base;
  ex.push_back("granular.dissipation=explicit");
  im.push_back("granular.dissipation=implicit");
  const Ran bad = run("cooling.toml", ex, "diss_explicit");
  CHECK(bad.outcome.code == 3);
  CHECK(bad.outcome.message.find("temperature negative") != std::string::npos);
  CHECK(bad.outcome.message.find("eps dt = 3.5") != std::string::npos);
  const Ran good = run("cooling.toml", im, "diss_implicit");
  REQUIRE(good.outcome.code == 0);
  CHECK(good.results.at("T_mean") > 0.0);
  CHECK(std::fabs(good.results.at("cooling_error_relative")) < 0.2);  // 10 steps over a 600-fold decay
}

TEST_CASE("granular.sheared_annulus_keeps_the_friction_law_and_bagnold_scaling") {
  // Axisymmetric with swirl: beads between an inner cylinder turning at Omega and an outer one at
  // rest; the friction tau_r_theta / P over the middle of the gap, and P ~ Omega^2.
  std::vector<double> P;
  for (double U : {0.25, 0.5}) {
    const std::string u = std::to_string(U);
    const Ran r = run("annulus.toml", {"boundary.x_lo.velocity=[0.0,0.0," + u + "]"}, "annulus" + u);
    REQUIRE(r.outcome.code == 0);
    MESSAGE("annulus at " << U << " m/s: friction " << r.results.at("shear_friction") << " (theory "
                          << r.results.at("shear_friction_theory") << ")");
    CHECK(r.results.at("shear_friction") == doctest::Approx(r.results.at("shear_friction_theory")).epsilon(0.005));
    CHECK(std::fabs(r.results.at("mass_change_relative")) < 1e-13);
    P.push_back(r.results.at("P_mean"));
  }
  CHECK(P[1] / P[0] == doctest::Approx(4.0).epsilon(1e-3));
}

TEST_CASE("granular.silo_drains_through_its_outlet") {
  const Ran r = run("silo.toml", {"grid.n=[20,40]", "time.t_end=0.25", "output.interval=0.0"}, "silo");
  REQUIRE(r.outcome.code == 0);
  CHECK(std::fabs(r.results.at("mass_change_relative")) < 1e-13);  // (what left is counted)
  CHECK(r.results.at("mass_out") > 0.05 * r.initial.at("mass"));
  CHECK(r.results.at("discharge_rate") > 0.0);
  CHECK(r.results.at("rho_max_over_rho_cp") < 1.0);
}

TEST_CASE("granular.three_dimensional_cooling_and_shear") {
  // The 3-D path (z faces, z solves) on the exact cooling solution.
  const Ran r = run("cooling.toml",
                    {"grid.geometry=cartesian3", "grid.n=[4,4,4]", "grid.lo=[0.0,0.0,0.0]", "grid.hi=[0.02,0.02,0.02]",
                     "boundary.z_lo.type=periodic", "boundary.z_hi.type=periodic", "time.dt=5e-4"},
                    "cooling3d");
  REQUIRE(r.outcome.code == 0);
  CHECK(std::fabs(r.results.at("cooling_error_relative")) < 3e-5);
  // And simple shear with z faces and solves in play (periodic in x and z).
  const Ran s = run("shear_cell.toml",
                    {"grid.geometry=cartesian3", "grid.n=[4,16,4]", "grid.lo=[0.0,0.0,0.0]", "grid.hi=[0.0025,0.01,0.0025]",
                     "boundary.z_lo.type=periodic", "boundary.z_hi.type=periodic", "boundary.y_lo.velocity=[-0.5,0.0,0.0]",
                     "boundary.y_hi.velocity=[0.5,0.0,0.0]"},
                    "shear3d");
  REQUIRE(s.outcome.code == 0);
  CHECK(s.results.at("shear_friction") == doctest::Approx(s.results.at("shear_friction_theory")).epsilon(1e-3));
}

TEST_CASE("granular.restart_equals_uninterrupted") {
  // The silo through its impact, stopped at an odd step and resumed: bit for bit (the time step
  // depends on the state alone; every state field is in the checkpoint).
  const auto dir = slurry::test::scratch_dir("granular_restart");
  const std::vector<std::string> sets = {"grid.n=[20,40]", "time.t_end=0.1", "output.interval=0.05"};
  const Ran full = slurry::test::run_file(scene("silo.toml"), sets, (dir / "full").string());
  REQUIRE(full.outcome.code == 0);
  auto first = sets;
  first.push_back("time.max_steps=57");
  const Ran part = slurry::test::run_file(scene("silo.toml"), first, (dir / "split").string());
  REQUIRE(part.outcome.step == 57);
  const Ran rest = slurry::test::run_file(scene("silo.toml"), sets, (dir / "split").string(),
                                          (dir / "split" / "checkpoint.h5").string());
  REQUIRE(rest.outcome.code == 0);
  CHECK(rest.outcome.step == full.outcome.step);
  const Snapshot a = read_snapshot((dir / "full" / "checkpoint.h5").string());
  const Snapshot b = read_snapshot((dir / "split" / "checkpoint.h5").string());
  REQUIRE(a.fields.size() == b.fields.size());
  for (const auto& [name, f] : a.fields) CHECK_MESSAGE(f.values == b.fields.at(name).values, name);
}
