#pragma once
// The single-fluid incompressible scene ("ns"): solvers/ns_stepper.hpp on a Cartesian grid, with
// the Taylor-Green vortex as the verification initial state (exact decay exp(-2 nu t) on a
// periodic box of side 2 pi L0), or fluid at rest.

#include <memory>

#include "apps/model.hpp"
#include "core/scene.hpp"

namespace slurry {

Schema ns_schema();
std::unique_ptr<Model> make_ns(Scene& scene);

}  // namespace slurry
