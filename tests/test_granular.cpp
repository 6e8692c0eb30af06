// The granular phase (solvers/granular_stepper.hpp) through its scenes: homogeneous cooling
// against the exact T(t) with the integrator's order, steady simple shear against the derived
// friction and temperature (three rates, Bagnold scaling), the settled column against the ODE
// dP_Y/dz = -rho g, mass to round-off, the explicit pressure and dissipation failing where the
// semi-implicit and implicit ones survive, the sheared annulus, the silo's outlet, a 3-D box.

#include <doctest/doctest.h>

#include "approx.hpp"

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
  std::ifstream in(dir + "/profile_y.csv");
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
  // Haff's law (kinetic regime, rho = 1000 < rho_co) over 3.5 Haff times, and the dense regime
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
      err.push_back(std::fabs(r.results.at("cooling_error_relative")));
    }
    const double order1 = std::log2(err[0] / err[1]), order2 = std::log2(err[1] / err[2]);
    MESSAGE("cooling errors " << err[0] << " " << err[1] << " " << err[2] << ", orders " << order1 << " " << order2);
    CHECK(order1 > 1.9);
    CHECK(order1 < 2.1);
    CHECK(order2 > 1.9);
    CHECK(order2 < 2.1);
    CHECK(err[2] < (c.sets.empty() ? 1.5e-5 : 2.5e-3));  // measured 8.9e-6 (Haff), 1.6e-3 (dense)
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
    CHECK(gamma == test::near(2 * U / 0.01).epsilon(1e-3));
    // (The theory at the run's mean density, 1.5e-4 from its value at the initial 1000 kg/m^3.)
    CHECK(r.results.at("shear_friction_theory") == test::near(granular::steady_shear_friction(m, 1000.0)).epsilon(3e-4));
    CHECK(r.results.at("shear_friction") == test::near(r.results.at("shear_friction_theory")).epsilon(1e-3));
    CHECK(r.results.at("T_mean") == test::near(r.results.at("shear_T_theory")).epsilon(2e-3));
    CHECK(r.results.at("T_mean") > 10 * r.initial.at("T_mean"));  // found by the balance, not the start
    CHECK(std::fabs(r.results.at("mass_change_relative")) < 1e-13);
    P.push_back(r.results.at("P_mean"));
  }
  MESSAGE("P at gamma 50, 100, 200 1/s: " << P[0] << " " << P[1] << " " << P[2] << " Pa");
  CHECK(P[1] / P[0] == test::near(4.0).epsilon(5e-3));
  CHECK(P[2] / P[1] == test::near(4.0).epsilon(5e-3));
}

TEST_CASE("granular.shear_from_rest_develops_the_linear_profile") {
  // The momentum balance alone makes the profile: from rest (and T0 60 times too cold) the layer
  // must reach the uniform shear rate U / H between the walls (the three-rate test starts on it).
  const Ran r = run("shear_cell.toml", {"granular.initial=rest", "time.t_end=3.0"}, "shear_rest");
  REQUIRE(r.outcome.code == 0);
  CHECK(r.initial.at("T_mean") < 1.1e-4);
  CHECK(r.results.at("shear_rate") == test::near(100.0).epsilon(1e-3));
  CHECK(r.results.at("shear_friction") == test::near(r.results.at("shear_friction_theory")).epsilon(1e-3));
}

TEST_CASE("granular.shear_wave_decays_at_the_viscous_rate") {
  // u = A cos(2 pi y / L) in a periodic box, elastic beads (eps0 = 0: T stays 1e-2), A so small
  // that the heating is negligible: the kinetic energy decays as exp(-2 nu k^2 t), nu = eta / rho
  // with eta = eta0 sqrt(T) G, discretely with k_h^2 = 4 sin^2(k h / 2) / h^2 and backward Euler's
  // (1 + nu k_h^2 dt)^-2 per step. A check of the viscous operator and the shear viscosity law.
  const std::string out = slurry::test::scratch_dir("granular_wave").string();
  const double dt = 2e-4, L = 0.02, T0 = 1e-2, rho = 1000.0;
  const Ran r = slurry::test::run_file(scene("cooling.toml"),
                                       {"grid.n=[4,32]", "granular.eps0=0.0", "granular.T0=0.01", "perturb.kind=mode",
                                        "perturb.fields=[\"u\"]", "perturb.amplitude=1e-3", "perturb.wavenumber=[0,1]",
                                        "time.dt=2e-4", "time.t_end=0.04"},
                                       out);
  REQUIRE(r.outcome.code == 0);
  std::ifstream in(out + "/granular.csv");
  std::string line;
  std::getline(in, line);
  std::vector<double> t, ke;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> v;
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    t.push_back(v[0]);
    ke.push_back(v[5]);
  }
  REQUIRE(t.size() > 100);
  const double rate = std::log(ke.front() / ke.back()) / (t.back() - t.front());
  const granular::Material m = beads();
  const double nu = m.eta0 * std::sqrt(T0) * granular::G(rho, m.rho_cp) / rho, h = L / 32, k = 2 * 3.14159265358979 / L;
  const double kh2 = 4 * std::pow(std::sin(0.5 * k * h), 2) / (h * h);
  const double expected = 2 * std::log(1 + nu * kh2 * dt) / dt;
  MESSAGE("shear wave: kinetic energy decays at " << rate << " 1/s, expected " << expected << " (2 nu k^2 = " << 2 * nu * k * k << ")");
  CHECK(rate == test::near(expected).epsilon(2e-3));
  CHECK(r.results.at("T_mean") == test::near(T0).epsilon(1e-4));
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
    CHECK(r.results.at("shear_friction") == test::near(r.results.at("shear_friction_theory")).epsilon(2e-3));
    mu.push_back(r.results.at("shear_friction"));
    P.push_back(r.results.at("P_mean"));
  }
  CHECK(mu[1] == test::near(mu[0]).epsilon(2e-3));
  // Not Bagnold: P = P_K + P_Y with P_K ~ gamma^2 and P_Y rate-independent, at the mean density.
  const granular::Material m = beads();
  const double PY = granular::yield_pressure(m, 1400.0), PK = P[0] - PY;
  CHECK(PK > 0.0);
  CHECK(P[1] / P[0] == test::near((16 * PK + PY) / (PK + PY)).epsilon(1e-3));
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
  CHECK(worst < 1e-3);  // measured 5.5e-4 here (40 cells; 1.5e-4 and 1.4e-4 at 20 and 80 before 2026-12-25): set by the partly filled surface cell
  // At rest: the kinetic energy below 1e-6 of M g H (measured 1.0e-7 J/m, mostly in the surface cell).
  CHECK(r.results.at("kinetic_energy") < 1e-6 * r.results.at("mass") * 9.81 * 0.075);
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

TEST_CASE("granular.elastic_collapse_makes_no_energy_beyond_its_booked_losses_at_two_grids") {
  // eps0 = 0, no Coulomb walls: kinetic + thermal (3/2 rho T) + potential energy is conserved by
  // the equations. granular.csv books what the scheme takes without heating it: the upwind
  // momentum transport's kinetic energy (transport_loss, 11.7 % and 8.9 % of the initial energy
  // here) and the heat the partly empty cells' fill scaling withholds (heat_withheld, 4.4 % and
  // 6.0 %). The books, B = E - E0 + transport_loss + heat_withheld (+ dissipated - floor_heat, both
  // 0 here), may fall (the impact's other losses) and must not rise above their lowest by much:
  // measured at 32^2 and 64^2, B between -4.6 % and 0, a rise above its running minimum of 2.2 %
  // and 0.99 % (3.0 % at 24^2, 1.4 % at 48^2: it falls with the grid; bounded at 3 %, falling).
  // With the bulk heating taken as zeta (div v)^2 of the cell (granular.bulk_heating = "cells", the
  // scheme until 2026-12-25) the beads heat more than the pressure correction's bulk stress took
  // (here that stress, through the advective part of its linearised mass balance, even gave the
  // flow energy): B rises by 24 % and 37 % (asserted above 20 % at 64^2), growing with the grid,
  // energy from nothing, which kinetic + thermal + potential energy alone had hidden behind the
  // losses (-5 % ... +5 %). A sign error in the compression heating, the expansion sink or the
  // viscous heating moves it far more.
  struct Books { double lo = 0, hi = -1e300, rise = 0, lost = 0, withheld = 0, thermal = 0, dissipated = 0; };
  auto books = [](const std::string& bulk, int n) {
    const std::string out = slurry::test::scratch_dir("granular_energy_" + bulk + "_" + std::to_string(n)).string();
    const std::string grid = "grid.n=[" + std::to_string(n) + "," + std::to_string(n) + "]";
    const Ran r = slurry::test::run_file(scene("silo.toml"),
                                         {"granular.outlet=[]", grid, "grid.hi=[0.1,0.1]", "granular.fill_hi=[0.04,0.08]",
                                          "granular.eps0=0.0", "granular.coulomb_walls=[]", "time.t_end=0.3", "output.interval=0.0",
                                          "granular.bulk_heating=" + bulk},
                                         out);
    REQUIRE(r.outcome.code == 0);
    std::ifstream in(out + "/granular.csv");
    std::string line;
    std::getline(in, line);
    REQUIRE(line.find(",transport_loss,dissipated,floor_heat,heat_withheld") != std::string::npos);
    Books k;
    double E0 = -1;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::vector<double> v;
      std::string cell;
      while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
      REQUIRE(v.size() == 12);
      const double E = v[5] + v[6] + v[7];
      if (E0 < 0) E0 = E;
      const double B = (E - E0 + v[8] + v[9] - v[10] + v[11]) / E0;
      k.rise = std::max(k.rise, B - k.lo);  // above the lowest the books have been (the mill's check)
      k.lo = std::min(k.lo, B);
      k.hi = std::max(k.hi, B);
      k.lost = v[8] / E0;
      k.withheld = v[11] / E0;
      k.thermal = v[6] / E0;
      k.dissipated = v[9];
    }
    MESSAGE("elastic collapse " << n << "^2, bulk heating " << bulk << ": books from " << k.lo << " to " << k.hi << ", risen by "
                                << k.rise << " above their lowest; transport lost " << k.lost << ", heat withheld " << k.withheld);
    return k;
  };
  const Books coarse = books("stress_work", 32), fine = books("stress_work", 64);
  for (const Books& k : {coarse, fine}) {
    CHECK(k.hi < 0.005);
    CHECK(k.lo > -0.07);
    CHECK(k.rise < 0.03);
    CHECK(k.lost > 0.05);         // the transport's loss is there to book (0.117 and 0.089)
    CHECK(k.withheld > 0.02);     // and the fill scaling's (0.044 and 0.060)
    CHECK(k.dissipated == 0.0);   // eps0 = 0
    CHECK(k.thermal > 0.18);      // the fall's energy went into T (0.222 and 0.211; it cannot be dissipated)
  }
  CHECK(fine.rise < 0.7 * coarse.rise);  // the rise is the grid's (0.99 against 2.2 %)
  CHECK(books("cells", 64).rise > 0.2);
}

TEST_CASE("granular.explicit_pressure_blows_up_near_close_packing_where_semi_implicit_survives") {
  // A packed column (rho0 = 1500, c = 6.9 m/s) at dt = 1e-3 s: 2.8 times the acoustic limit h / c
  // and 27 times the lagged bulk stress's (zeta + eta) dt < rho h^2 / (2 dim).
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
  CHECK(bad.outcome.step <= 4);  // it fails fast
  const Ran good = run("column.toml", with("semi_implicit"), "semi");
  REQUIRE(good.outcome.code == 0);
  CHECK(good.results.at("rho_max_over_rho_cp") < 1.0);
  CHECK(std::fabs(good.results.at("mass_change_relative")) < 1e-13);
  // Within its limits the explicit pressure runs: the failure above is theirs.
  std::vector<std::string> small = with("explicit");
  small[2] = "time.dt=2.5e-5";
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
  CHECK(bad.outcome.step == 0);  // the first step
  const Ran good = run("cooling.toml", im, "diss_implicit");
  REQUIRE(good.outcome.code == 0);
  CHECK(good.results.at("T_mean") > 0.0);
  CHECK(std::fabs(good.results.at("cooling_error_relative")) < 0.06);  // 10 steps over a 346-fold decay: 3.4 % off
  // Far past it, eps dt = 105 at the start: positive and cooling fast, though too warm (the step
  // takes eps at the cell's exact mid-step temperature: it cannot follow a 2800-fold fall in one).
  const Ran far = run("cooling.toml", {"granular.T0=1.0", "time.dt=0.15", "time.t_end=1.5"}, "diss_far");
  REQUIRE(far.outcome.code == 0);
  MESSAGE("eps dt = 105: T = " << far.results.at("T_mean") << " against the exact " << far.results.at("cooling_T_exact"));
  CHECK(far.results.at("T_mean") > far.results.at("cooling_T_exact"));
  CHECK(far.results.at("T_mean") < 1e-3 * far.initial.at("T_mean"));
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
    CHECK(r.results.at("shear_friction") == test::near(r.results.at("shear_friction_theory")).epsilon(0.005));
    CHECK(std::fabs(r.results.at("mass_change_relative")) < 1e-13);
    P.push_back(r.results.at("P_mean"));
  }
  CHECK(P[1] / P[0] == test::near(4.0).epsilon(1e-3));
  // At the mill's radius (r = 0.1 m, a 10 mm gap) the beads stratify (rho 430 to 1310) and the local
  // friction law fails, but the steady angular-momentum flux r^2 tau_r_theta is the same through
  // every face: the swirl's momentum balance with its hoop terms.
  const Ran mill = run("annulus.toml", {"grid.lo=[0.1,0.0]", "grid.hi=[0.11,0.0025]", "boundary.x_lo.velocity=[0.0,0.0,1.0]",
                                        "time.t_end=3.0"},
                       "annulus_mill");
  REQUIRE(mill.outcome.code == 0);
  MESSAGE("mill-radius annulus: r^2 tau spread " << mill.results.at("angular_momentum_flux_spread"));
  CHECK(mill.results.at("angular_momentum_flux_spread") < 2e-3);  // measured 5.6e-4
  CHECK(mill.results.at("torque_per_height") < 0.0);              // the beads brake the inner cylinder
  // Solid-body rotation (both walls at Omega r): no shear, no swirl change.
  const std::string out = slurry::test::scratch_dir("granular_solid_body").string();
  const Ran sb = slurry::test::run_file(scene("annulus.toml"),
                                        {"grid.lo=[0.05,0.0]", "grid.hi=[0.06,0.0025]", "boundary.x_lo.velocity=[0.0,0.0,1.0]",
                                         "boundary.x_hi.velocity=[0.0,0.0,1.2]", "granular.rho0=1400", "time.t_end=0.5"},
                                        out);
  REQUIRE(sb.outcome.code == 0);
  std::ifstream in(out + "/profile_x.csv");
  std::string line;
  std::getline(in, line);
  double worst = 0;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> v;
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    worst = std::max(worst, std::fabs(v[6] - 20.0 * v[0]) / (20.0 * v[0]));
  }
  CHECK(worst < 1e-6);  // measured 1.3e-7 (the radial creep of the bed perturbs it)
}

TEST_CASE("granular.silo_drains_through_its_outlet") {
  const Ran r = run("silo.toml", {"grid.n=[20,40]", "time.t_end=0.25", "output.interval=0.0"}, "silo");
  REQUIRE(r.outcome.code == 0);
  CHECK(std::fabs(r.results.at("mass_change_relative")) < 1e-13);  // (what left is counted)
  CHECK(r.results.at("mass_out") > 0.05 * r.initial.at("mass"));
  // Beverloo's scale rho_b sqrt(g) D^1.5 (2-D): the constant is of order one (measured 0.97 here).
  const double C = r.results.at("discharge_rate") / (1300.0 * std::sqrt(9.81) * std::pow(r.results.at("outlet_width"), 1.5));
  MESSAGE("silo 20 x 40: W = " << r.results.at("discharge_rate") << " kg/(s m), C = " << C);
  CHECK(C > 0.5);
  CHECK(C < 2.0);
  // Axisymmetric (orifice on the axis): mass with the outflow counted, r-weighted.
  const Ran a = run("silo.toml",
                    {"grid.geometry=axisymmetric", "grid.n=[10,40]", "grid.hi=[0.05,0.2]", "granular.fill_hi=[0.05,0.15]",
                     "boundary.x_lo.type=axis", "granular.coulomb_walls=[\"x_hi\",\"y_lo\"]", "granular.outlet=[0.0,0.01]",
                     "time.t_end=0.25", "output.interval=0.0"},
                    "silo_axi");
  REQUIRE(a.outcome.code == 0);
  CHECK(std::fabs(a.results.at("mass_change_relative")) < 1e-13);
  CHECK(a.results.at("mass_out") > 0.005 * a.initial.at("mass"));
}

TEST_CASE("granular.three_dimensional_cooling_and_shear") {
  // The 3-D path (z faces, z solves) on the exact cooling solution.
  const Ran r = run("cooling.toml",
                    {"grid.geometry=cartesian3", "grid.n=[4,4,4]", "grid.lo=[0.0,0.0,0.0]", "grid.hi=[0.02,0.02,0.02]",
                     "boundary.z_lo.type=periodic", "boundary.z_hi.type=periodic", "time.dt=5e-4"},
                    "cooling3d");
  REQUIRE(r.outcome.code == 0);
  CHECK(std::fabs(r.results.at("cooling_error_relative")) < 1.5e-5);  // measured 8.9e-6, the 2-D finest's
  // And simple shear across z (walls on the z faces moving in y, from rest): z faces, z solves and
  // the v component carry it.
  const Ran s = run("shear_cell.toml",
                    {"grid.geometry=cartesian3", "grid.n=[4,4,16]", "grid.lo=[0.0,0.0,0.0]", "grid.hi=[0.0025,0.0025,0.01]",
                     "boundary.y_lo.type=periodic", "boundary.y_hi.type=periodic", "boundary.z_lo.type=no_slip",
                     "boundary.z_hi.type=no_slip", "boundary.z_lo.velocity=[0.0,-0.5,0.0]", "boundary.z_hi.velocity=[0.0,0.5,0.0]",
                     "granular.initial=rest", "time.t_end=3.0"},
                    "shear3d");
  REQUIRE(s.outcome.code == 0);
  CHECK(s.results.at("shear_rate") == test::near(100.0).epsilon(1e-3));
  CHECK(s.results.at("shear_friction") == test::near(s.results.at("shear_friction_theory")).epsilon(1e-3));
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

TEST_CASE("granular.coulomb_walls_slip_at_their_friction") {
  // The shear cell between Coulomb walls: with mu_w = 0.2 below the bulk's 0.302 the walls slip
  // and carry tau = mu_w P (so does the whole layer: tau is uniform); with mu_w = 0.5 they hold.
  const Ran slip = run("shear_cell.toml", {"granular.coulomb_walls=[\"y_lo\",\"y_hi\"]", "granular.wall_friction=0.2"}, "coulomb02");
  REQUIRE(slip.outcome.code == 0);
  CHECK(slip.results.at("shear_friction") == test::near(0.2).epsilon(5e-3));
  CHECK(slip.results.at("shear_rate") < 0.8 * 100.0);  // the walls slip: less shear inside
  const Ran hold = run("shear_cell.toml", {"granular.coulomb_walls=[\"y_lo\",\"y_hi\"]", "granular.wall_friction=0.5"}, "coulomb05");
  REQUIRE(hold.outcome.code == 0);
  CHECK(hold.results.at("shear_rate") == test::near(100.0).epsilon(1e-3));
  CHECK(hold.results.at("shear_friction") == test::near(hold.results.at("shear_friction_theory")).epsilon(1e-3));
}
