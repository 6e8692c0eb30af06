#pragma once
// The chute scene ("chute", docs/chute.md): the subaqueous granular bed on an inclined plane of
// Papalexandris et al. (seed 001), solvers/chute_stepper.hpp on a 2-D grid, x streamwise and y
// bed-normal. A bed of phi_s = phi_bed below y = h (1 + A sin(2 pi x / lambda)), water above, all at
// rest; gravity at the plane's angle. Writes diagnostics.csv (a time series in the paper's units:
// t in t_ref = sqrt(h/g), velocities in u_ref = sqrt(g h), pressures in p_ref = 1e5 Pa) and
// profiles.csv (the streamwise means over x3 at the paper's times), and reports mass
// conservation and the bounds of phi_s.

#include <memory>

#include "apps/model.hpp"
#include "core/scene.hpp"

namespace slurry {

Schema chute_schema();
std::unique_ptr<Model> make_chute(Scene& scene);

}  // namespace slurry
