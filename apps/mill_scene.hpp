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

}  // namespace slurry
