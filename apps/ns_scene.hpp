#pragma once
// The incompressible scene ("ns", docs/ns.md): solvers/ns_stepper.hpp for one fluid or two
// (suspension/air), Cartesian or axisymmetric with swirl. Starts from the Taylor-Green vortex or
// from rest (with a box of suspension for two fluids); reports what the set-up allows it to check:
// the Taylor-Green error, the deviation from Ghia et al. on the unit cavity at Re 100 or 1000,
// the error against circular Couette flow, the liquid volume and alpha's bounds; writes
// centreline profiles and the surge front (front.csv) where asked or where they apply.

#include <memory>

#include "apps/model.hpp"
#include "core/scene.hpp"

namespace slurry {

Schema ns_schema();
std::unique_ptr<Model> make_ns(Scene& scene);

}  // namespace slurry
