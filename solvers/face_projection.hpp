#pragma once
// Exact (MAC) projection of face velocities: the first piece of the projection method of
// DESIGN §3, on which the incompressible solvers build.
//
// Given face velocities U* (U_d(i, j, k) on the low face of cell (i, j, k), as in
// kernels/advection_kernels.hpp) and a face coefficient beta = 1/rho, find phi with
//   sum_f C_f (phi_c - phi_nb) = -D_c,   D_c = sum_f A_f U*_f (outward),   C_f = A_f beta_f / h,
// (the multigrid's operator with a = 0, b = beta) and correct U_f = U*_f - beta_f (dphi/dn)_f.
// The corrected face velocities are divergence-free to the solver's tolerance: sum_f A_f U_f is
// the solver's residual. phi is dt times the pressure when U* is a predicted velocity.
//
// Boundaries follow the velocity's boundary types: walls and inflows (no_slip, free_slip, axis,
// inflow, dirichlet, neumann) prescribe the normal velocity, so phi is Neumann there and those
// boundary faces are not corrected; outflow is phi = 0 (Dirichlet); periodic is periodic. A closed
// domain makes the problem singular: the net boundary inflow must vanish, and an incompatible part
// is removed and reported by the solver (SolveStats::incompatibility).

#include <array>
#include <memory>
#include <vector>

#include "core/boundary.hpp"
#include "core/field.hpp"
#include "core/grid.hpp"
#include "solvers/multigrid.hpp"

namespace slurry {

PoissonBc pressure_bc(const BoundarySet& velocity_bc, int dim);

class FaceProjection {
 public:
  FaceProjection(const Grid& grid, const BoundarySet& velocity_bc, MultigridOptions options = {});
  // beta = 1/rho on faces [m^3/kg]; an empty bz in 2-D; mask as for the multigrid.
  void set_coefficient(ConstView beta_x, ConstView beta_y, ConstView beta_z, ConstView mask = {});
  // Projects (ux, uy, uz) in place; phi is the initial guess in and the potential out. With a
  // source S (cell field, times source_scale) the result has sum_f A_f U_f = V S instead of 0.
  // With boundary_scale != 0, phi on each Dirichlet (outflow) face is boundary_scale times the
  // values set_boundary_potential gave it, not 0 (a pressure outlet into a medium of its own
  // hydrostatic pressure when phi is a pressure).
  SolveStats project(View ux, View uy, View uz, View phi, ConstView source = {}, double source_scale = 1.0,
                     double boundary_scale = 0.0);
  // The potential on the Dirichlet face `face` (Face order), one value per face of it, in the
  // order Grid::across gives. Empty: 0 there.
  void set_boundary_potential(int face, std::vector<double> values);
  // Closes faces of the Dirichlet face `face` (one flag per face, in the order Grid::across
  // gives; nonzero: closed): from the next set_coefficient on, the operator has no conductance
  // across them and project() leaves their velocity as given (the caller's 0: a wall). A one-way
  // outlet (NsOptions::one_way) closes where the flow would enter. Empty: every face open.
  void set_closed_faces(int face, std::vector<unsigned char> closed);
  // An absolute floor on the residual of later projections (Multigrid::set_absolute_tolerance).
  void set_absolute_tolerance(double abs_tol) { mg_->set_absolute_tolerance(abs_tol); }
  // max over cells of |sum_f A_f U_f| / V [1/s]: the discrete divergence.
  double max_divergence(ConstView ux, ConstView uy, ConstView uz) const;

  // Every solve this projection made: how many did not converge (after any fallback), and how
  // often stationary V-cycles failed and MG-PCG took over (from then on, for good).
  struct Counts {
    long solves = 0, unconverged = 0, fallbacks = 0;
  };
  const Counts& counts() const { return counts_; }

 private:
  Grid grid_;
  PoissonBc pbc_;
  std::unique_ptr<Multigrid> mg_;
  FieldStore work_;  // "zero" (a), "rhs", "mask", "bx", "by", "bz" (beta in the solver's layout)
  Counts counts_;
  std::array<std::vector<double>, 6> boundary_phi_;
  std::array<std::vector<unsigned char>, 6> closed_;
  void check_outflow_layer(int face, std::size_t size, const char* what, const char* size_error) const;
};

}  // namespace slurry
