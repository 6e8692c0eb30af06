// The temperature step's ledger (GranularStepper::last_stats().temperature, TemperatureLedger):
// where the beads' fluctuation energy 3/2 rho T went in one step, as the step's integrator moved
// it. The mill's energy balance books these, so each channel is checked against a known answer:
//  - homogeneous cooling at eps dt = 3 (implicit, exponential): the dissipation is exactly the
//    thermal energy lost; a trapezoid of 3/2 rho eps T at the step's ends (the mill's booking
//    until 2026-12-22) is far off there;
//  - the explicit update with an extra sink k: its shares are 3/2 rho eps(T) T dt and 3/2 rho k T
//    dt exactly;
//  - a sheared, non-uniform, conducting, expanding and compressing annulus with a sink and an
//    active floor: the channels close the thermal energy's change to the solver's tolerance, and
//    every channel is at work;
//  - a partly empty annulus: the heat the fill scaling withholds is what the seed's heating adds.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>
#include <memory>
#include <vector>

#include "core/boundary.hpp"
#include "kernels/granular_laws.hpp"
#include "solvers/granular_stepper.hpp"

using namespace slurry;

namespace {

granular::Material bead_material() { return granular::kinetic_theory(1e-3, 2500.0, 0.9, 1300.0, 1600.0, 1300.0, 1.0); }

double thermal_energy(const Grid& g, const FieldStore& s) {
  const ConstView rho = s["rho"].cview(), T = s["T"].cview();
  double e = 0;
  for (int j = 0; j < g.n[1]; ++j)
    for (int i = 0; i < g.n[0]; ++i) e += 1.5 * rho(i, j) * T(i, j) * g.cell_volume(i, j, 0);
  return e;
}

// A periodic n x n box of beads at rest, 1 cm wide, rho and T per cell from init(i, j, rho, T),
// with a uniform extra sink [1/s] (none if 0).
struct Box {
  Grid grid;
  FieldStore store;
  BoundarySet bc;
  std::unique_ptr<GranularStepper> beads;
  template <class Init>
  Box(GranularDissipation scheme, int n, double sink, Init init)
      : grid(Grid::make(Geometry::cartesian2, {n, n, 1}, {0, 0, 0}, {0.01, 0.01, 0}, 1)), store(grid) {
    for (auto& f : bc.face) f.type = BcType::periodic;
    GranularOptions o;
    o.material = bead_material();
    o.dissipation = scheme;
    o.T_floor = 1e-14;
    o.solver.pcg = true;
    o.solver.tol = 1e-13;
    beads = std::make_unique<GranularStepper>(store, bc, o);
    if (sink > 0) {
      store.add("sink", "1/s");
      const View k = store["sink"].view();
      for (int j = 0; j < grid.n[1]; ++j)
        for (int i = 0; i < grid.n[0]; ++i) k(i, j) = sink;
      beads->set_temperature_sink("sink");
    }
    const View rho = store["rho"].view(), T = store["T"].view();
    for (int j = 0; j < grid.n[1]; ++j)
      for (int i = 0; i < grid.n[0]; ++i) init(i, j, rho(i, j), T(i, j));
    beads->prepare();
  }
  // A uniform box.
  Box(GranularDissipation scheme, double rho0, double T0, double sink)
      : Box(scheme, 4, sink, [=](int, int, double& rho, double& T) {
          rho = rho0;
          T = T0;
        }) {}
  double volume() const { return 0.01 * 0.01; }
  // One step, committed: the thermal energy before and after, and the step's ledger.
  struct Stepped {
    double E0, E1;
    TemperatureLedger ledger;
  };
  Stepped step(double dt) {
    const double E0 = thermal_energy(grid, store);
    beads->step(dt);
    REQUIRE(beads->candidate_problem().empty());
    REQUIRE(beads->last_stats().converged);
    beads->commit();
    return {E0, thermal_energy(grid, store), beads->last_stats().temperature};
  }
};

// An annulus of beads (axisymmetric with swirl, 16 x 8, periodic in z) between walls 1 cm
// apart, the inner one turning at 2 m/s; the beads heated face by face as their momentum loses
// energy.
Grid annulus_grid() { return Grid::make(Geometry::axisymmetric, {16, 8, 1}, {0.1, 0.0, 0.0}, {0.11, 0.005, 0.0}, 1); }
BoundarySet sheared_annulus_walls() {
  BoundarySet bc;
  for (int f = 0; f < 4; ++f) bc.face[std::size_t(f)].type = f < 2 ? BcType::no_slip : BcType::periodic;
  bc.face[0].velocity = {0.0, 0.0, 2.0};
  return bc;
}
GranularOptions annulus_options(double T_floor) {
  GranularOptions o;
  o.material = bead_material();
  o.swirl = true;
  o.heating = GranularHeating::momentum_faces;
  o.T_floor = T_floor;
  o.solver.pcg = true;
  o.solver.tol = 1e-13;
  return o;
}

}  // namespace

TEST_CASE("granular.temperature_ledger_books_the_exponential_steps_own_cooling") {
  const granular::Material m = bead_material();
  const double rho0 = 1000.0, T0 = 1e-2, eps = granular::transport(m, rho0, T0).eps;
  const double dt = 3.0 / eps;  // eps dt = 3 at the start
  Box box(GranularDissipation::implicit_exponential, rho0, T0, 0.0);
  const auto [E0, E1, L] = box.step(dt);
  const double T1 = box.store["T"].cview()(1, 1);
  MESSAGE("eps dt = 3: T " << T0 << " -> " << T1 << ", thermal energy lost " << E0 - E1 << " J/m, ledger " << L.dissipated);
  CHECK(L.heated == 0.0);
  CHECK(std::fabs(L.expanded) < 1e-14 * E0);
  CHECK(L.floor_added == 0.0);
  CHECK(L.dissipated == test::near(E0 - E1).epsilon(1e-10));
  // The trapezoid of 3/2 rho eps T at the ends over-counts a decay that fast by far.
  const double trapezoid = 1.5 * rho0 * 0.5 * (eps * T0 + granular::transport(m, rho0, T1).eps * T1) * dt * box.volume();
  MESSAGE("trapezoid of 3/2 rho eps T: " << trapezoid << " J/m, " << trapezoid / (E0 - E1) << " of the loss");
  CHECK(trapezoid > 1.3 * (E0 - E1));
}

TEST_CASE("granular.temperature_ledger_splits_the_explicit_update_by_its_rates") {
  const granular::Material m = bead_material();
  const double rho0 = 1000.0, T0 = 1e-2, k = 40.0, eps = granular::transport(m, rho0, T0).eps;
  const double dt = 0.2 / (eps + k);
  Box box(GranularDissipation::explicit_update, rho0, T0, k);
  const auto [E0, E1, L] = box.step(dt);
  MESSAGE("eps " << eps << " 1/s, sink " << k << " 1/s: dissipated " << L.dissipated << ", sunk " << L.sunk << " J/m");
  CHECK(L.dissipated == test::near(1.5 * rho0 * eps * T0 * dt * box.volume()).epsilon(1e-10));
  CHECK(L.sunk == test::near(1.5 * rho0 * k * T0 * dt * box.volume()).epsilon(1e-10));
  CHECK(L.dissipated + L.sunk == test::near(E0 - E1).epsilon(1e-10));
}

TEST_CASE("granular.temperature_ledger_closes_the_thermal_energy_of_a_sheared_expanding_annulus") {
  // An annulus of beads (axisymmetric with swirl, 16 x 8, periodic in z) sheared by its inner
  // wall at 2 m/s, its density and temperature non-uniform (so that it expands here, compresses
  // there and conducts heat), with a sink of 30 1/s and a floor that the coldest cells reach.
  const Grid grid = annulus_grid();
  FieldStore store(grid);
  GranularStepper beads_(store, sheared_annulus_walls(), annulus_options(2e-4));
  store.add("sink", "1/s");
  const View k = store["sink"].view(), rho = store["rho"].view(), T = store["T"].view();
  for (int j = 0; j < grid.n[1]; ++j)
    for (int i = 0; i < grid.n[0]; ++i) {
      k(i, j) = 30.0;
      rho(i, j) = 900.0 + 300.0 * std::sin(0.4 * i + 0.8 * j);
      T(i, j) = i > 12 ? 2.1e-4 : 1e-3 * (1.0 + 0.5 * std::cos(0.7 * i - 0.3 * j));
    }
  beads_.set_temperature_sink("sink");
  beads_.prepare();
  TemperatureLedger sum;
  const double E0 = thermal_energy(grid, store);
  double worst = 0;
  for (int n = 0; n < 40; ++n) {
    const double e0 = thermal_energy(grid, store);
    beads_.step(2e-4);
    REQUIRE(beads_.candidate_problem().empty());
    REQUIRE(beads_.last_stats().converged);
    beads_.commit();
    const TemperatureLedger& L = beads_.last_stats().temperature;
    const double booked = L.heated - L.dissipated - L.expanded - L.sunk + L.floor_added;
    worst = std::max(worst, std::fabs(thermal_energy(grid, store) - e0 - booked) / L.heated);
    sum.heated += L.heated;
    sum.dissipated += L.dissipated;
    sum.expanded += L.expanded;
    sum.sunk += L.sunk;
    sum.floor_added += L.floor_added;
  }
  const double dE = thermal_energy(grid, store) - E0;
  MESSAGE("40 steps: heated " << sum.heated << ", dissipated " << sum.dissipated << ", expansion " << sum.expanded << ", sunk "
                              << sum.sunk << ", floor " << sum.floor_added << " J; change " << dE << " J; worst step's gap "
                              << worst << " of its heating");
  CHECK(worst < 1e-9);
  // Every channel at work (a channel left at 0 would close the books as well).
  CHECK(sum.heated > 0.0);
  CHECK(sum.dissipated > 0.0);
  CHECK(sum.expanded > 1e-4 * sum.heated);
  CHECK(sum.sunk > 1e-2 * sum.heated);
  CHECK(sum.floor_added > 0.0);
}

TEST_CASE("granular.temperature_ledger_splits_each_cells_removal_under_conduction") {
  // Beads at rest in a periodic box, T non-uniform and the density set so that the pressure is
  // uniform (nothing moves, nothing heats), with conduction and a sink k: each cell's removal is
  // known from its own T, T' and rates, and the split among eps and k is per cell. For the explicit
  // update that is 3/2 rho eps(T) T dt and 3/2 rho k T dt; for the exponential one the frozen-rate
  // solution's rho / dt [(q - 1)(T' - T) + x T], x = (eps(T_mid) + k) dt, q = x / (1 - e^-x), with
  // T_mid as the step estimates it, split eps_mid : k. A ledger that left out the conduction the
  // solve balanced, or split the domain's total instead of each cell's, is off by percents here.
  const granular::Material m = bead_material();
  const int n = 8;
  const double k = 30.0, T_floor = 1e-14;  // (the Box's floor)
  for (const auto scheme : {GranularDissipation::explicit_update, GranularDissipation::implicit_exponential}) {
    const bool implicit = scheme == GranularDissipation::implicit_exponential;
    CAPTURE(implicit);
    const double P0 = granular::pressure(m, 1000.0, 1e-3);
    Box box(scheme, n, k, [&](int i, int j, double& rho, double& T) {
      T = 1e-3 * (1.0 + 0.6 * std::sin(2.0 * 3.14159265358979 * (i + 0.5) / n) * std::cos(2.0 * 3.14159265358979 * (j + 0.5) / n));
      double lo = 100.0, hi = 1290.0;  // P(rho, T) = P0, below rho_co (no yield pressure)
      for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (granular::pressure(m, mid, T) < P0 ? lo : hi) = mid;
      }
      rho = 0.5 * (lo + hi);
    });
    const Grid& grid = box.grid;
    const FieldStore& store = box.store;
    double rate_max = 0;
    std::vector<double> T0(std::size_t(n * n));
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double rho = store["rho"].cview()(i, j), T = store["T"].cview()(i, j);
        rate_max = std::max(rate_max, granular::transport(m, rho, T).eps + k);
        T0[std::size_t(j * n + i)] = T;
      }
    const double dt = (implicit ? 3.0 : 0.5) / rate_max;
    const TemperatureLedger led = box.step(dt).ledger;
    const ConstView T1 = store["T"].cview(), r = store["rho"].cview();
    double dissipated = 0, sunk = 0, conducted = 0, speed = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double t = T0[std::size_t(j * n + i)], t1 = T1(i, j), rc = r(i, j), V = grid.cell_volume(i, j, 0);
        const double eps_n = granular::transport(m, rc, t).eps;
        double e = eps_n, removed = rc * (eps_n + k) * t, alone = t * (1.0 - (eps_n + k) * dt);
        if (implicit) {
          const double rate = eps_n + k, phi_half = -std::expm1(-0.5 * rate * dt) / rate;
          const double t_mid = std::max({t * (1.0 - rate * phi_half), granular::homogeneous_cooling_temperature(m, rc, t, 0.5 * dt), T_floor});
          e = granular::transport(m, rc, t_mid).eps;
          const double x = (e + k) * dt, q = x / -std::expm1(-x);
          removed = rc / dt * ((q - 1.0) * (t1 - t) + x * t);
          alone = t * std::exp(-x);
        }
        dissipated += 1.5 * dt * V * removed * e / (e + k);
        sunk += 1.5 * dt * V * removed * k / (e + k);
        conducted = std::max(conducted, std::fabs(t1 - alone) / t);  // what conduction moved in the cell
        speed = std::max(speed, std::fabs(store["u"].cview()(i, j)));
      }
    MESSAGE("dissipated " << led.dissipated << " (cells: " << dissipated << "), sunk " << led.sunk << " (" << sunk
                          << "); conduction moved T' by up to " << conducted << " of T; largest speed " << speed << " m/s");
    CHECK(speed < 1e-12);
    CHECK(conducted > 0.05);  // the conduction matters in the cells' balance
    CHECK(led.heated < 1e-12 * led.dissipated);
    CHECK(led.dissipated == test::near(dissipated).epsilon(1e-9));
    CHECK(led.sunk == test::near(sunk).epsilon(1e-9));
  }
}

TEST_CASE("granular.temperature_ledger_books_the_heat_the_fill_scaling_withholds") {
  // The sheared annulus, partly empty (rho 20-100 kg/m^3 against rho_floor = 80): one step from
  // the same state with the heating scaled by rho / rho_floor in partly empty cells and with the
  // seed's. The momentum step is the same in both, so the seed's heating is the scaled one plus
  // what the scaling withheld, exactly; the seed's withholds nothing.
  TemperatureLedger got[2];
  for (int q = 0; q < 2; ++q) {
    const Grid grid = annulus_grid();
    FieldStore store(grid);
    GranularOptions o = annulus_options(1e-8);
    o.partly_empty_heating = q == 0 ? PartlyEmptyHeating::fill_scaled : PartlyEmptyHeating::seed;
    GranularStepper beads(store, sheared_annulus_walls(), o);
    const View rho = store["rho"].view(), T = store["T"].view();
    for (int j = 0; j < grid.n[1]; ++j)
      for (int i = 0; i < grid.n[0]; ++i) {
        rho(i, j) = 60.0 + 40.0 * std::sin(0.4 * i + 0.8 * j);
        T(i, j) = 1e-3 * (1.0 + 0.5 * std::cos(0.7 * i - 0.3 * j));
      }
    beads.prepare();
    beads.step(2e-4);
    REQUIRE(beads.candidate_problem().empty());
    REQUIRE(beads.last_stats().converged);
    got[q] = beads.last_stats().temperature;
  }
  MESSAGE("scaled: heated " << got[0].heated << " J, withheld " << got[0].withheld << " J; the seed's: heated " << got[1].heated
                            << " J, withheld " << got[1].withheld);
  CHECK(got[0].withheld > 0.05 * got[0].heated);
  CHECK(got[1].withheld == 0.0);
  CHECK(got[1].heated == test::near(got[0].heated + got[0].withheld).epsilon(1e-12));
}

TEST_CASE("granular.bulk_stress_work_is_zeta_div2_at_uniform_density_and_the_corrections_work_across_a_gradient") {
  // One cell, zeta = 3 and eta = 2 Pa s, rho = 1000 kg/m^3, dt = 1e-4 s, c^2 = 50 m^2/s^2: the
  // bulk share (zeta + eta) / (rho dt) = 50 m^2/s^2 of the stiffness ce = c^2 + bulk = 100. The
  // correction's dP is -ce dt div(rho_up U) (the linearised mass balance), its bulk share's work on
  // the faces -dP_bulk div U, less the eta (div U)^2 that 2 eta kappa:kappa holds.
  const double zeta = 3.0, eta = 2.0, rho = 1000.0, dt = 1e-4, c2 = 50.0, bulk = (zeta + eta) / (rho * dt), div = 0.7;
  const double ce = c2 + bulk;
  auto dP_of = [&](double stiffness, double div_flux) { return -stiffness * dt * div_flux; };
  // Uniform density: div(rho_up U) = rho div U, and the work is the seed's zeta (div v)^2.
  CHECK(bulk_stress_work(dP_of(ce, rho * div), div, ce, bulk, eta) == test::near(zeta * div * div).epsilon(1e-12));
  // The density falling along the flow (U.grad(rho) = -400 kg/(m^3 s)): the stress did far less
  // work than zeta (div v)^2 (0.07 against 1.47 W/m^3), which the cells' heating would have booked.
  const double falling = rho * div - 400.0;
  CHECK(bulk_stress_work(dP_of(ce, falling), div, ce, bulk, eta) ==
        test::near((zeta + eta) * div * falling / rho - eta * div * div).epsilon(1e-12));
  CHECK(bulk_stress_work(dP_of(ce, falling), div, ce, bulk, eta) == test::near(0.07).epsilon(1e-9));
  // Steeper, the mass flux converging where the faces diverge: the stress gave the flow energy,
  // a negative heating (the temperature step takes it from T as a rate).
  CHECK(bulk_stress_work(dP_of(ce, -100.0), div, ce, bulk, eta) < 0.0);
  // A cell the solve's cap stiffened (ce 40 times c^2 + bulk): dP is 40 times larger, but the
  // bulk stress keeps its size, and so does its work (the cap stands for a larger dP/drho).
  CHECK(bulk_stress_work(dP_of(40.0 * ce, rho * div), div, 40.0 * ce, bulk, eta) == test::near(zeta * div * div).epsilon(1e-12));
  // No stiffness at all (an empty cell): nothing but -eta (div U)^2, no division by 0.
  CHECK(bulk_stress_work(-1.0, div, 0.0, 0.0, eta) == test::near(-eta * div * div).epsilon(1e-12));
}
