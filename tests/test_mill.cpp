// The mill's drag coupling (solvers/mill_stepper.hpp) between the beads (GranularStepper) and the
// fluid (NsStepper): the relaxation of a uniform slip against the ODE with the full drag law,
// the stiff limit, and the explicit drag failing where the implicit pair runs.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "core/boundary.hpp"
#include "kernels/bead_drag.hpp"
#include "kernels/granular_laws.hpp"
#include "solvers/mill_stepper.hpp"

using namespace slurry;

namespace {

// ZrO2 beads of the mill: d = 0.8 mm, 6000 kg/m^3, close packing at a fraction 0.64.
granular::Material zirconia() { return granular::kinetic_theory(0.8e-3, 6000.0, 0.9, 3300.0, 3840.0, 3300.0, 1e-3); }

struct Box {
  Grid grid;
  FieldStore store;
  BoundarySet fluid_bc, bead_bc;
  std::unique_ptr<NsStepper> fluid;
  std::unique_ptr<GranularStepper> beads;
  std::unique_ptr<MillStepper> mill;
  Box(std::array<int, 3> n, std::array<double, 3> hi, const BoundarySet& fbc, const BoundarySet& bbc, double g, bool implicit,
      bool damping = false, bool buoyancy = false, GranularPressure pressure = GranularPressure::semi_implicit,
      bool displaced = false)
      : grid(Grid::make(Geometry::cartesian2, n, {0, 0, 0}, hi, 2)), store(grid), fluid_bc(fbc), bead_bc(bbc) {
    NsOptions f;
    f.prefix = "f_";
    f.rho = 1700.0;  // the TiO2 suspension
    f.mu = 0.02;
    f.gravity = {0.0, -g, 0.0};
    f.pressure.pcg = true;
    f.pressure.tol = 1e-12;
    f.viscous = ViscousScheme::backward_euler;
    f.viscous_solver.tol = 1e-12;
    fluid = std::make_unique<NsStepper>(store, fluid_bc, f);
    GranularOptions b;
    b.prefix = "b_";
    b.material = zirconia();
    b.gravity = {0.0, -g, 0.0};
    b.rho_floor = 0.05 * b.material.rho_cp;
    b.solver.pcg = true;
    b.solver.tol = 1e-12;
    b.pressure = pressure;
    beads = std::make_unique<GranularStepper>(store, bead_bc, b);
    MillCouplingOptions m;
    m.implicit = implicit;
    m.fluctuation_damping = damping;
    m.buoyancy = buoyancy;
    m.displaced_volume = displaced;
    mill = std::make_unique<MillStepper>(store, fluid_bc, *fluid, *beads, m);
  }
  void fill(double rho_b, double u, double v) {
    const View rb = store["b_rho"].view(), T = store["b_T"].view(), uf = store["f_u"].view(), vb = store["b_u"].view();
    for (int j = 0; j < grid.n[1]; ++j)
      for (int i = 0; i < grid.n[0]; ++i) {
        rb(i, j) = rho_b;
        T(i, j) = 1e-6;
        uf(i, j) = u;
        vb(i, j) = v;
      }
    beads->prepare();
    fluid->project_initial();
  }
  void step(double dt) {
    mill->step(dt);
    INFO(mill->candidate_problem());
    REQUIRE(mill->candidate_problem().empty());
    mill->commit();
  }
};

// A column of 4 x 40 cells (5 x 50 mm, periodic sides) on a screen: its floor is the beads' wall
// and the liquid's pressure outlet, and the liquid enters through the lid at U [m/s] downwards.
// Beads at the fraction phi0 fill the lowest `rows` rows at rest (T = 1e-6 m^2/s^2), the liquid
// moves down at U everywhere.
std::unique_ptr<Box> bed_on_a_screen(double U, double phi0, int rows, GranularPressure pressure = GranularPressure::semi_implicit) {
  BoundarySet fbc, bbc;
  fbc.face[0].type = fbc.face[1].type = bbc.face[0].type = bbc.face[1].type = BcType::periodic;
  fbc.face[2].type = BcType::outflow;
  fbc.face[3].type = BcType::inflow;
  fbc.face[3].velocity = {0.0, -U, 0.0};
  bbc.face[2].type = bbc.face[3].type = BcType::no_slip;
  auto box = std::make_unique<Box>(std::array<int, 3>{4, 40, 1}, std::array<double, 3>{0.005, 0.05, 0}, fbc, bbc, 9.81, true, false,
                                   false, pressure);
  const View rb = box->store["b_rho"].view(), T = box->store["b_T"].view(), vf = box->store["f_v"].view();
  for (int j = 0; j < 40; ++j)
    for (int i = 0; i < 4; ++i) {
      rb(i, j) = j < rows ? phi0 * 6000.0 : 0.0;
      T(i, j) = 1e-6;
      vf(i, j) = -U;
    }
  box->beads->prepare();
  box->fluid->project_initial();
  return box;
}

BoundarySet periodic() {
  BoundarySet bc;
  for (auto& f : bc.face) f.type = BcType::periodic;
  return bc;
}

// The slip's ODE dw/dt = -beta(|w|) (1/rho_b + 1/rho_f) w with Gidaspow's beta, by RK4.
double slip_ode(double w, double rho_b, double t, int steps) {
  auto rate = [&](double x) {
    return -bead_drag::beta(bead_drag::Law::gidaspow, rho_b / 6000.0, 1700.0, 0.02, 0.8e-3, x) * (1.0 / rho_b + 1.0 / 1700.0) * x;
  };
  const double h = t / steps;
  for (int n = 0; n < steps; ++n) {
    const double k1 = rate(w), k2 = rate(w + 0.5 * h * k1), k3 = rate(w + 0.5 * h * k2), k4 = rate(w + h * k3);
    w += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return w;
}

}  // namespace

TEST_CASE("mill.uniform_slip_relaxes_as_the_drag_ode_at_first_order") {
  // Beads at a fraction 0.4 (Ergun's branch, beta = 1.25e6 + 1.49e6 |w| kg/(m^3 s)) and
  // suspension in a periodic box, the liquid moving at 1 m/s through beads at rest: the slip
  // against the ODE with the same beta(|w|) over 2 ms (about three relaxation times). The drag
  // coefficient is held over each step, so the error falls at first order in dt.
  const double rho_b = 2400.0, t_end = 2e-3;
  const double exact = slip_ode(1.0, rho_b, t_end, 20000);
  std::vector<double> err;
  for (int steps : {10, 20, 40}) {
    Box box({4, 4, 1}, {0.01, 0.01, 0}, periodic(), periodic(), 0.0, true);
    box.fill(rho_b, 1.0, 0.0);
    const double p0 = rho_b * 0.0 + 1700.0 * 1.0;
    for (int n = 0; n < steps; ++n) box.step(t_end / steps);
    const double uf = box.store["f_u"].view()(1, 2), vb = box.store["b_u"].view()(1, 2);
    err.push_back(std::fabs((uf - vb) - exact));
    // The pair conserves the mixture's momentum.
    CHECK(rho_b * vb + 1700.0 * uf == test::near(p0).epsilon(1e-12));
    MESSAGE(steps << " steps: slip " << uf - vb << " against " << exact);
  }
  const double order = std::log2(err[1] / err[2]);
  MESSAGE("errors " << err[0] << " " << err[1] << " " << err[2] << ", order " << order);
  CHECK(order > 0.85);
  CHECK(order < 1.2);
  CHECK(err[2] < 0.03 * exact);  // measured 2.5 %
}

TEST_CASE("mill.explicit_drag_fails_where_the_implicit_pair_runs_at_beta_dt_over_rho_1e3") {
  // beta dt / rho_b = 1e3 on a step the advective CFL allows (the liquid at 1 mm/s through beads
  // at rest, h = 1 cm): the implicit pair locks the phases in one step with the momentum kept; the
  // explicit drag is refused, naming its bound.
  const double rho_b = 2400.0, U = 1e-3, beta = bead_drag::beta(bead_drag::Law::gidaspow, 0.4, 1700.0, 0.02, 0.8e-3, U);
  const double dt = 1e3 * rho_b / beta;
  const std::array<double, 3> hi{0.04, 0.04, 0};
  Box imp({4, 4, 1}, hi, periodic(), periodic(), 0.0, true);
  imp.fill(rho_b, U, 0.0);
  std::string limit;
  CHECK(dt < imp.mill->stable_dt(0.5, limit));
  for (int n = 0; n < 5; ++n) imp.step(dt);
  const double uf = imp.store["f_u"].view()(1, 2), vb = imp.store["b_u"].view()(1, 2);
  CHECK(std::fabs(uf - vb) < 1e-15);
  CHECK(uf == test::near(U * 1700.0 / (1700.0 + rho_b)).epsilon(1e-12));
  Box exp({4, 4, 1}, hi, periodic(), periodic(), 0.0, false);
  exp.fill(rho_b, U, 0.0);
  exp.mill->step(dt);
  const std::string problem = exp.mill->candidate_problem();
  MESSAGE("explicit: " << problem);
  CHECK(problem.find("explicit drag unstable") != std::string::npos);
  // And the alarm is not false: the step it refused turned the slip over and amplified it.
  const double slip = exp.store["f_u__next"].view()(1, 2) - exp.store["b_u__next"].view()(1, 2);
  MESSAGE("explicit slip after the refused step: " << slip / U << " U");
  CHECK(slip < -100.0 * U);
  // Below its bound the explicit drag runs and relaxes the slip (not exactly: first order).
  Box ok({4, 4, 1}, hi, periodic(), periodic(), 0.0, false);
  ok.fill(rho_b, U, 0.0);
  for (int n = 0; n < 20; ++n) ok.step(0.5 * rho_b / beta);
  CHECK(std::fabs(ok.store["f_u"].view()(1, 2) - ok.store["b_u"].view()(1, 2)) < 1e-3 * U);
}

namespace {

BoundarySet column() {
  BoundarySet bc;
  bc.face[0].type = bc.face[1].type = BcType::periodic;
  bc.face[2].type = bc.face[3].type = BcType::no_slip;
  return bc;
}

// The terminal velocity of the seed's equations as printed: the beads' weight rho_b g carried by
// the drag beta(phi_b, v) v (no buoyancy on the beads), by bisection on the law itself.
// The speed whose drag beta(v) v carries `weight` [N/m^3].
double drag_carrying(double phi_b, double weight) {
  double lo = 0.0, hi = 10.0;
  for (int it = 0; it < 200; ++it) {
    const double v = 0.5 * (lo + hi);
    const double drag = bead_drag::beta(bead_drag::Law::gidaspow, phi_b, 1700.0, 0.02, 0.8e-3, v) * v;
    (drag > weight ? hi : lo) = v;
  }
  return 0.5 * (lo + hi);
}
double terminal_velocity(double phi_b, double g) { return drag_carrying(phi_b, phi_b * 6000.0 * g); }
// Richardson & Zaki (1954): v_t (1 - phi_b)^n, v_t the single bead's fall under its buoyant weight
// by the same law, n their exponent at its Reynolds number (their correlation for d / D -> 0).
double richardson_zaki(double phi_b, double g) {
  const double vt = drag_carrying(1e-6, 1e-6 * (6000.0 - 1700.0) * g), Re = 1700.0 * vt * 0.8e-3 / 0.02;
  const double n = Re < 0.2 ? 4.65 : Re < 1 ? 4.35 * std::pow(Re, -0.03) : Re < 500 ? 4.45 * std::pow(Re, -0.1) : 2.39;
  return vt * std::pow(1.0 - phi_b, n);
}

}  // namespace

TEST_CASE("mill.beads_settle_at_the_drag_laws_terminal_velocity_dilute_and_dense") {
  // A closed column 0.1 m tall, beads spread through it at a fraction of 0.05 (Wen-Yu) or 0.3
  // (Ergun): mid-column they fall at the velocity whose drag carries their weight, reached in a
  // few relaxation times (rho_bead d^2 / (18 mu) = 11 ms) before the bed forming at the bottom
  // is a cell deep (t = 0.038 s). The run goes on to 0.3 s: the bed's edge, where the drag jumps
  // from cell to cell, fed the collocated liquid's checkerboard (up to 9 % of v_t) until the
  // liquid's cells took their velocity from its faces as far as the drag locks them
  // (MillCouplingOptions::cells_from_faces): now 0.25 % and 1.5 %.
  const double g = 9.81;
  for (double phi : {0.05, 0.3}) {
    Box box({4, 40, 1}, {0.01, 0.1, 0}, column(), column(), g, true);
    box.fill(phi * 6000.0, 0.0, 0.0);
    double t = 0.0, v_early = 0.0, u_early = 0.0, u_late = 0.0;
    std::string limit;
    while (t < 0.3 - 1e-12) {
      const double dt = std::min({box.mill->stable_dt(0.5, limit), 2e-3, 0.3 - t});
      box.step(dt);
      t += dt;
      if (std::fabs(t - 0.034) < 1e-9) {
        v_early = box.store["b_v"].view()(1, 20);
        u_early = box.store["f_v"].view()(1, 20);
      }
      for (int j = 0; j < 40; ++j) u_late = std::max(u_late, std::fabs(box.store["f_v"].view()(1, j)));
    }
    const double vt = terminal_velocity(phi, g);
    // Richardson-Zaki for comparison: the seed's equations carry no buoyancy and no displaced
    // liquid, so they do not give it (docs/mill.md).
    const double rz = richardson_zaki(phi, g);
    MESSAGE("phi_b " << phi << ": beads fall at " << -v_early << " m/s at t = 0.034 s, the drag law's terminal velocity "
                     << vt << " (Richardson-Zaki from the single bead's: " << rz << "); liquid " << u_early
                     << " m/s; the liquid's checkerboard up to t = 0.3 s: " << u_late << " m/s");
    CHECK(-v_early == test::near(vt).epsilon(3e-3));  // measured 0.2 % (dilute, still relaxing) and 1e-5
    CHECK(std::fabs(u_early) < 1e-9);  // the incompressible liquid in a closed column cannot move
    CHECK(u_late < 0.03 * vt);         // measured 1.6e-4 and 4.1e-4 m/s
  }
}

TEST_CASE("mill.buoyancy_lightens_the_settling_beads_by_the_liquid_they_displace") {
  // With MillCouplingOptions::buoyancy the beads feel -phi_b grad p. In the closed column the
  // liquid stays at rest, so its pressure carries its own weight and the drag's reaction,
  // dp/dz = -rho_f g - beta V, and the beads' balance 0 = -rho_b g - phi_b dp/dz + beta V gives
  // beta V = phi_b (rho_bead - rho_f) g / (1 + phi_b): the buoyant weight, less the share of the
  // drag the pressure hands back to the beads (the seed's fluid is not volume-averaged; with the
  // displaced volume too the factor would be 1 - phi_b). Without buoyancy the drag carries all
  // of rho_b g (the test above).
  const double g = 9.81;
  for (double phi : {0.05, 0.3}) {
    Box box({4, 40, 1}, {0.01, 0.1, 0}, column(), column(), g, true, false, true);
    box.fill(phi * 6000.0, 0.0, 0.0);
    double t = 0.0, v_early = 0.0;
    std::string limit;
    while (t < 0.034 - 1e-12) {
      const double dt = std::min({box.mill->stable_dt(0.5, limit), 2e-3, 0.034 - t});
      box.step(dt);
      t += dt;
    }
    v_early = box.store["b_v"].view()(1, 20);
    const double vt = drag_carrying(phi, phi * (6000.0 - 1700.0) * g / (1.0 + phi));
    MESSAGE("phi_b " << phi << " with buoyancy: beads fall at " << -v_early << " m/s at t = 0.034 s, expected " << vt
                     << " (without buoyancy " << terminal_velocity(phi, g) << ")");
    CHECK(-v_early == test::near(vt).epsilon(3e-3));  // measured 0.24 % (dilute, still relaxing) and 1e-7
    CHECK(-v_early < 0.8 * terminal_velocity(phi, g));  // the buoyancy is felt: measured 0.72 and 0.56 of it
  }
}

TEST_CASE("mill.displaced_liquid_rises_and_the_beads_settle_hindered_as_richardson_zaki") {
  // Both options of a volume-averaged model, buoyancy and the displaced volume: in the closed
  // column the mixture's volume flux phi_f u + phi_b v vanishes, so the liquid rises at
  // u = -phi_b w while the beads fall at v = (1 - phi_b) w, w = v - u the slip. The balances are
  // the buoyancy test's (the liquid's pressure carries its weight and the drag's reaction, the
  // beads their buoyant weight less the drag the pressure hands back): beta(w) w = phi_b
  // (rho_bead - rho_f) g / (1 + phi_b). Without the displaced volume the liquid cannot move
  // (u = 0, v = w: the test above), so this fails if the projection's source is not applied.
  // Richardson-Zaki (1954): v = v_t (1 - phi_b)^n, v_t the single bead's fall (the same law, with
  // buoyancy) and n(Re) their exponent. In the Stokes range Wen-Yu's phi_f^-2.65 would give it
  // but for a factor 1 / ((1 - phi_b) (1 + phi_b)) that the seed's fluid momentum (-grad p, not
  // -phi_f grad p) leaves; at this Re (3.7) the dilute column meets it, the dense one (Ergun)
  // falls 19 % slower.
  const double g = 9.81, drho = 6000.0 - 1700.0;
  for (double phi : {0.05, 0.3}) {
    Box box({4, 40, 1}, {0.01, 0.1, 0}, column(), column(), g, true, false, true, GranularPressure::semi_implicit, true);
    box.fill(phi * 6000.0, 0.0, 0.0);
    double t = 0.0;
    std::string limit;
    while (t < 0.034 - 1e-12) {
      const double dt = std::min({box.mill->stable_dt(0.5, limit), 2e-3, 0.034 - t});
      box.step(dt);
      t += dt;
    }
    const double v = box.store["b_v"].view()(1, 20), u = box.store["f_v"].view()(1, 20);
    const double w = drag_carrying(phi, phi * drho * g / (1.0 + phi));
    const double rz = richardson_zaki(phi, g);
    MESSAGE("phi_b " << phi << " with buoyancy and the displaced volume: beads " << v << " m/s, liquid " << u
                     << " m/s at t = 0.034 s; expected " << -(1.0 - phi) * w << " and " << phi * w << "; Richardson-Zaki "
                     << -rz << " m/s");
    // Measured 0.17 and 0.26 % off (dilute, still relaxing), 1e-6 (dense).
    CHECK(-v == test::near((1.0 - phi) * w).epsilon(5e-3));
    CHECK(u == test::near(phi * w).epsilon(5e-3));
    CHECK(std::fabs((1.0 - phi) * u + phi * v) < 1e-3 * w);  // the mixture's volume flux
    // Against Richardson-Zaki: 0.998 of it dilute (Wen-Yu), 0.807 dense (Ergun, phi_b > 0.2).
    if (phi < 0.1) CHECK(-v / rz == test::near(1.0).epsilon(0.02));
    else CHECK(-v / rz == test::near(0.807).epsilon(0.02));
  }
}

// ---- The mill scene (scenes/mill.toml at its quick 25 x 100 grid) ----

#include "apps/mill_scene.hpp"
#include "scene_helpers.hpp"
#include "skip.hpp"

// Under AddressSanitizer the mill runs about nine times slower: the tests that repeat a mill run
// with one option changed run the repeat in the Release build only, and the longest runs stop
// earlier there (SLURRY_SANITIZED, tests/skip.hpp).

namespace {

slurry::test::Ran run_mill(const std::vector<std::string>& sets, const std::string& tag) {
  return slurry::test::run_file(std::string(SLURRY_SOURCE_DIR) + "/scenes/mill.toml", sets, slurry::test::scratch_dir("mill_" + tag).string());
}

}  // namespace

TEST_CASE("mill.settled_beads_in_suspension_stay_at_rest") {
  // The rotor at rest: the computed settled bed and the hydrostatic suspension and air stay put
  // for 0.2 s (sanitized: 0.05 s, the same bounds). The bed holds the beads' mass the scene asked
  // for. With mill.buoyancy the bed is settled under its buoyant weight (rho_bead - rho_f) phi_b g
  // and stays put as well.
  for (const char* buoyancy : {"true", "false"}) {
  if (SLURRY_SANITIZED && std::string(buoyancy) == "false") break;  // (the Release build runs both)
  CAPTURE(buoyancy);
  const slurry::test::Ran r =
      run_mill({"mill.rpm=0", "mill.throughput=0", SLURRY_SANITIZED ? "time.t_end=0.05" : "time.t_end=0.2", "output.interval=0",
                std::string("mill.buoyancy=") + buoyancy},
               std::string("rest_") + buoyancy);
  REQUIRE(r.outcome.code == 0);
  CHECK(r.results.at("bead_mass") == test::near(0.7 * 3480.0 * r.results.at("open_volume")).epsilon(1e-9));
  const double M = r.results.at("bead_mass"), gH = 9.81 * 0.2;
  MESSAGE("at rest: bead speed " << r.results.at("bead_speed_max") << " m/s, fluid " << r.results.at("fluid_speed_max")
                                             << " m/s; kinetic energy " << r.results.at("kinetic_energy_beads") + r.results.at("kinetic_energy_fluid")
                                             << " J against M g H = " << M * gH << " J");
  // Spurious velocities (measured 8.6e-4 and 1.2e-4 m/s, with buoyancy 8.6e-4 and 1.9e-4: the
  // bed's partly filled surface cells, docs/mill.md) against sqrt(g H) = 1.4 m/s.
  CHECK(r.results.at("bead_speed_max") < 1e-3 * std::sqrt(gH));
  CHECK(r.results.at("fluid_speed_max") < 2e-4 * std::sqrt(gH));
  CHECK(r.results.at("kinetic_energy_beads") + r.results.at("kinetic_energy_fluid") < 1e-8 * M * gH);
  // The dense bed's temperature sits at its floor: each step's exponential cooling removes what
  // the floor then puts back, and the books hold both (measured 6.78e-3 J dissipated, 6.76e-3 J
  // from the floor, without buoyancy). A trapezoid of 3/2 rho eps T_floor, where eps dt >> 1,
  // had booked some 2 W of dissipation in a bed at rest.
  const double Dg = r.results.at("dissipated_granular"), Q = r.results.at("floor_heat");
  MESSAGE("granular dissipation " << Dg << " J, floor heat " << Q << " J");
  CHECK(Q > 0.0);
  CHECK(std::fabs(Dg - Q) < 0.01 * Q);
  }
  // A bed that would stand above the suspension cannot be settled under its buoyant weight: the
  // run refuses the scene (exit 2) before its first step.
  LoadedScene high = load_scene_file(std::string(SLURRY_SOURCE_DIR) + "/scenes/mill.toml",
                                     {"mill.rpm=0", "mill.bead_filling=0.95", "mill.buoyancy=true", "time.t_end=0.01"});
  RunOptions opt;
  opt.out_dir = slurry::test::scratch_dir("mill_rest_high").string();
  opt.quiet = true;
  const RunOutcome refused = run_scene(high, opt);
  CHECK(refused.code == exit_invalid);
  CHECK(refused.message.find("mill.suspension_level") != std::string::npos);
}

TEST_CASE("mill.closed_mill_conserves_beads_suspension_and_air_and_balances_its_energy") {
  // 2000 rpm for 0.2 s (ramped over 0.05 s): the power settles near 1 kW (1047 W). Masses to
  // round-off; the energy balance (shaft work = dissipation + the change of kinetic, potential
  // and thermal energy) over the second half leaves 5.5 % unaccounted at this grid (the schemes'
  // own losses and the partly empty cells' withheld heat, booked below: docs/mill.md has the
  // grid study). The 1 % is not met; the check
  // bounds it and its sign (no energy made). (The lower bounds here pin measured values that
  // docs/mill.md quotes: a scheme that closes better must fail them and update the page.) The torque from the Laplacian flux mu dw/dr on the
  // rotor's radial faces instead of the wall's traction tau_rtheta, as until 2026-12-24, left
  // 3.5 %, below the bounds (the beads' heating is the true 2 eta kappa:kappa, their power was
  // not: the two errors cancelled in part). With the beads heated by their cell-centred strain rate
  // (mill.granular_heating = "cells") instead of the kinetic energy their momentum loses face by
  // face, 21 % stays open: the central differences see half the velocity's jump at the disks' rims.
  // Sanitized, the run stops at 0.06 s, past the ramp: the same steps' memory and UB, the masses
  // to round-off; the figures of the 0.2 s run are the Release build's.
  const slurry::test::Ran r =
      run_mill({"mill.throughput=0", SLURRY_SANITIZED ? "time.t_end=0.06" : "time.t_end=0.2", "output.interval=0"}, "spin");
  REQUIRE(r.outcome.code == 0);
  CHECK(std::fabs(r.results.at("bead_mass_change_relative")) < 1e-13);
  CHECK(std::fabs(r.results.at("suspension_volume_change_relative")) < 1e-12);
  CHECK(std::fabs(r.results.at("air_volume_change_relative")) < 1e-10);
  SLURRY_SKIP_IF(SLURRY_SANITIZED, "the 0.2 s run's power, books and repeats (Release); the masses of 0.06 s are checked above");
  const double P = r.results.at("power_mean_second_half"), res = r.results.at("energy_balance_second_half");
  MESSAGE("2000 rpm: power " << P << " W, torque " << r.results.at("torque") << " N m; energy balance residual " << res
                             << "; dissipation shares: granular " << r.results.at("dissipation_share_granular") << ", viscous "
                             << r.results.at("dissipation_share_fluid") << ", drag " << r.results.at("dissipation_share_drag"));
  CHECK(P == test::near(1047.2).epsilon(0.004));  // (1054.7 W with the bulk heating of the cells, until 2026-12-25)
  // Over the whole run, the ramp included, the books lose energy to the schemes and never make
  // it (4.4 % of the shaft's work; the candidate check, books_make_energy, would stop a run that
  // made more than a hundredth of the work plus the mill's kinetic energy scale).
  MESSAGE("whole run: energy balance residual " << r.results.at("energy_balance"));
  CHECK(r.results.at("energy_balance") > 0.02);
  CHECK(r.results.at("energy_balance") < 0.07);
  // The beads' work is booked as their step applied the rotor's force (GranularStepStats::
  // turning_work); a trapezoid of the state's tractions at the steps' ends (the power column,
  // the booking until 2026-12-24) gives 1.26 % more here, the time step's error in it: with the
  // bulk heating of the cells (until 2026-12-25) it left 1.62 % of the balance open beyond the
  // booked losses, against 0.38 % (now about 2.25 % against 0.99 %, below). Fails if the work is
  // the trapezoid's.
  const double P_state = r.results.at("power_state_tractions_second_half");
  MESSAGE("power from the state's tractions " << P_state << " W, " << P_state / P - 1.0 << " above the booked");
  CHECK(P_state / P - 1.0 > 0.006);
  CHECK(P_state / P - 1.0 < 0.02);
  // The Laplacian flux would give a power 3.2 % lower than the state's tractions (the beads' rims
  // and shaft: it misses mu w / r of the traction, kernels/viscous_kernels.hpp
  // swirl_wall_traction, verified on Couette flow); summary.csv keeps it as a diagnostic. Fails if
  // the torque is the Laplacian's.
  const double P_lap = r.results.at("power_laplacian_flux_second_half");
  MESSAGE("power with the Laplacian flux on the radial faces " << P_lap << " W, " << 1.0 - P_lap / P_state << " below the state's tractions'");
  CHECK(1.0 - P_lap / P_state > 0.02);
  CHECK(1.0 - P_lap / P_state < 0.05);
  // ... and settled there (core/window_rate.hpp): the closed mill's power swings slowly (peaks
  // about 0.1 s apart, +-5 %), which the window does not average out: its halves differ by
  // -2.8 % (measured; its batch error, 0.6 %, is that swing seen as a trend, not noise). A power
  // still settling drifts more: the fed mill with mill.fluctuation_damping, -8.3 % at this grid
  // and CFL 0.2 (docs/mill.md, grid study).
  const double drift = r.results.at("power_drift_second_half");
  MESSAGE("power drift between the window's halves " << drift << ", batch means' standard error "
                                                     << r.results.at("power_batch_sem_second_half"));
  CHECK(std::fabs(drift) < 0.06);
  CHECK(res > 0.045);
  CHECK(res < 0.062);
  // What the schemes took there, each the kinetic energy its own sub-step changed (ledgers
  // verified on their own: tests/test_ns_phases.cpp, tests/test_granular_transport.cpp):
  // measured 1.00 % in the fluid's transport, 0.53 % in the beads', 0.65 % in cells_from_faces,
  // and 3.34 % open beyond them. A ledger of the wrong sign or of a whole step fails these.
  const double lf = r.results.at("loss_transport_fluid_second_half"), lb = r.results.at("loss_transport_beads_second_half"),
               lc = r.results.at("loss_cells_from_faces_second_half"), beyond = r.results.at("energy_balance_beyond_scheme_losses_second_half");
  MESSAGE("the schemes' losses: fluid's transport " << lf << ", beads' transport " << lb << ", cells_from_faces " << lc
                                                   << "; open beyond them " << beyond);
  CHECK(lf > 0.007);
  CHECK(lf < 0.013);
  CHECK(lb > 0.0035);
  CHECK(lb < 0.0075);
  CHECK(lc > 0.0045);
  CHECK(lc < 0.009);
  CHECK(beyond > 0.025);
  CHECK(beyond < 0.038);
  // ... and the heat the partly empty cells' fill scaling withheld (mill.partly_empty_heating):
  // measured 2.35 %, which leaves 0.99 % open beyond all the booked losses: not separated (with
  // the bulk heating of the cells, as until 2026-12-25, 2.73 and 0.38 %: that heating made up a part
  // of the loss; docs/mill.md).
  // The trapezoid of the state's tractions as the work, until 2026-12-24, books 1.26 % more work
  // (above): it would leave about 2.25 %, above the band. The bands exclude the old heating's.
  const double withheld = r.results.at("heat_withheld_second_half"), open_rest = r.results.at("energy_balance_beyond_booked_losses_second_half");
  MESSAGE("heat withheld from partly empty cells " << withheld << "; open beyond all booked losses " << open_rest);
  CHECK(withheld > 0.02);
  CHECK(withheld < 0.026);
  CHECK(open_rest > 0.006);
  CHECK(open_rest < 0.014);
  const slurry::test::Ran cells =
      run_mill({"mill.throughput=0", "time.t_end=0.2", "output.interval=0", "mill.granular_heating=cells"}, "spin_cells");
  REQUIRE(cells.outcome.code == 0);
  MESSAGE("with the cell-centred heating: power " << cells.results.at("power_mean_second_half") << " W, residual "
                                                  << cells.results.at("energy_balance_second_half"));
  CHECK(cells.results.at("energy_balance_second_half") > 0.19);
  CHECK(cells.results.at("energy_balance_second_half") < 0.23);
  // With the liquid damping the beads' fluctuations (mill.fluctuation_damping) about half the power
  // goes through the damping, booked with the drag from the temperature step's ledger: measured
  // 751 W, residual 4.7 %, the drag's share (the damping's with it) 49 %. Unbooked, the residual
  // would be some 35 %.
  const slurry::test::Ran damped =
      run_mill({"mill.throughput=0", "time.t_end=0.2", "output.interval=0", "mill.fluctuation_damping=true"}, "spin_damped");
  REQUIRE(damped.outcome.code == 0);
  MESSAGE("with the fluctuation damping: power " << damped.results.at("power_mean_second_half") << " W, residual "
                                                 << damped.results.at("energy_balance_second_half") << ", drag's share "
                                                 << damped.results.at("dissipation_share_drag"));
  CHECK(damped.results.at("energy_balance_second_half") > 0.035);
  CHECK(damped.results.at("energy_balance_second_half") < 0.06);
  CHECK(damped.results.at("dissipation_share_drag") > 0.4);
  CHECK(damped.results.at("dissipation_share_drag") < 0.6);
  // With the seed's heating in partly empty cells (mill.partly_empty_heating = "seed": not scaled
  // by rho / rho_floor once more) the balance closes by 1.9 points more: measured 1070.2 W,
  // residual 3.58 %, 1.41 % beyond the schemes' losses. The scaled heating leaves the share
  // (1 - rho / rho_floor) of the dissipation in those cells out of the heat.
  const slurry::test::Ran seed =
      run_mill({"mill.throughput=0", "time.t_end=0.2", "output.interval=0", "mill.partly_empty_heating=seed"}, "spin_seed_heating");
  REQUIRE(seed.outcome.code == 0);
  const double Ps = seed.results.at("power_mean_second_half"), rs = seed.results.at("energy_balance_second_half"),
               bs = seed.results.at("energy_balance_beyond_scheme_losses_second_half");
  MESSAGE("with the seed's heating in partly empty cells: power " << Ps << " W, residual " << rs << ", beyond the schemes' losses " << bs);
  CHECK(Ps > 1.015 * P);
  CHECK(Ps < 1.04 * P);
  CHECK(rs > 0.024);
  CHECK(rs < 0.042);
  CHECK(res - rs > 0.015);
  CHECK(bs > 0.011);  // (0.79 % with the bulk heating of the cells, until 2026-12-25)
  CHECK(bs < 0.018);
  CHECK(seed.results.at("heat_withheld_second_half") == 0.0);
  // The angular momentum the rotor gives is what the housing takes and the phases keep, but for
  // 1.20 % (measured; the same at CFL 0.2: the transport of w, not r w, does not conserve it; with
  // the beads' torques from the state's tractions, as until 2026-12-24, 2.0 %). 7.6 % of the
  // shaft's work enters the beads through partly empty cells
  // beside the rotor (below rho_floor = mill.empty_fraction rho_cp: their momentum moves the
  // inertia rho_floor, their stresses and heating are scaled by rho / rho_floor).
  const double L = r.results.at("angular_momentum_balance_second_half"), empty = r.results.at("power_partly_empty_second_half");
  MESSAGE("angular momentum balance " << L << ", shaft's work through partly empty cells " << empty);
  CHECK(L > 0.008);
  CHECK(L < 0.018);
  CHECK(empty > 0.06);
  CHECK(empty < 0.095);
  // With a lower floor, 0.02 rho_cp, and the bulk heating of the cells (mill.bulk_heating =
  // "cells", the scheme until 2026-12-25) the run fails in its ramp: the dilute beads heat more
  // than their bulk stress took from their momentum and stream away, and the energy books make
  // energy from nothing (books_make_energy): exit 3 at t = 0.0240 s, the last good state kept.
  // Until 2026-12-25 nothing caught it, and the run went on to a power of 1361 W over 0.1-0.2 s,
  // quoted as the floor's effect (docs/mill.md, known limits). Fails if the check is not wired
  // into the candidate step (the run then ends with 0).
  const slurry::test::Ran low = run_mill(
      {"mill.throughput=0", "time.t_end=0.2", "output.interval=0", "mill.empty_fraction=0.02", "mill.bulk_heating=cells"}, "spin_low_floor");
  MESSAGE("empty_fraction 0.02, the cells' bulk heating: exit " << low.outcome.code << " at t = " << low.outcome.t << " s: " << low.outcome.message);
  CHECK(low.outcome.code == 3);
  CHECK(low.outcome.message.find("the energy books made") != std::string::npos);
  CHECK(low.outcome.t > 0.023);  // (measured 0.0240 s)
  CHECK(low.outcome.t < 0.025);
  // The step refused is the first whose books cross the bound 0.01 (|W| + K) (the energy made grows
  // a few per cent a step there), with K = 1/2 M (Omega r_disk)^2 of the chamber's 5.1 kg at
  // 2000 rpm; the message's figures say so.
  auto figure = [&](const std::string& after) {
    const std::size_t at = low.outcome.message.find(after);
    REQUIRE(at != std::string::npos);
    return std::strtod(low.outcome.message.c_str() + at + after.size(), nullptr);
  };
  const double made = figure("the energy books made "), bound = figure("(|W| + K) = "), W = figure("work W = "),
               K = figure("scale K = ");
  MESSAGE("made " << made << " J, bound " << bound << " J, W " << W << " J, K " << K << " J");
  CHECK(bound == test::near(0.01 * (W + K)).epsilon(1e-3));
  CHECK(K == test::near(180.4).epsilon(0.01));
  CHECK(made > bound);
  CHECK(made < 1.1 * bound);
  // With the heating of the bulk stress's own work (the default) the same floor runs through the
  // ramp, and its books lose energy there instead of making it (the whole run to 0.06 s loses 1.75 %).
  const slurry::test::Ran low_work =
      run_mill({"mill.throughput=0", "time.t_end=0.06", "output.interval=0", "mill.empty_fraction=0.02"}, "spin_low_floor_work");
  MESSAGE("empty_fraction 0.02, the bulk stress's work as heat: exit " << low_work.outcome.code << "; whole run's residual "
                                                                        << low_work.results.at("energy_balance"));
  REQUIRE(low_work.outcome.code == 0);
  CHECK(low_work.results.at("energy_balance") > 0.0);
  CHECK(low_work.results.at("energy_balance") < 0.1);
  CHECK(r.results.at("dissipation_share_granular") > 0.9);
  CHECK(r.results.at("dissipation_share_granular") < 0.96);
  CHECK(r.results.at("dissipation_share_drag") > 0.03);
  CHECK(r.results.at("dissipation_share_drag") < 0.08);
  CHECK(r.results.at("dissipation_share_fluid") > 0.01);
  CHECK(r.results.at("dissipation_share_fluid") < 0.03);
  // The phases brake the rotor (the torque they exert on it is negative).
  CHECK(r.results.at("torque") < 0.0);
  CHECK(r.results.at("bead_rho_max_over_rho_cp") < 1.0);
}

TEST_CASE("mill.suspension_alone_closes_its_energy_beyond_its_transports_loss") {
  // The closed chamber without beads (mill.bead_filling = 0) at 1000 rpm: the suspension under its
  // air cushion, stirred by the disks. Its books are the shaft's work, its viscous dissipation
  // and the change of its kinetic and potential energy, and the schemes' losses: here only the
  // momentum transport's (no beads: the beads' transport is 0, and cells_from_faces acts only on
  // the settling's round-off dust, 2e-30 kg in all: 1e-5 of the work).
  // Measured: residual 9.8 %, of it 8.8 % the transport's loss (the VOF sweeps' van Leer slopes
  // at 25 x 100), 1.0 % open beyond it; the angular momentum 3.3 % open (the sweeps carry w, not
  // r w: its transport does not conserve r w). A transport ledger of the wrong sign or size, or
  // books that miss a term, fail the bounds.
  const slurry::test::Ran r =
      run_mill({"mill.throughput=0", "mill.bead_filling=0", "mill.rpm=1000", "time.t_end=0.2", "output.interval=0"}, "suspension_alone");
  REQUIRE(r.outcome.code == 0);
  const double res = r.results.at("energy_balance_second_half"), lf = r.results.at("loss_transport_fluid_second_half"),
               beyond = r.results.at("energy_balance_beyond_scheme_losses_second_half"),
               L = r.results.at("angular_momentum_balance_second_half");
  MESSAGE("suspension alone, 1000 rpm: power " << r.results.at("power_mean_second_half") << " W, residual " << res
                                               << ", the transport's loss " << lf << ", beyond it " << beyond
                                               << "; angular momentum " << L);
  CHECK(r.results.at("loss_transport_beads_second_half") == 0.0);
  CHECK(r.results.at("heat_withheld_second_half") == 0.0);
  CHECK(std::fabs(r.results.at("loss_cells_from_faces_second_half")) < 1e-4);
  CHECK(res > 0.08);
  CHECK(res < 0.115);
  CHECK(lf > 0.07);
  CHECK(lf < 0.105);
  CHECK(std::fabs(beyond) < 0.015);
  CHECK(L > 0.02);
  CHECK(L < 0.045);
}

TEST_CASE("mill.shafts_torque_is_the_angular_momentum_the_liquid_takes_to_the_housing") {
  // The suspension alone (no beads, no disks, no air: filled to the lid) in Stokes flow (200 Pa s,
  // 200 rpm, Re ~ 0.1), steady from 0.05 s: the shaft's torque on the liquid is what the housing
  // (wall and floor) takes back. The split viscous operator div(mu grad w) - mu w / r^2 conserves
  // r w exactly (for constant mu) with the wall's traction tau_rtheta = mu r d(w/r)/dr as its flux
  // on a radial face; the Laplacian flux mu dw/dr misses mu w / r there, 45 % of the torque of
  // Couette flow at this radius ratio. Measured: the angular momentum closes to 2.5e-8, the
  // energy to 1e-8; the Laplacian power is 19.5 W against 35.4 W.
  const slurry::test::Ran r =
      run_mill({"mill.throughput=0", "mill.bead_filling=0", "mill.disk_heights=[]", "mill.suspension_level=0.2",
                "mill.suspension_viscosity=200", "mill.rpm=200", "mill.ramp_time=0.01", "time.t_end=0.1", "output.interval=0"},
               "stokes");
  REQUIRE(r.outcome.code == 0);
  const double T = r.results.at("torque"), P = r.results.at("power_mean_second_half");
  const double L = r.results.at("angular_momentum_balance_second_half"), E = r.results.at("energy_balance_second_half");
  MESSAGE("Stokes mill: torque " << T << " N m, housing " << r.results.at("torque_stator_mean_second_half") << " N m; power " << P
                                 << " W (Laplacian flux " << r.results.at("power_laplacian_flux_second_half")
                                 << " W); angular momentum balance " << L << ", energy balance " << E);
  CHECK(std::fabs(L) < 1e-6);
  // The fluid's books: its dissipation booked with the rotor's mu w_wall^2 A / r_f (without it the
  // balance would miss 45 %).
  CHECK(std::fabs(E) < 1e-6);
  CHECK(r.results.at("power_laplacian_flux_second_half") < 0.6 * P);
  // Circular Couette flow between the shaft (12 mm) and the wall (50 mm) over the height 0.2 m
  // would need 4 pi mu H Omega R1^2 R2^2 / (R2^2 - R1^2) = 1.609 N m; the floor brakes the
  // liquid too (measured 1.690 N m, 5 % more). Torque on the rotor: negative.
  const double pi = 3.14159265358979, omega = 200.0 * 2.0 * pi / 60.0, R1 = 0.012, R2 = 0.05;
  const double couette = 4.0 * pi * 200.0 * 0.2 * omega * R1 * R1 * R2 * R2 / (R2 * R2 - R1 * R1);
  CHECK(-T > couette);
  CHECK(-T < 1.1 * couette);
  SLURRY_SKIP_IF(SLURRY_SANITIZED, "the spin-up's books (Release); its steps are the Stokes run's above");
  // Spinning up (5 Pa s, 100 rpm: Re ~ 1, the diffusion time 0.5 s): over 0.05-0.1 s the housing
  // takes back only 58 % of the shaft's angular impulse, the liquid keeps the rest, and the books
  // must hold both (measured: 3e-8 and 9e-8).
  const slurry::test::Ran up =
      run_mill({"mill.throughput=0", "mill.bead_filling=0", "mill.disk_heights=[]", "mill.suspension_level=0.2",
                "mill.suspension_viscosity=5", "mill.rpm=100", "mill.ramp_time=0.01", "time.t_end=0.1", "output.interval=0"},
               "stokes_spin_up");
  REQUIRE(up.outcome.code == 0);
  const double om_up = 100.0 * 2.0 * pi / 60.0;
  const double housing = up.results.at("torque_stator_mean_second_half") / (up.results.at("power_mean_second_half") / om_up);
  MESSAGE("spinning up: the housing's share of the shaft's torque " << -housing << ", angular momentum balance "
                                                                    << up.results.at("angular_momentum_balance_second_half")
                                                                    << ", energy balance " << up.results.at("energy_balance_second_half"));
  CHECK(-housing < 0.8);
  CHECK(std::fabs(up.results.at("angular_momentum_balance_second_half")) < 1e-6);
  CHECK(std::fabs(up.results.at("energy_balance_second_half")) < 1e-6);
  // The disks' faces: the same Stokes mill with the scene's four disks: 12.8 times the torque of
  // the shaft alone (measured 21.6 N m against 1.69 N m). The torque's booking of their z faces
  // (mu dw/dz across the half cell to the face) and rims (tau_rtheta) meets what the momentum
  // operator transmits: the angular momentum closes to 8.8e-7, the energy to 1.1e-6 (2.5e-8 and
  // 1e-8 without the disks; not a transient, the same over 0.1-0.2 s, nor the solves' tolerance,
  // the same to all digits at mill.solver_tol = 1e-13; not analysed further). With the z faces'
  // traction taken across a whole cell in the booking the angular momentum misses 31 % (tried;
  // the energy does not see it: its work and the walls' dissipation take the same traction). The
  // booking against the operator, not the operator against an exact torque.
  const slurry::test::Ran disks =
      run_mill({"mill.throughput=0", "mill.bead_filling=0", "mill.suspension_level=0.2", "mill.suspension_viscosity=200", "mill.rpm=200",
                "mill.ramp_time=0.01", "time.t_end=0.1", "output.interval=0"},
               "stokes_disks");
  REQUIRE(disks.outcome.code == 0);
  const double Td = disks.results.at("torque");
  MESSAGE("Stokes mill with four disks: torque " << Td << " N m (" << Td / T << " of the shaft's alone); angular momentum balance "
                                                 << disks.results.at("angular_momentum_balance_second_half") << ", energy balance "
                                                 << disks.results.at("energy_balance_second_half"));
  CHECK(std::fabs(disks.results.at("angular_momentum_balance_second_half")) < 1e-5);
  CHECK(std::fabs(disks.results.at("energy_balance_second_half")) < 1e-5);
  // (A pin of the measured torque, not a known answer: an error the operator and the booking
  // share would pass the books; a change of the disks' walls must update this.)
  CHECK(-Td == test::near(21.6).epsilon(0.03));  // (the torque on the rotor: negative)
}

TEST_CASE("mill.feed_leaves_through_the_screen_and_the_screen_holds_every_bead") {
  // 100 kg/h through the floor for 0.1 s at 2000 rpm: the screen passes exactly what the floor
  // feeds (the air above is a sealed cushion: the only other way out), the suspension inside
  // changes by what the VOF booked through the faces to round-off, and no bead leaves although
  // beads reach the screen's cells (the beads' outer face is a wall by construction: this checks
  // that the granular step keeps its own boundaries beside a fluid that has an outlet).
  // Sanitized, 0.03 s: the feed's books. No bead reaches the screen by then (0 of rho_cp; 5e-4 at
  // 0.05 s), so the sanitized build does not see the beads' wall beside the liquid's outlet here:
  // mill.explicit_granular_pressure_fails_where_the_screen_compacts_the_beads runs that path
  // sanitized (beads compacted on a floor that is the liquid's outlet).
  const double t = SLURRY_SANITIZED ? 0.03 : 0.1, fed = 100.0 / 3600.0 * t;  // kg
  const slurry::test::Ran r = run_mill({"mill.throughput=100", "time.t_end=" + std::to_string(t), "output.interval=0"}, "feed");
  REQUIRE(r.outcome.code == 0);
  MESSAGE("fed " << r.results.at("mass_in") << " kg, out " << r.results.at("mass_out") << " kg; unbooked suspension "
                 << r.results.at("suspension_volume_unbooked_relative") << "; screen rho max / rho_cp "
                 << r.results.at("screen_rho_max_over_rho_cp") << "; energy outflow / work " << r.results.at("energy_outflow_second_half")
                 << "; specific energy " << r.results.at("specific_energy") << " kWh/t");
  // The feed's velocity spreads the throughput over the floor's open annulus only (none into the shaft).
  CHECK(r.results.at("mass_in") == test::near(fed).epsilon(1e-9));
  CHECK(r.results.at("mass_out") == test::near(fed).epsilon(1e-6));
  CHECK(r.results.at("suspension_volume_out") == test::near(fed / 1700.0).epsilon(1e-3));  // the screen passes suspension, not air
  CHECK(std::fabs(r.results.at("suspension_volume_unbooked_relative")) < 1e-11);
  CHECK(std::fabs(r.results.at("bead_mass_change_relative")) < 1e-13);
  // 1 kW into 100 kg/h is 10 kWh per tonne (36 kJ/kg).
  CHECK(r.results.at("specific_energy") == test::near(10.0 * r.results.at("power_mean_second_half") / 1000.0).epsilon(1e-12));
  SLURRY_SKIP_IF(SLURRY_SANITIZED, "the beads at the screen and the outflux's size at 0.1 s (Release)");
  CHECK(r.results.at("screen_rho_max_over_rho_cp") > 0.05);
  // The feed's kinetic, potential and pressure energy is a thousandth of the shaft's work or less
  // (a bound on its size only: no test checks the flux term against an independent estimate; at
  // rest with the feed, its pump work and the bed's drag dissipation differ by the bed's lifting).
  CHECK(std::fabs(r.results.at("energy_outflow_second_half")) < 1e-3);
}

TEST_CASE("mill.stiff_drag_and_compaction_fail_explicitly_where_the_implicit_schemes_run") {
  // 0.1 mm beads: beta 64 times the 0.8 mm beads', beta dt (1/rho_b + 1/rho_f) = 30 at the
  // mill's first step: the explicit drag is refused there, the implicit pair runs.
  const slurry::test::Ran fine = run_mill({"mill.bead_diameter=1e-4", "time.t_end=0.01", "output.interval=0"}, "fine_implicit");
  CHECK(fine.outcome.code == 0);
  const slurry::test::Ran fine_ex =
      run_mill({"mill.bead_diameter=1e-4", "mill.drag_scheme=\"explicit\"", "time.t_end=0.01", "output.interval=0"}, "fine_explicit");
  CHECK(fine_ex.outcome.code == 3);
  MESSAGE("explicit drag: " << fine_ex.outcome.message);
  CHECK(fine_ex.outcome.message.find("explicit drag unstable") != std::string::npos);
  // At dt = 0.1 ms the beads compacting against the disks' rims reach rho_cp at the 5th explicit
  // pressure step; the semi-implicit pressure takes the same steps to 20 ms.
  const slurry::test::Ran semi = run_mill({"time.dt=1e-4", "time.t_end=0.02", "output.interval=0"}, "pressure_semi");
  CHECK(semi.outcome.code == 0);
  const slurry::test::Ran ex = run_mill({"time.dt=1e-4", "time.t_end=0.02", "output.interval=0", "mill.granular_pressure=\"explicit\""},
                                        "pressure_explicit");
  CHECK(ex.outcome.code == 3);
  MESSAGE("explicit pressure: " << ex.outcome.message);
  CHECK(ex.outcome.message.find("close packing") != std::string::npos);
}

namespace {

// The bed of mill.liquid_through_a_bead_bed_loses_the_drag_laws_pressure_drop after 2 s at steps
// of at most `dt_max`, between rows 2 and 20: the liquid's frictional drop and the drag law's
// integral with the beads' cell velocities (which the drag pair works with) and with their face
// velocities (their motion), by the trapezoid [Pa].
struct BedDrop {
  double length = 0;  // between the rows' centres [m]
  double friction = 0, drag_cells = 0, drag_faces = 0, phi_mean = 0, v_cell_max = 0, v_face_max = 0;
};

BedDrop bed_drop(double U, double dt_max) {
  const double g = 9.81, h = 0.05 / 40;
  const std::unique_ptr<Box> column = bed_on_a_screen(U, 0.6, 24);
  Box& box = *column;
  // The run ends after a step of the usual size: a last step shortened to land on t = 2 s
  // exactly (0.0036 s after 0.01 s) moved the drop from 103 to 161 Pa in that one step.
  double t = 0.0;
  std::string limit;
  while (t < 2.0) {
    const double step = std::min(box.mill->stable_dt(0.5, limit), dt_max);
    box.step(step);
    t += step;
  }
  box.mill->update_fields();
  const ConstView p = box.store["f_p"].view(), beta = box.store["m_beta"].view(), rb = box.store["b_rho"].view();
  const ConstView vb = box.store["b_v"].view(), Vb = box.store["b_U_y"].view(), vf = box.store["f_v"].view();
  const int a = 2, b = 20;
  BedDrop out;
  out.length = (b - a) * h;
  out.friction = (p(1, b) - p(1, a)) + 1700.0 * g * out.length;
  auto face_mean = [&](int j) { return 0.5 * (Vb(1, j) + Vb(1, j + 1)); };
  for (int j = a; j < b; ++j) {
    out.drag_cells += 0.5 * h * (beta(1, j) * (vb(1, j) - vf(1, j)) + beta(1, j + 1) * (vb(1, j + 1) - vf(1, j + 1)));
    out.drag_faces += 0.5 * h * (beta(1, j) * (face_mean(j) - vf(1, j)) + beta(1, j + 1) * (face_mean(j + 1) - vf(1, j + 1)));
    out.phi_mean += 0.5 * (rb(1, j) + rb(1, j + 1)) / 6000.0 / (b - a);
  }
  for (int j = a; j <= b; ++j) out.v_cell_max = std::max(out.v_cell_max, std::fabs(vb(1, j)));
  for (int j = a; j <= b + 1; ++j) out.v_face_max = std::max(out.v_face_max, std::fabs(Vb(1, j)));
  return out;
}

}  // namespace

TEST_CASE("mill.liquid_through_a_bead_bed_loses_the_drag_laws_pressure_drop") {
  // Suspension pushed down at U = 1 mm/s through a dense bed (fraction 0.6, 30 mm deep) held by a
  // screen (the beads' wall at the floor; the liquid leaves through a pressure outlet there), for
  // 2 s: the bed compacts to 0.639 under its weight and the drag, and rests (its faces move at
  // less than 1e-6 m/s: 3.4e-7 at the finer step below). Ergun's inertial term is 4.5e-4 of beta
  // at this slip: the test checks the viscous one. Beyond hydrostatics the liquid loses the
  // integral of beta (v - u) over the bed, whose Gidaspow-Ergun branch at the mean fraction is
  // 150 phi^2 mu U / (eps d^2) + 1.75 phi rho_f U^2 / d per metre at the seed's slip (its equations carry no eps on the liquid: Ergun's
  // superficial form differs by eps^2, docs/mill.md).
  //
  // The drop depends on the step (docs/mill.md, known limits). The drag pair works with the beads'
  // cell velocities, which in the resting bed move at up to 0.37 U (their faces rest). Measured,
  // the drop against the drag law's integral with the state's cell velocities and against it at
  // the beads' motion (faces, i.e. Ergun); the first agreement at short steps is not explained
  // either (with the cells set to their faces, below, it is 1.6 % off):
  //   dt = 0.01 s (beta dt / rho_f = 31): 97.6 Pa; -7.5 % and -18.2 % (the cells alternate row by
  //        row, up to 1.05 U: an error of the step, which vanishes as it shrinks; which splitting
  //        makes it is not isolated; with the bulk heating of the cells, mill.bulk_heating =
  //        "cells", as until 2026-12-25: 103.5 Pa, -7.0 % and -13.3 %, 0.75 U);
  //   dt = 0.0025 s: 121.5 Pa; -0.15 % and +1.7 %  (with the heating of before: 121.7 Pa, -0.06 %
  //   and +1.9 %; 0.005 s: 119.4 Pa, -0.4 % and 0.0 %; 0.00125 s: 122.1 Pa, +0.1 % and +2.2 %).
  // So the step's error vanishes with the step and leaves about +2 % against Ergun, not explained:
  // it is not the state's cell velocities (a build for the purpose that set them to their faces'
  // mean after each step left the drop at 121.4 Pa, +1.6 %, with the cells at 3e-4 U). Without
  // cells_from_faces the liquid in the bed flowed at 1.37 U and the drop was 46 % above.
  const double U = 1e-3;
  const BedDrop fine = bed_drop(U, 0.0025), coarse = bed_drop(U, 0.01);
  const double ergun_mean = [&] {
    const double phi = fine.phi_mean, eps = 1.0 - phi, L = fine.length;
    return L * (150.0 * phi * phi * 0.02 * U / (eps * 0.64e-6) + 1.75 * phi * 1700.0 * U * U / 0.8e-3);
  }();
  for (const auto& [name, r] : {std::pair<std::string, BedDrop>{"0.0025 s", fine}, {"0.01 s", coarse}})
    MESSAGE("steps of " << name << ": frictional drop " << r.friction << " Pa, drag integral with the beads' cells " << r.drag_cells
                        << " Pa, with their faces " << r.drag_faces << " Pa; mean fraction " << r.phi_mean << "; beads' cells up to "
                        << r.v_cell_max / U << " U, faces " << r.v_face_max / U << " U");
  MESSAGE("Ergun at the mean fraction " << ergun_mean << " Pa");
  // The drag law itself: at the beads' motion (at rest) its integral is Ergun's at the bed's
  // fraction (measured to 2e-5; the fraction varies by 0.1 % over the rows).
  CHECK(fine.drag_faces == test::near(ergun_mean).epsilon(1e-3));
  CHECK(fine.v_face_max < 1e-3 * U);
  // At the finer step the drop meets the integral with the cells (0.15 %) and is 1.7 % above the
  // drag law at the beads' motion; their cell velocities are not their faces' (up to 0.37 U).
  CHECK(fine.friction == test::near(fine.drag_cells).epsilon(5e-3));
  CHECK(fine.friction / fine.drag_faces - 1.0 > 0.005);
  CHECK(fine.friction / fine.drag_faces - 1.0 < 0.04);
  CHECK(fine.v_cell_max > 0.05 * U);
  CHECK(fine.v_cell_max < 0.5 * U);
  // At the longer step its error: 7.5 % below the pair's integral, 18 % below Ergun. (The pins
  // are the measured values: a scheme that closes it must fail them and update docs/mill.md.)
  CHECK(coarse.friction / coarse.drag_cells - 1.0 < -0.04);
  CHECK(coarse.friction / coarse.drag_cells - 1.0 > -0.1);
  CHECK(coarse.friction / coarse.drag_faces - 1.0 < -0.16);
  CHECK(coarse.friction / coarse.drag_faces - 1.0 > -0.22);
  CHECK(coarse.v_cell_max < 1.3 * U);  // (measured 1.05 U)
}

#include <filesystem>
#include <iterator>

#include "core/snapshot.hpp"

// 30 mm of beads at a fraction 0.4 on a screen (bed_on_a_screen: its boundary conditions, not
// the mill's geometry), the liquid pushed through at 1 mm/s: drag and weight compact the beads
// against it. One run of `t_end` at steps of `dt`, or of the stepper's own stable step
// (CFL 0.5) where that is shorter and `own_limit` is set.
struct ScreenRun {
  int steps = 0;
  double t = 0, dt_min = 1e300, rho_max = 0, mass0 = 0, mass = 0;
  int row_max = -1;
  double rho_end = 0;  // the largest density of the last committed state, and its row
  int row_end = -1;
  std::string problem, limit;  // what stopped the run; what limited the last step (own_limit)
};

ScreenRun compact_on_a_screen(GranularPressure scheme, double dt, bool own_limit, double t_end) {
  const std::unique_ptr<Box> column = bed_on_a_screen(1e-3, 0.4, 30, scheme);
  Box& box = *column;
  auto bead_sum = [&box] {
    const ConstView r = box.store["b_rho"].view();
    double m = 0;
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 4; ++i) m += r(i, j);
    return m;
  };
  ScreenRun run;
  run.mass0 = bead_sum();
  while (run.t < t_end - 1e-12) {
    std::string limit;
    const double own = own_limit ? box.mill->stable_dt(0.5, limit) : dt;
    const double step = std::min(dt, own);
    if (own < dt) run.limit = limit;
    box.mill->step(step);
    run.problem = box.mill->candidate_problem();
    if (!run.problem.empty()) break;  // the driver's rule: a broken candidate is never committed
    box.mill->commit();
    run.t += step;
    run.dt_min = std::min(run.dt_min, step);
    ++run.steps;
    const ConstView r = box.store["b_rho"].view();
    run.rho_end = 0;
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 4; ++i) {
        if (r(i, j) > run.rho_max) {
          run.rho_max = r(i, j);
          run.row_max = j;
        }
        if (r(i, j) > run.rho_end) {
          run.rho_end = r(i, j);
          run.row_end = j;
        }
      }
  }
  run.mass = bead_sum();
  return run;
}

TEST_CASE("mill.explicit_granular_pressure_fails_where_the_screen_compacts_the_beads") {
  // The compaction at the screen, with the screen's boundary conditions (as in the bed
  // test: the beads' wall, the liquid's pressure outlet; not the mill's geometry, where the screen
  // is in the side wall behind a ring of solid cells): 30 mm of beads at a fraction 0.4 pressed
  // onto it by their weight and the liquid's drag at 1 mm/s. At 1 ms steps the semi-implicit
  // pressure compacts the bed against the screen to within 1 % of close packing and holds it
  // there to the end of 1 s (measured 0.9995 rho_cp in the screen's row), every bead kept.
  const double rho_cp = 3840.0;
  const ScreenRun semi = compact_on_a_screen(GranularPressure::semi_implicit, 1e-3, false, 1.0);
  MESSAGE("semi-implicit: " << semi.steps << " steps to t = " << semi.t << " s, rho_max/rho_cp " << semi.rho_max / rho_cp << " in row "
                            << semi.row_max << ", at the end " << semi.rho_end / rho_cp << " in row " << semi.row_end
                            << std::string(semi.problem.empty() ? "" : ", stopped: ") << semi.problem);
  CHECK(semi.problem.empty());
  CHECK(semi.steps == 1000);
  CHECK(semi.rho_end > 0.99 * rho_cp);
  CHECK(semi.row_end == 0);  // the bed is densest on the screen
  CHECK(std::fabs(semi.mass / semi.mass0 - 1.0) < 1e-13);  // the screen holds every bead
  // The explicit pressure at the same steps overshoots close packing on the screen once the bed
  // has compacted (measured at step 66, in row 0) and says so, naming its bound; the candidate is
  // not committed.
  const ScreenRun ex = compact_on_a_screen(GranularPressure::explicit_update, 1e-3, false, 1.0);
  MESSAGE("explicit: " << ex.steps << " steps, stopped at t = " << ex.t << " s: " << ex.problem);
  CHECK(ex.problem.find("close packing") != std::string::npos);
  CHECK(ex.problem.find(", 0) at") != std::string::npos);  // in the screen's row
  CHECK(ex.problem.find("explicit granular pressure needs c dt < h") != std::string::npos);
  CHECK(ex.steps > 20);
  CHECK(ex.steps < 200);
  // At the step its own bounds ask for (here the explicit bulk viscosity's, (zeta + eta) dt <
  // rho h^2 / (2 dim), binds before c dt < h) it runs and compacts the bed too, at steps 70 times
  // shorter (measured: shortest 1.4e-5 s against 1e-3 s; 2517 steps for the first 0.1 s, which is
  // all this run covers, against 100).
  const ScreenRun ex_own = compact_on_a_screen(GranularPressure::explicit_update, 1e-3, true, 0.1);
  MESSAGE("explicit at its own limit: " << ex_own.steps << " steps to t = " << ex_own.t << " s, shortest " << ex_own.dt_min
                                        << " s (" << ex_own.limit << "), rho_max/rho_cp " << ex_own.rho_end / rho_cp << ": "
                                        << ex_own.problem);
  CHECK(ex_own.problem.empty());
  CHECK(ex_own.limit.find("explicit bulk viscosity") != std::string::npos);
  CHECK(ex_own.dt_min < 1e-3 / 20);
  CHECK(ex_own.rho_end > 0.98 * rho_cp);
  CHECK(std::fabs(ex_own.mass / ex_own.mass0 - 1.0) < 1e-13);
}

TEST_CASE("mill.restart_ends_bit_for_bit_with_its_time_series") {
  // 0.02 s in one run, or stopped at an odd step and resumed from its checkpoint: the same state bit for bit, the same mill.csv (rows before the
  // restart read back from the folder) and the same energy balance and booked masses (their
  // integrals in the checkpoint), with the feed, the screen, the residence time's window sums and
  // the buoyancy's work (a column of mill.csv: the second half's balance reads it back).
  const std::string file = std::string(SLURRY_SOURCE_DIR) + "/scenes/mill.toml";
  const auto dir = slurry::test::scratch_dir("mill_restart");
  // The ramp over the first 5 ms: the stop comes after it, where a resumed run gives the phases
  // their solids once more and an uninterrupted one does not.
  const std::vector<std::string> sets = {"grid.n=[10,40]", "output.interval=0.01", "mill.throughput=100", "mill.residence_time=true",
                                         "mill.ramp_time=0.005", "time.t_end=0.02", "mill.buoyancy=true"};
  const slurry::test::Ran full = slurry::test::run_file(file, sets, (dir / "full").string());
  REQUIRE(full.outcome.code == exit_ok);
  auto first = sets;
  const long stop = long(full.outcome.step * 3 / 4) | 1;  // inside the window (its second half)
  first.push_back("time.max_steps=" + std::to_string(stop));
  const slurry::test::Ran part = slurry::test::run_file(file, first, (dir / "split").string());
  REQUIRE(part.outcome.code == exit_ok);
  REQUIRE(part.outcome.step == stop);
  CHECK(part.results.at("residence_time_window") > 0.0);  // it stopped inside the window
  const slurry::test::Ran rest = slurry::test::run_file(file, sets, (dir / "split").string(), (dir / "split" / "checkpoint.h5").string());
  REQUIRE(rest.outcome.code == exit_ok);
  CHECK(rest.outcome.first_step == stop);
  CHECK(rest.outcome.step == full.outcome.step);
  const Snapshot a = read_snapshot((dir / "full" / "checkpoint.h5").string());
  const Snapshot b = read_snapshot((dir / "split" / "checkpoint.h5").string());
  CHECK(a.fields.count("m_liquid_sum_x") == 1);
  for (const auto& [name, f] : a.fields) CHECK_MESSAGE(f.values == b.fields.at(name).values, name);
  const std::string ma = test::read_text(dir / "full" / "mill.csv"), mb = test::read_text(dir / "split" / "mill.csv");
  CHECK(std::count(ma.begin(), ma.end(), '\n') > 20);
  CHECK(ma == mb);
  for (const char* k : {"energy_balance", "work", "dissipated", "power", "torque", "mass_in", "mass_out", "suspension_volume_out",
                        "residence_time_mean", "residence_time_window", "energy_balance_second_half", "buoyancy_work",
                        "buoyancy_work_second_half"})
    CHECK_MESSAGE(full.results.at(k) == rest.results.at(k), k);
  CHECK(full.results.at("buoyancy_work") != 0.0);  // the buoyancy's work is booked (and read back with the rows)
  CHECK(full.results.at("mass_out") > 0.0);
}

TEST_CASE("mill.restart_refuses_a_checkpoint_of_earlier_books") {
  // A checkpoint written before 2026-12-24 holds the shaft's work booked with the Laplacian flux
  // and lacks work_laplacian_flux, or lacks the schemes' losses (and mill.csv their columns), or
  // the angular impulses of the beads' work booked as their step applied it: continuing it would
  // mix two bookings. Made here from a fresh checkpoint without the entry;
  // the restart is refused (exit 2) and nothing is written.
  const std::string file = std::string(SLURRY_SOURCE_DIR) + "/scenes/mill.toml";
  const auto dir = slurry::test::scratch_dir("mill_old_checkpoint");
  const std::vector<std::string> sets = {"grid.n=[10,40]", "output.interval=0", "mill.throughput=0", "time.t_end=0.004"};
  const slurry::test::Ran first = slurry::test::run_file(file, sets, dir.string());
  REQUIRE(first.outcome.code == exit_ok);
  const Snapshot s = read_snapshot((dir / "checkpoint.h5").string());
  FieldStore store(s.grid);
  std::vector<std::string> names;
  for (const auto& [name, f] : s.fields) {
    load_field(s, name, store.add(name, f.unit));
    names.push_back(name);
  }
  auto longer = sets;
  longer.back() = "time.t_end=0.008";
  const std::pair<const char*, const char*> entries[5] = {{"model.work_laplacian_flux", "wall's traction"},
                                                          {"model.loss_transport_fluid", "schemes' losses"},
                                                          {"model.heat_withheld", "heat withheld"},
                                                          {"model.rotor_impulse", "as their step applied it"},
                                                          {"model.housing_impulse", "as their step applied it"}};
  for (const auto& [entry, why] : entries) {
    CAPTURE(entry);
    REQUIRE(s.meta.reals.count(entry) == 1);
    SnapshotMeta old = s.meta;
    old.reals.erase(entry);
    const std::string old_file = (dir / "old_checkpoint.h5").string();
    write_snapshot(old_file, store, names, old);
    const std::string csv_before = test::read_text(dir / "mill.csv");
    LoadedScene l = load_scene_file(file, longer);
    RunOptions opt;
    opt.out_dir = dir.string();
    opt.restart = old_file;
    opt.quiet = true;
    const RunOutcome refused = run_scene(l, opt);
    MESSAGE(refused.message);
    CHECK(refused.code == exit_invalid);
    CHECK(refused.message.find("2026-12-24") != std::string::npos);
    CHECK(refused.message.find(why) != std::string::npos);
    CHECK(test::read_text(dir / "mill.csv") == csv_before);
  }
  // The checkpoint as written goes on.
  const slurry::test::Ran resumed = slurry::test::run_file(file, longer, dir.string(), (dir / "checkpoint.h5").string());
  CHECK(resumed.outcome.code == exit_ok);
}

TEST_CASE("mill.restart_refuses_a_checkpoint_of_the_other_screen") {
  // The screen's valves (mill.screen_one_way, 2026-12-25) change what a fed mill does: a
  // checkpoint written before them (no model.screen_one_way), or with the key's other value,
  // would go on with another screen than the one it began with. Both are refused (exit 2); the
  // checkpoint as written goes on, and so does the one from before the key with the plain screen.
  const std::string file = std::string(SLURRY_SOURCE_DIR) + "/scenes/mill.toml";
  const auto dir = slurry::test::scratch_dir("mill_screen_checkpoint");
  const std::vector<std::string> sets = {"grid.n=[10,40]", "output.interval=0", "time.t_end=0.004"};
  const slurry::test::Ran first = slurry::test::run_file(file, sets, dir.string());
  REQUIRE(first.outcome.code == exit_ok);
  const Snapshot s = read_snapshot((dir / "checkpoint.h5").string());
  REQUIRE(s.meta.reals.count("model.screen_one_way") == 1);
  CHECK(s.meta.reals.at("model.screen_one_way") == 1.0);
  FieldStore store(s.grid);
  std::vector<std::string> names;
  for (const auto& [name, f] : s.fields) {
    load_field(s, name, store.add(name, f.unit));
    names.push_back(name);
  }
  SnapshotMeta old = s.meta;
  old.reals.erase("model.screen_one_way");
  const std::string old_file = (dir / "old_checkpoint.h5").string();
  write_snapshot(old_file, store, names, old);
  auto longer = sets;
  longer.back() = "time.t_end=0.008";
  auto plain = longer;
  plain.push_back("mill.screen_one_way=false");
  const std::string csv_before = test::read_text(dir / "mill.csv");
  const std::pair<std::vector<std::string>, std::string> cases[2] = {{longer, old_file},
                                                                     {plain, (dir / "checkpoint.h5").string()}};
  const char* why[2] = {"2026-12-25", "mill.screen_one_way = true"};
  for (int c = 0; c < 2; ++c) {
    CAPTURE(c);
    LoadedScene l = load_scene_file(file, cases[c].first);
    RunOptions opt;
    opt.out_dir = dir.string();
    opt.restart = cases[c].second;
    opt.quiet = true;
    const RunOutcome refused = run_scene(l, opt);
    MESSAGE(refused.message);
    CHECK(refused.code == exit_invalid);
    CHECK(refused.message.find(why[c]) != std::string::npos);
    CHECK(test::read_text(dir / "mill.csv") == csv_before);
  }
  // The checkpoint from before the key goes on with the plain screen it had.
  const slurry::test::Ran old_plain = slurry::test::run_file(file, plain, (dir / "plain").string(), old_file);
  CHECK(old_plain.outcome.code == exit_ok);
  const slurry::test::Ran resumed = slurry::test::run_file(file, longer, dir.string(), (dir / "checkpoint.h5").string());
  CHECK(resumed.outcome.code == exit_ok);
  // The valves worked in this run: the screen's faces closed at some step (mill.csv's column).
  const std::string csv = test::read_text(dir / "mill.csv");
  const std::size_t header_end = csv.find('\n');
  CHECK(csv.substr(0, header_end).find(",screen_closed_faces") != std::string::npos);
  double closed_max = 0.0;
  std::size_t at = header_end + 1;
  while (at < csv.size()) {
    const std::size_t end = csv.find('\n', at);
    const std::string line = csv.substr(at, end - at);
    closed_max = std::max(closed_max, std::stod(line.substr(line.rfind(',') + 1)));
    at = end == std::string::npos ? csv.size() : end + 1;
  }
  MESSAGE("the screen's faces closed at most: " << closed_max);
  CHECK(closed_max > 0.0);
}

TEST_CASE("mill.fluctuation_damping_cools_the_beads_as_the_exact_ode") {
  // Beads at rest in the resting liquid, at a fraction 0.4 (below rho_co: eps = a sqrt(T) with
  // a = eps0 rho^2 G) and T0 = 1 m^2/s^2: with the liquid's damping 2 beta / rho_b (beta at zero
  // slip, 1.25e6 kg/(m^3 s)) T follows dT/dt = -(a sqrt(T) + c) T, whose solution with s = sqrt(T)
  // is s = c s0 e^{-ct/2} / (c + a s0 (1 - e^{-ct/2})): 0.9 % at 40 steps, first order (0.99).
  // Without the damping T stays far above it.
  const double rho_b = 2400.0, T0 = 1.0, t_end = 2e-3;
  const granular::Material m = zirconia();
  const double a = m.eps0 * rho_b * rho_b * granular::G(rho_b, m.rho_cp);
  const double c = 2.0 * bead_drag::beta(bead_drag::Law::gidaspow, 0.4, 1700.0, 0.02, 0.8e-3, 0.0) / rho_b;
  const double e = std::exp(-0.5 * c * t_end), s = c * std::sqrt(T0) * e / (c + a * std::sqrt(T0) * (1.0 - e));
  const double exact = s * s;
  auto run = [&](bool damping, int steps) {
    Box box({4, 4, 1}, {0.01, 0.01, 0}, periodic(), periodic(), 0.0, true, damping);
    CHECK(box.store.has("m_T_damping") == damping);  // the damping's rate field only where it is on
    box.fill(rho_b, 0.0, 0.0);
    const View T = box.store["b_T"].view();
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) T(i, j) = T0;
    for (int n = 0; n < steps; ++n) box.step(t_end / steps);
    return box.store["b_T"].view()(1, 2);
  };
  const double coarse = run(true, 20), fine = run(true, 40), plain = run(false, 40);
  const double order = std::log2(std::fabs(coarse - exact) / std::fabs(fine - exact));
  MESSAGE("T after 2 ms: damped " << coarse << " (20 steps), " << fine << " (40), exact " << exact << ", order " << order
                                  << "; undamped " << plain << " (a = " << a << " 1/s per sqrt(T), c = " << c << " 1/s)");
  CHECK(fine == test::near(exact).epsilon(0.02));
  CHECK(order > 0.8);
  CHECK(plain > 2.0 * exact);
}

TEST_CASE("mill.residence_time_of_the_feed_from_the_mean_liquid_flux") {
  // A coarse mill (10 x 40) fed 100 kg/h for 0.1 s: the tracer rides the second half's mean
  // liquid flux. Its feed is the throughput (the VOF's own face sums at the floor), its volume
  // the suspension's, all of it leaves, and it leaves earlier than V / Q (the mean flow's
  // recirculations are dead to it: Levenspiel's active fraction below 1).
  const slurry::test::Ran r = run_mill({"grid.n=[10,40]", "mill.throughput=100", "mill.residence_time=true", "time.t_end=0.1",
                                        "output.interval=0"}, "rtd");
  REQUIRE(r.outcome.code == 0);
  MESSAGE("mean " << r.results.at("residence_time_mean") << " s of V / Q = " << r.results.at("residence_time_nominal") << " s; std "
                  << r.results.at("residence_time_std") << " s; divergence " << r.results.at("residence_time_divergence")
                  << ", correction " << r.results.at("residence_time_correction") << "; " << r.results.at("residence_time_steps") << " steps");
  CHECK(r.results.at("residence_time_feed") == test::near(100.0 / 3600.0 / 1700.0).epsilon(1e-9));
  CHECK(r.results.at("residence_time_recovered") == test::near(1.0).epsilon(1e-6));
  CHECK(r.results.at("residence_time_window") == test::near(0.05).epsilon(0.02));
  // V / Q: the suspension's volume (less what sits in cells under 1 % liquid) over the feed.
  const double V = r.results.at("residence_time_nominal") * r.results.at("residence_time_feed");
  const double suspension = r.results.at("open_volume") - 0.03 * 3.14159265358979 * 0.05 * 0.05;  // the air above 0.17 m
  CHECK(V == test::near(suspension).epsilon(0.03));
  // The projected mean flux is divergence-free, so the mean time is the volume downstream of the
  // feed over Q (Danckwerts), whatever the recirculations; what the mean flux never reaches is
  // dead to the tracer (Levenspiel's active fraction, the reached share of V / Q).
  CHECK(r.results.at("residence_time_divergence_after") < 1e-12);
  // (Measured 1.0 %, 0.8 % with the beads' cell-centred heating: how far the discrete tracer is
  // from Danckwerts' identity at 10 x 40 depends on the flow it rides.)
  CHECK(r.results.at("residence_time_mean") == test::near(r.results.at("residence_time_reached_over_feed")).epsilon(0.015));
  CHECK(r.results.at("residence_time_active_fraction") > 0.2);
  CHECK(r.results.at("residence_time_active_fraction") <= 1.0);
}

TEST_CASE("mill.books_that_make_energy_stop_the_run") {
  // A run whose energy books make energy from nothing is a numerical instability, not a result:
  // the candidate step is refused (exit 3, the last good state kept) once the energy made exceeds
  // a hundredth of the shaft's work plus the mill's kinetic energy scale, 1/2 M (Omega r_disk)^2
  // (at rest 1/2 M g H). On 2026-12-25 the closed chamber at h = 0.5 mm (100 x 400, CFL 0.2) made
  // 74 J from 0.8 J of shaft work within 0.6 ms of its ramp (the dilute beads over the bed,
  // docs/mill.md), and the damped fed mill there 7.0 J by t = 0.034 s against 6.3 J of work; both
  // went on silently, and their powers over 0.1-0.2 s were the grid studies' finest points. (Those
  // runs take minutes; here the rule on their numbers, and the closed mill's test above runs a
  // lower floor to its exit 3 and checks that a sound run's whole books lose energy.)
  // The measured stops (made, its running minimum, the shaft's work, the kinetic scale [J]):
  CHECK(slurry::books_make_energy(1.82, 0.0, 0.74, 180.4));          // the closed chamber at 0.5 mm, t = 0.0142 s
  CHECK(slurry::books_make_energy(1.89, -0.01, 5.32, 181.3));        // the damped fed mill at 0.5 mm, t = 0.0317 s
  CHECK(slurry::books_make_energy(74.0, 0.0, 0.79, 180.4));          // what the first went on to make
  // Sound runs: the closed mill's whole run at 25 x 100, the fed mill at 1 mm at its worst moment,
  // the first step's round-off.
  CHECK_FALSE(slurry::books_make_energy(-7.31, -7.31, 174.4, 180.4));
  CHECK_FALSE(slurry::books_make_energy(0.39, -0.05, 3.48, 181.3));
  CHECK_FALSE(slurry::books_make_energy(1.05e-6, 0.0, 1.4e-8, 180.4));
  // The bound, 0.01 (|W| + K) = 1.8116 J here, counted from the running minimum: a burst after the
  // schemes have lost 10 J is caught as soon as it has made the bound since then.
  CHECK_FALSE(slurry::books_make_energy(1.81, 0.0, 0.7622, 180.4));
  CHECK(slurry::books_make_energy(1.82, 0.0, 0.7622, 180.4));
  CHECK_FALSE(slurry::books_make_energy(-10.0 + 1.81, -10.0, 0.7622, 180.4));
  CHECK(slurry::books_make_energy(-10.0 + 1.82, -10.0, 0.7622, 180.4));
  CHECK(slurry::books_make_energy(std::nan(""), 0.0, 0.7622, 180.4));  // not a number: an instability
}

TEST_CASE("mill.buoyancy_runaway_rule_and_the_former_runaways_books") {
  // mill.buoyancy is one-sided: the beads feel -phi_b grad p, the fluid no reaction. Until
  // 2026-12-24 the fed mill at 3000 rpm on 25 x 100 (60 kg/h) ran away with it: the beads pushed
  // by the fluid's pressure dragged the fluid, whose pressure (-1e7 Pa in the bed at t = 0.1477 s)
  // pushed them harder, and the buoyancy's work, -0.1 J over the first 0.14 s, reached 1300 J
  // within 0.5 ms. The run stopped there with exit 3 (step 2540's candidate would have brought the
  // work to 3.859 J against the shaft's 381.7 J). What fed it was the screen: the lagged pressure
  // acceleration of its cells left out the outlet's face (NsStepper::pressure_acceleration_from_
  // pressure), so their liquid never felt the pressure drop to the outlet. Since that fix the same
  // run goes on (below), and so do 3000 rpm at 50 kg/h, the closed chamber at 3000 rpm and the fed
  // mill at 4000 rpm (measured: the buoyancy's work -0.11, -0.12 and -0.16 % of the shaft's). The
  // rule that stops a run whose buoyancy does more than a hundredth of the shaft's work stays, and
  // is checked on those numbers (no scene here runs away any more, so the rule's exit 3 is not
  // exercised end to end: the driver's path for a model's candidate_problem is, by the other
  // models' and the mill's own failure tests):
  CHECK_FALSE(slurry::buoyancy_runs_away(-0.0006 * 400.0, 400.0, 6.0));  // the sweep's normal -0.06 %
  CHECK_FALSE(slurry::buoyancy_runs_away(1e-9, 0.0, 6.0));               // at rest: round-off
  CHECK(slurry::buoyancy_runs_away(1300.0, 400.0, 6.0));
  CHECK(slurry::buoyancy_runs_away(38.7, 375.5, 6.0));
  CHECK(slurry::buoyancy_runs_away(3.76, 374.3, 6.0));         // the bound: 0.01 W + 1e-3 E0 = 3.749 J
  CHECK_FALSE(slurry::buoyancy_runs_away(3.70, 374.3, 6.0));
  SLURRY_SKIP_IF(SLURRY_SANITIZED, "Release runs of the 25 x 100 mill at 3000 rpm; the rule is checked above");
  // The run that ran away: it must now finish, its buoyancy a small sink.
  const slurry::test::Ran r = run_mill({"mill.rpm=3000", "mill.throughput=60", "mill.buoyancy=true", "time.t_end=0.16",
                                        "output.interval=0"}, "buoyancy_runaway");
  MESSAGE("3000 rpm with buoyancy: exit " << r.outcome.code << " at t = " << r.outcome.t << " s: " << r.outcome.message
                                          << "; buoyancy work " << r.results.at("buoyancy_work") << " J, shaft work " << r.results.at("work") << " J");
  REQUIRE(r.outcome.code == 0);
  CHECK(std::fabs(r.results.at("buoyancy_work")) < 0.005 * r.results.at("work"));
  // The displaced volume alone at the same speed left its books 34.5 % off before the fix (the
  // liquid it displaces driven by nothing that moves the beads with it, it seemed); after it they
  // close as the seed's equations' do: they lose, beyond the booked losses, less than 1.2 % (measured
  // 0.91 % over 0.08-0.16 s; 0.13 % before the bulk heating's change of 2026-12-25). Left out of the
  // books, the displaced volume's work (2.6 % of the shaft's in the options table's 0.2 s run; not
  // measured in this one) would make them negative (inferred, not run).
  const slurry::test::Ran a = run_mill({"mill.rpm=3000", "mill.throughput=60", "mill.displaced_volume=true", "time.t_end=0.16",
                                        "output.interval=0"}, "displaced_alone");
  REQUIRE(a.outcome.code == 0);
  MESSAGE("3000 rpm with the displaced volume alone: beyond the booked losses "
          << a.results.at("energy_balance_beyond_booked_losses_second_half") << ", balance " << a.results.at("energy_balance_second_half"));
  CHECK(a.results.at("energy_balance_beyond_booked_losses_second_half") > 0.0);
  CHECK(a.results.at("energy_balance_beyond_booked_losses_second_half") < 0.012);
  // With the displaced volume as well the liquid rises where the beads press down (measured over
  // 0.2 s before the screen's fix: the buoyancy's work -0.12 % of the shaft's, 3564 W, the books
  // 0.33 % open beyond the booked losses).
  const slurry::test::Ran d = run_mill({"mill.rpm=3000", "mill.throughput=60", "mill.buoyancy=true", "mill.displaced_volume=true",
                                        "time.t_end=0.16", "output.interval=0"}, "buoyancy_displaced");
  MESSAGE("3000 rpm with buoyancy and the displaced volume: exit " << d.outcome.code << " at t = " << d.outcome.t << " s; buoyancy work "
                                                                 << d.results.at("buoyancy_work") << " J of the shaft's " << d.results.at("work") << " J");
  REQUIRE(d.outcome.code == 0);
  CHECK(std::fabs(d.results.at("buoyancy_work")) < 0.005 * d.results.at("work"));
  // The divergence of the liquid's faces moved liquid across the surface, where beads crossed it,
  // and the books took it in: the suspension's volume still closes to round-off. (Left out of the
  // books, the unbooked part would be its size: 4.5e-6 m^3, 0.4 % of the volume; 6.4e-6 m^3 through
  // the plain screen.)
  MESSAGE("displaced liquid " << d.results.at("suspension_volume_displaced") << " m^3, unbooked relative "
                              << d.results.at("suspension_volume_unbooked_relative"));
  CHECK(std::fabs(d.results.at("suspension_volume_displaced")) > 1e-7);
  CHECK(std::fabs(d.results.at("suspension_volume_unbooked_relative")) < 1e-12);
  CHECK(std::fabs(d.results.at("bead_mass_change_relative")) < 1e-12);
  // The energy books close with the displaced volume's work among the sources, as well as without
  // the option (measured over 0.08-0.16 s: 0.80 % open beyond the booked losses, the work 2.01 % of
  // the shaft's; 0.11 % and 2.00 % before the bulk heating's change of 2026-12-25, 0.22 % and 1.98 %
  // through the plain screen): the books lose, and left out of them the work would make them about
  // -1.2 % (inferred: 0.80 - 2.01 %), energy made.
  const double beyond = d.results.at("energy_balance_beyond_booked_losses_second_half");
  const double share = d.results.at("displacement_work_second_half");
  MESSAGE("energy balance beyond the booked losses " << beyond << ", the displaced volume's work " << share << " of the shaft's");
  CHECK(beyond > 0.0);
  CHECK(beyond < 0.012);
  CHECK(share > 0.015);
}

TEST_CASE("mill.displaced_volume_runs_the_scene_with_its_books") {
  // The closed chamber with both volume-averaged terms over its ramp (0.05 s; under the
  // sanitizers too: the scene's path of the option): the suspension's and the beads' books close
  // to round-off, and the pressure's work on the displaced volume is booked as a source, a small
  // one (measured 0.099 J of the shaft's 18.3 J). (The liquid it moves across the surface, where
  // the books must take it in, comes later: mill.buoyancy_runaway_rule_and_the_former_runaways_books.)
  const slurry::test::Ran r = run_mill({"mill.throughput=0", "mill.buoyancy=true", "mill.displaced_volume=true", "time.t_end=0.05",
                                        "output.interval=0"}, "displaced_books");
  REQUIRE(r.outcome.code == 0);
  MESSAGE("displacement work " << r.results.at("displacement_work") << " J of the shaft's " << r.results.at("work") << " J");
  CHECK(std::fabs(r.results.at("suspension_volume_unbooked_relative")) < 1e-12);
  CHECK(std::fabs(r.results.at("bead_mass_change_relative")) < 1e-12);
  CHECK(r.results.at("displacement_work") > 0.002 * r.results.at("work"));
  CHECK(r.results.at("displacement_work") < 0.02 * r.results.at("work"));
}

TEST_CASE("mill.vented_mill_holds_its_product_lines_level") {
  // mill.vent opens the lid to the air at p = 0. With the screen opening into the product line's
  // suspension standing at the chamber's level (mill.product_level = 0.17 m, the scene's level),
  // the mill at rest (fed at 50 kg/h, 0.05 s) keeps its level: what is fed leaves (measured: 0.37
  // of the 0.41 cm^3 fed, the level rising by what the outflow lags), the liquid stays nearly
  // still (measured 3.5 mm/s; the beads settling from their computed bed, 1.7 mm/s, drag it), and
  // the books close. Before the screen's cells felt the outlet's face in their pressure
  // acceleration (fixed 2026-12-24) this mill blew up at t = 0.017 s.
  const slurry::test::Ran r = run_mill({"mill.rpm=0", "mill.vent=true", "mill.product_level=0.17", "time.t_end=0.05",
                                        "output.interval=0"}, "vent_rest");
  REQUIRE(r.outcome.code == 0);
  const double fed = r.results.at("suspension_volume_in"), out = r.results.at("suspension_volume_out");
  MESSAGE("vented at rest: " << out << " of " << fed << " m^3 fed left, fluid speed " << r.results.at("fluid_speed_max")
                             << " m/s, suspension volume change " << r.results.at("suspension_volume_change_relative"));
  CHECK(out > 0.5 * fed);
  CHECK(out < 1.1 * fed);
  CHECK(r.results.at("fluid_speed_max") < 0.01);
  CHECK(std::fabs(r.results.at("suspension_volume_change_relative")) < 1e-4);
  CHECK(std::fabs(r.results.at("suspension_volume_unbooked_relative")) < 1e-12);
  CHECK(std::fabs(r.results.at("bead_mass_change_relative")) < 1e-12);
  // A product line standing within the screen's height is refused, with the key named.
  std::string refused;
  try {
    load_scene_file(std::string(SLURRY_SOURCE_DIR) + "/scenes/mill.toml", {"mill.product_level=0.155"});
  } catch (const SceneError& e) {
    for (const auto& p : e.problems()) refused += p + "\n";
  }
  CHECK(refused.find("mill.product_level") != std::string::npos);
  SLURRY_SKIP_IF(SLURRY_SANITIZED, "the free discharge's run; the vent's path ran above");
  // A free discharge (the product line's level below the screen: p = 0 over it) drains the
  // suspension through the screen, 2.7 % of it in 0.05 s (measured 30.5 cm^3, 75 times the feed,
  // through the one-way screen; 26 cm^3 through the plain one).
  const slurry::test::Ran d = run_mill({"mill.rpm=0", "mill.vent=true", "mill.product_level=0", "time.t_end=0.05",
                                        "output.interval=0"}, "vent_free");
  REQUIRE(d.outcome.code == 0);
  MESSAGE("free discharge: " << d.results.at("suspension_volume_out") << " m^3 left");
  CHECK(d.results.at("suspension_volume_out") > 30.0 * fed);
  CHECK(std::fabs(d.results.at("suspension_volume_unbooked_relative")) < 1e-12);
}
