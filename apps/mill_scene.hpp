#pragma once
// The bead mill ("mill", docs/mill.md): a vertical rotating-disk mill, axisymmetric with swirl.
// The chamber is the grid's box (r from the axis to its radius, z from the floor to its height);
// a shaft and disks on it, solid cells, turn at the scene's speed (ramped up from rest); ZrO2
// beads (the Latz-Schmidt phase, prefix b_) start settled at rest, computed from the discrete
// hydrostatic balance of their pressure; the TiO2 suspension fills the chamber to its level with
// air above it (prefix f_: two fluids, alpha); the two momentum phases exchange Gidaspow drag
// (solvers/mill_stepper.hpp, prefix m_). The chamber is closed: its wall, floor and lid at rest.
// Writes mill.csv: shaft torque and power from both phases' wall stresses on the rotor, each
// phase's kinetic energy, the beads' potential and thermal energy, the three dissipation rates
// (viscous 2 mu kappa:kappa of the fluid, granular 3/2 rho eps T, drag), the shaft's work and the
// energy balance's residual, masses of beads, suspension and air.

#include <memory>

#include "apps/model.hpp"
#include "core/scene.hpp"

namespace slurry {

Schema mill_schema();
std::unique_ptr<Model> make_mill(Scene& scene);

// Whether the one-sided buoyancy (mill.buoyancy: the beads feel -phi_b grad p, the fluid no
// reaction) has run away: its work on the beads [J] above a hundredth of the shaft's work [J]
// plus a thousandth of the energy scale [J] (the start's total energy). Normally it is -0.02 to
// -0.06 % of the shaft's work (twenty times below the bound, and of the other sign). Until the
// screen's fix of 2026-12-24 the fed mill at 3000 rpm on 25 x 100 ran away: the beads pushed by
// the fluid's pressure dragged the fluid, whose pressure then pushed them harder, and in 0.5 ms it
// did 1300 J (docs/mill.md).
inline bool buoyancy_runs_away(double buoyancy_work, double shaft_work, double energy_scale) {
  return buoyancy_work > 0.01 * (shaft_work > 0 ? shaft_work : -shaft_work) + 1e-3 * (energy_scale > 0 ? energy_scale : -energy_scale);
}

// Whether the energy books have made energy from nothing. `made` [J] is the phases' energy
// (kinetic, potential, thermal) gained since the start, plus what was dissipated and carried out,
// less what the shaft, the buoyancy, the displaced volume and the temperature floor put in; a sound
// run loses energy to its schemes, so made falls. It is a numerical instability when made rises
// above the lowest it has been (`made_min`, at most 0) by more than 0.01 (|W| + K), W the shaft's
// work [J] and K the mill's kinetic energy scale [J] (1/2 M (Omega r_disk)^2 of the chamber's
// contents, at rest 1/2 M g H). Measured from the running minimum, a burst late in a run counts
// in full, not against the schemes' losses before it. At their worst moment the sweep's runs had
// risen below 1e-6 of (|W| + K), the fed mill at h = 1 mm 2.4e-3 (a small event at t = 0.027 s
// that died out), the damped closed chamber at 0.5 mm 7e-4. On 2026-12-25 the closed chamber at
// h = 0.5 mm had made 74 J from 0.8 J of shaft work within 0.6 ms of its ramp (the dilute beads
// over the bed heating themselves, docs/mill.md), the damped fed mill there 7 J by t = 0.034 s;
// both went on silently. A made that is not a number is an instability too.
inline double books_bound(double shaft_work, double kinetic_scale) {
  return 0.01 * ((shaft_work > 0 ? shaft_work : -shaft_work) + (kinetic_scale > 0 ? kinetic_scale : -kinetic_scale));
}
inline bool books_make_energy(double made, double made_min, double shaft_work, double kinetic_scale) {
  const double low = made_min < 0 ? made_min : 0.0;
  return !(made - low <= books_bound(shaft_work, kinetic_scale));
}

}  // namespace slurry
