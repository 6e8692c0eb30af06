// Solid cells in the granular phase (GranularStepper::set_solid): the mill's shaft and disks. A
// spinning solid must drive the beads as a domain wall turning at the same surface speed does,
// hold no grains, and let none through.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>
#include <vector>

#include "core/boundary.hpp"
#include "kernels/granular_laws.hpp"
#include "solvers/granular_stepper.hpp"

using namespace slurry;

namespace {

granular::Material beads() { return granular::kinetic_theory(1e-3, 2500.0, 0.9, 1300.0, 1600.0, 1300.0, 1.0); }

struct Annulus {
  Grid grid;
  FieldStore store;
  BoundarySet bc;
  std::unique_ptr<GranularStepper> beads_;
  // (wall_omega: x_lo turns as omega r besides its swirl wall_speed, where pad_lo = 0.)
  Annulus(int pad_lo, int pad_hi, double wall_speed, bool disk, double wall_omega = 0.0)
      : grid(Grid::make(Geometry::axisymmetric, {16 + pad_lo + pad_hi, 8, 1},
                        {0.1 - pad_lo * 0.01 / 16, 0.0, 0.0}, {0.11 + pad_hi * 0.01 / 16, 0.005, 0.0}, 1)),
        store(grid) {
    for (int f = 0; f < 4; ++f) bc.face[std::size_t(f)].type = f < 2 ? BcType::no_slip : BcType::periodic;
    if (pad_lo == 0) {
      bc.face[0].velocity = {0.0, 0.0, wall_speed};
      bc.face[0].omega = wall_omega;
    }
    GranularOptions o;
    o.material = beads();
    o.swirl = true;
    o.rho_floor = 80.0;
    o.solver.pcg = true;
    o.solver.tol = 1e-12;
    beads_ = std::make_unique<GranularStepper>(store, bc, o);
    const View rho = store["rho"].view(), T = store["T"].view();
    for (int j = 0; j < grid.n[1]; ++j)
      for (int i = 0; i < grid.n[0]; ++i) {
        rho(i, j) = 1000.0;
        T(i, j) = 1e-4;
      }
    if (pad_lo + pad_hi > 0 || disk) {
      std::vector<unsigned char> solid(grid.cells(), 0);
      std::vector<double> omega(grid.cells(), 0.0);
      const double Omega = wall_speed / 0.1;  // the shaft's surface r = 0.1 m moves at wall_speed
      for (int j = 0; j < grid.n[1]; ++j)
        for (int i = 0; i < grid.n[0]; ++i) {
          const std::size_t q = grid.cell_index(i, j, 0);
          const bool shaft = i < pad_lo, outer = i >= grid.n[0] - pad_hi;
          const bool on_disk = disk && j < 2 && i < pad_lo + 8;  // a disk on the shaft, 2 rows thick
          solid[q] = shaft || outer || on_disk;
          omega[q] = (shaft || on_disk) ? Omega : 0.0;
        }
      beads_->set_solid(solid, omega);
    }
    beads_->prepare();
  }
  double mass() const {
    const ConstView rho = store["rho"].view();
    double m = 0;
    for (int j = 0; j < grid.n[1]; ++j)
      for (int i = 0; i < grid.n[0]; ++i) m += rho(i, j) * grid.cell_volume(i, j, 0);
    return m;
  }
  void run(int steps, double dt) {
    for (int n = 0; n < steps; ++n) {
      beads_->step(dt);
      REQUIRE(beads_->candidate_problem().empty());
      REQUIRE(beads_->last_stats().converged);
      beads_->commit();
    }
  }
};

}  // namespace

TEST_CASE("granular.spinning_solid_shears_the_beads_as_a_turning_wall_does") {
  // The same annulus twice: once between the domain's walls (x_lo turning at 1 m/s), once inside
  // a wider domain whose inner 4 columns are a solid shaft spinning at Omega = 10 rad/s (surface
  // speed 1 m/s at r = 0.1 m) and whose outer 2 are a solid ring at rest.
  Annulus wall(0, 0, 1.0, false), solid(4, 2, 1.0, false);
  const double m_wall = wall.mass(), m_solid = solid.mass();
  CHECK(m_solid == test::near(m_wall).epsilon(1e-14));  // the solid cells were emptied
  wall.run(300, 5e-5);
  solid.run(300, 5e-5);
  const ConstView ww = wall.store["w"].view(), ws = solid.store["w"].view();
  const ConstView rw = wall.store["rho"].view(), rs = solid.store["rho"].view();
  double worst_w = 0, worst_rho = 0, solid_rho = 0;
  for (int j = 0; j < 8; ++j) {
    for (int i = 0; i < 16; ++i) {
      worst_w = std::max(worst_w, std::fabs(ws(i + 4, j) - ww(i, j)));
      worst_rho = std::max(worst_rho, std::fabs(rs(i + 4, j) - rw(i, j)) / 1000.0);
    }
    for (int i : {0, 1, 2, 3, 20, 21}) solid_rho = std::max(solid_rho, std::fabs(rs(i, j)));
  }
  MESSAGE("solid shaft against a turning wall: max |w difference| " << worst_w << " m/s, max |rho difference| / rho0 "
                                                                     << worst_rho << "; swirl beside the shaft " << ws(4, 0));
  CHECK(ws(4, 0) > 0.3);  // the beads beside the shaft are dragged along
  // The same discrete equations (a solid beside a cell is its ghost; its faces couple as the
  // wall's): equal to the solves' tolerance, measured 4e-11 in both.
  CHECK(worst_w < 1e-8);
  CHECK(worst_rho < 1e-8);
  CHECK(solid_rho == 0.0);  // no grain enters a solid
  CHECK(solid.mass() == test::near(m_solid).epsilon(1e-13));
}

TEST_CASE("granular.disk_on_a_spinning_shaft_holds_no_grains_and_conserves_mass") {
  // A disk two rows thick on the shaft (periodic in z: a stack of disks): its z faces drive the
  // beads too, grains flow around it, none into it.
  Annulus mill(4, 2, 1.0, true);
  const double m0 = mill.mass();
  mill.run(300, 5e-5);
  const ConstView rho = mill.store["rho"].view(), w = mill.store["w"].view(), open = mill.store["open"].view();
  double in_solid = 0;
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < mill.grid.n[0]; ++i)
      if (open(i, j) < 0.5) in_solid = std::max(in_solid, std::fabs(rho(i, j)));
  CHECK(in_solid == 0.0);
  CHECK(mill.mass() == test::near(m0).epsilon(1e-13));
  // Above the disk's face (row 2) the beads turn faster than at mid-gap between disks (row 5).
  MESSAGE("swirl above the disk " << w(8, 2) << " m/s, between disks " << w(8, 5) << " m/s");
  CHECK(w(8, 2) > w(8, 5));
  CHECK(w(8, 2) > 0.05);
}

TEST_CASE("granular.turning_solids_torque_is_the_angular_momentum_the_predictor_gives_the_beads") {
  // The mill books the beads' shaft work and torques as their predictor applied them
  // (GranularStepStats::turning_work, turning_torque, resting_torque): the force of each solid's
  // or wall's face, the wall's traction tau_rtheta with the predicted swirl w*. For a uniform
  // viscosity the split swirl operator conserves r w with that traction as its flux
  // (tests/test_kernels.cpp), so over one predictor step sum rho (w* - w^n) r V / dt is the
  // torques' sum to the solve's tolerance. The shaft (4 columns) and a disk on it turn; at rest
  // either a solid ring (two columns) or the domain's no-slip wall x_hi; z is periodic (the disk's
  // lower face meets the top row across the seam). Last, no solids: the domain's wall x_lo turns
  // at the shaft's surface speed, and then (wall_swirl) with that speed as the face's omega r. The
  // beads start uniform (rho, T: a uniform eta), at rest
  // in-plane, with a swirl falling from the shaft to the housing, so that both kinds of wall carry
  // torque. A torque of the Laplacian flux alone (no mu w_wall / r_f), of w^n or at the cells'
  // radii fails the sum.
  struct Case {
    int shaft, ring;
    bool disk;
    double wall_speed, wall_omega;  // x_lo's, where there is no shaft
  };
  GranularStepStats shaft_alone{};  // the case {4, 2, false}: a solid shaft, no disk
  for (const Case c : {Case{4, 2, true, 1.0, 0.0}, Case{4, 0, true, 1.0, 0.0}, Case{4, 2, false, 1.0, 0.0},
                       Case{0, 0, false, 1.0, 0.0}, Case{0, 0, false, 0.0, 10.0}}) {
    CAPTURE(c.shaft);
    CAPTURE(c.ring);
    CAPTURE(c.disk);
    CAPTURE(c.wall_omega);
    Annulus mill(c.shaft, c.ring, c.wall_speed, c.disk, c.wall_omega);
    const Grid& g = mill.grid;
    const View w = mill.store["w"].view();
    const ConstView rho = mill.store["rho"].view();
    const bool masks = mill.store.has("open");
    const ConstView open = masks ? mill.store["open"].view() : ConstView{};
    auto is_open = [&](int i, int j) { return !masks || open(i, j) > 0.5; };
    const double r_in = 0.1, r_out = g.hi[0] - c.ring * g.h[0];
    std::vector<double> before(std::size_t(g.cells()));
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        w(i, j) = is_open(i, j) ? 0.8 * (r_out - g.centre(0, i)) / (r_out - r_in) : 0.0;
        before[g.cell_index(i, j, 0)] = w(i, j);
      }
    const double dt = 5e-5;
    mill.beads_->predict_momentum(dt);
    const GranularStepStats& st = mill.beads_->last_stats();
    const ConstView ws = mill.store[mill.beads_->predicted()[2]].view();
    double dL = 0.0;
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i)
        if (is_open(i, j)) dL += rho(i, j) * (ws(i, j) - before[g.cell_index(i, j, 0)]) * g.centre(0, i) * g.cell_volume(i, j, 0);
    const double torques = st.turning_torque + st.resting_torque;
    MESSAGE("turning " << st.turning_torque << " N m, resting " << st.resting_torque << " N m; d(sum rho w r V)/dt "
                       << dL / dt << " N m; turning work " << st.turning_work << " J");
    CHECK(st.turning_torque > 0.0);  // the shaft spins the beads up ...
    CHECK(st.resting_torque < -0.01 * st.turning_torque);  // ... the housing holds them back
    CHECK(dL / dt == test::near(torques).epsilon(1e-8));
    // A solid shaft and a domain wall turning at its speed are the same discrete equations
    // (granular.spinning_solid_shears_the_beads_as_a_turning_wall_does): they book the same.
    if (c.shaft == 4 && c.ring == 2 && !c.disk) shaft_alone = st;
    if (c.shaft == 0) {
      CHECK(st.turning_work == test::near(shaft_alone.turning_work).epsilon(1e-9));
      CHECK(st.turning_torque == test::near(shaft_alone.turning_torque).epsilon(1e-9));
      CHECK(st.resting_torque == test::near(shaft_alone.resting_torque).epsilon(1e-9));
    }
  }
}
