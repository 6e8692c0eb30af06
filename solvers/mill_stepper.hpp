#pragma once
// The mill's two momentum phases coupled by drag (seed 000 §2.2, DESIGN §5, docs/mill.md):
// beads (GranularStepper, bulk density rho_b, velocity v) and the fluid (NsStepper: suspension
// and air, density rho_f, velocity u),
//    beads:  rho_b dv/dt = ... + beta (u - v),      fluid:  rho_f du/dt = ... + beta (v - u),
// with beta from kernels/bead_drag.hpp at the bead fraction phi_b = rho_b / rho_bead, held at its
// start-of-step value over the step.
//
// One step from t^n (implicit drag, the default):
//  1. beta per cell from the state; the factor gamma_f on the fluid's projection coefficient.
//  2. The beads' momentum predictor (their pressure, viscosity, gravity, advection): v*.
//  3. The fluid's step. After each of its Heun predictors u' the drag pair is solved exactly
//     with each phase's other forces held constant over the step (drag::exchange_forced, a_s =
//     (v* - v^n) / dt, a_f = (u' - u^n) / dt), so that a force balanced by drag gives the drag
//     law's slip at any beta dt / rho; the projection that follows moves the fluid by gamma_f of
//     its pressure force (drag::fluid_force_response: the beads locked to the fluid take the
//     rest), and the beads take their share gamma_s of it after the final projection.
//  4. The fluid's in-plane cell velocities become the means of their final faces (see
//     cells_from_faces below), and the beads take their faces, pressure correction, mass and
//     temperature (GranularStepper::finish).
// With `implicit = false` the drag is an explicit force from the state's slip (both phases), and
// no factor: the classical scheme, stable only while beta dt (1/rho_b + 1/rho_f) < 2, kept to show
// where it fails.
//
// Fields (prefix "m_" by default): beta [kg/(m^3 s)], the drag's dissipation rate
// drag_power = beta |u - v|^2 [W/m^3] of the state, T_damping [1/s] (only with
// fluctuation_damping: 2 beta / rho_b), and work fields. No state of its own: a
// checkpoint of both phases restarts it.

#include <string>
#include <vector>

#include "core/boundary.hpp"
#include "core/field.hpp"
#include "kernels/bead_drag.hpp"
#include "solvers/granular_stepper.hpp"
#include "solvers/ns_stepper.hpp"

namespace slurry {

struct MillCouplingOptions {
  std::string prefix = "m_";
  bead_drag::Law law = bead_drag::Law::gidaspow;
  double bead_density = 6000.0;     // rho_bead [kg/m^3]: phi_b = rho_b / rho_bead
  double bead_diameter = 0.8e-3;    // d [m]
  bool implicit = true;
  // The fluid's in-plane cell velocities after each step: the mean of the two faces of its final
  // projection (true), or the approximate projection's own (false). The drag pair works cell by
  // cell, and where beta jumps from cell to cell (a bed's edge) it feeds the collocated
  // checkerboard the approximate projection cannot see: a settling column's liquid reached 2-9 %
  // of the beads' speed and the liquid in a fixed bed flowed at 1.37 U (tests/test_mill.cpp).
  bool cells_from_faces = true;
  // The liquid's damping of the beads' fluctuations, -3 beta Theta in the fluctuation energy of
  // Gidaspow's kinetic theory of suspensions (ch. 9), i.e. a sink -2 beta T in d(rho T)/dt: not in
  // the seed's equations (off by default). Without it dilute beads sheared at a disk's rim heat
  // without bound (T ~ gamma^2 / rho^3): docs/mill.md.
  bool fluctuation_damping = false;
  // The buoyancy of a volume-averaged two-fluid model, -phi_b grad p on the beads (p the fluid's
  // pressure of the step's start, on each face), i.e. the acceleration -grad p / rho_bead
  // wherever there are beads: a bed in a liquid at rest then weighs (rho_bead - rho_f) phi_b g.
  // Not in the seed's equations (off by default). The fluid feels no reaction (its equation is
  // the seed's, not volume-averaged): the energy balance books the work as a source.
  bool buoyancy = false;
  // The fluid volume the beads displace, in the fluid's continuity: the mixture's volume flux
  // phi_f u + phi_b v = u + phi_b (v - u) is divergence-free, so the fluid's velocity has the
  // divergence S = -div(phi_b (v - u)) (the field "displacement" [1/s], the fluid's projection
  // source): where beads settle the liquid they displace rises. Faces: each phase's velocity of
  // the state (the beads' U, the fluid's U_adv) with the upwind bead fraction, the beads' flux as
  // their next predictor carries it (lagged by that one step, the fluid's volume differs from the
  // beads' by a telescoping sum: bounded, not growing). Nothing slips through a wall or the feed
  // (clean suspension); an outflow face (the screen) passes the fluid and holds the beads,
  // phi_b (0 - U) with the inside cell's fraction whichever way the fluid crosses, so the fluid
  // leaves at about 1 / (1 - phi_b) of what it is fed. (Slip counted only where the fluid leaves
  // rectified the screen's breathing into a source there, and the energy books over-counted by
  // 2.3 points; no slip at the screen at all blew up there: docs/mill.md.) Not in the seed's
  // equations (off by default); the fluid's momentum stays the seed's (no phi_f), and the
  // pressure's work on the displaced volume is booked as a source (last_displacement_work).
  bool displaced_volume = false;
};

class MillStepper {
 public:
  // The phases must share the store and the grid, and hold the same solid cells. Registers the
  // fluid's stage hook and projection factor: construct before fluid.project_initial().
  MillStepper(FieldStore& store, const BoundarySet& fluid_bc, NsStepper& fluid, GranularStepper& beads, MillCouplingOptions options);
  ~MillStepper();
  MillStepper(const MillStepper&) = delete;
  MillStepper& operator=(const MillStepper&) = delete;

  std::string field(const std::string& base) const { return opt_.prefix + base; }
  const MillCouplingOptions& options() const { return opt_; }
  // The smaller of the phases' steps for cfl; `limit` names the binding one.
  double stable_dt(double cfl, std::string& limit) const;
  // Both phases into their candidates; commit() makes them current.
  SolveStats step(double dt);
  void commit();
  // "" when the candidate is sound, else what is wrong (the beads' problem, or an explicit drag
  // beyond its bound beta dt (1/rho_b + 1/rho_f) < 2, which would amplify the slip).
  const std::string& candidate_problem() const;
  // beta and drag_power of the current state (for output; step() computes beta itself).
  void update_fields();
  // The energy the drag dissipated over the last step [J] (its exact path, drag::dissipated;
  // explicit: beta |u - v|^2 dt of the state).
  double last_drag_dissipation() const { return dissipated_; }
  // The kinetic energy the last step's cells_from_faces changed [J]: sum of 1/2 rho_f (u_new^2 -
  // u_old^2) V over the fluid's in-plane components. A replacement with no physical counterpart
  // (no force does this work), so all of it is the scheme's (0 with cells_from_faces off).
  double last_cells_from_faces_energy() const { return cells_from_faces_energy_; }
  // With buoyancy: the face fields of its acceleration [m/s^2] per direction (else empty).
  const std::vector<std::string>& buoyancy_fields() const { return buoyancy_; }
  // With displaced_volume: the pressure's (and gravity's) work on the displaced volume over the
  // last step [J] (see displacement_work below); else 0.
  double last_displacement_work() const { return displacement_work_; }
  // With displaced_volume: the liquid volume the last step's VOF gained from the divergence of
  // the fluid's faces [m^3] (0 where S vanishes, over the chamber when beads stay in the liquid;
  // the screen's cells hold beads, so the fed mill's differs); else 0.
  double last_displaced_liquid() const { return displaced_liquid_; }
  // The density of the fluid [kg/m^3] and its viscosity [Pa s] in a cell.
  double fluid_density(int i, int j, int k) const;

 private:
  // The fluid's mask of open cells (1 open, 0 solid), or an empty view without solids.
  ConstView open_cells() const;
  void drag_coefficients(double dt);
  void buoyancy();
  void displacement();
  double displacement_work(double dt) const;
  double displaced_liquid(double dt) const;
  void exchange(const std::vector<std::string>& predicted, double dt, bool last);
  void share_projection();
  void cells_from_faces();

  FieldStore& s_;
  BoundarySet bc_;
  NsStepper& fluid_;
  GranularStepper& beads_;
  MillCouplingOptions opt_;
  int nc_ = 2;
  std::vector<std::string> vpred_, upre_, factor_, buoyancy_;
  double dissipated_ = 0.0;
  double displacement_work_ = 0.0;
  double displaced_liquid_ = 0.0;
  double cells_from_faces_energy_ = 0.0;
  double explicit_bound_ = 0.0;  // max over cells of beta dt (1/rho_b + 1/rho_f) of the last step
  int bound_cell_[3] = {0, 0, 0};
  mutable std::string problem_;
};

}  // namespace slurry
