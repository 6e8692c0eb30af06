#pragma once
// The dry granular scene ("granular", docs/granular.md): the Latz-Schmidt bead phase of
// solvers/granular_stepper.hpp alone, on 2-D, 3-D or axisymmetric grids (with swirl). Beads
// fill a box at t = 0 (rest, or a linear shear between the y walls); the scene reports what its
// set-up allows it to check: homogeneous cooling against the exact T(t), the friction and
// temperature of steady simple shear against the derived ones, mass conservation, the bounds
// of rho and T, the discharge through an outlet (the silo), and writes granular.csv (a time
// series), profile_y.csv (rho, P, T, u, v over y, averaged over x) and profile_x.csv (over x) at
// the end. (Not profile.csv: that is --profile's timing table, which the y profile overwrote.)

#include <memory>

#include "apps/model.hpp"
#include "core/scene.hpp"

namespace slurry {

Schema granular_schema();
std::unique_ptr<Model> make_granular(Scene& scene);

}  // namespace slurry
