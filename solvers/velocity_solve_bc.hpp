#pragma once
// The multigrid of an implicit viscous solve for one velocity component, with the boundary
// types and wall data the physical faces give it (shared by the incompressible and the granular
// phases):
//   periodic      periodic
//   no_slip       Dirichlet: the wall's velocity (0 for the normal component; the swirl's is
//                 velocity[2] + omega r, a spinning wall's)
//   free_slip     Dirichlet 0 for the normal component, Neumann for the tangential ones
//   inflow        Dirichlet: the inflow velocity with its profile
//   outflow, axis Neumann (zero gradient; an axis face has zero area)
// Faces marked in `cell_by_cell` are Neumann whatever their type: the caller couples their cells
// to the wall itself (the granular phase's Coulomb walls and its outlet's floor).

#include <array>
#include <memory>

#include "core/boundary.hpp"
#include "core/grid.hpp"
#include "solvers/multigrid.hpp"

namespace slurry {

// Component c of the velocity: c < grid.dim in the plane (or space), c >= dim the swirl.
std::unique_ptr<Multigrid> make_velocity_solver(const Grid& grid, const BoundarySet& bc, int c, const MultigridOptions& options,
                                                const std::array<bool, 6>& cell_by_cell = {});

}  // namespace slurry
