#pragma once
// Incompressible Navier-Stokes, single fluid of constant density and viscosity, on Cartesian
// grids: the first stepper of issue 4 (DESIGN §3), built from the pieces it names.
//
// Each SSP-RK2 stage (Shu & Osher) advances the cell-centred velocity u by the projected
// tendency: F = -div(U u) + nu lap u, where U are face velocities interpolated from u and made
// exactly divergence-free by the face projection (so advection is conservative and bounded by the
// TVD reconstruction); F is projected approximately (Almgren, Bell & Szymczak 1996): its face
// average is projected exactly and each cell takes the average of the corrections of its two
// faces in each direction. The cell velocity is divergence-free to O(h^2), the face velocities
// used for transport exactly; phi is the pressure over the density.
//
// Not yet here (issue 4): variable density and viscosity, implicit viscosity through the
// multigrid, gravity, the axisymmetric swirl terms, two fluids, masks, adaptive dt.

#include <string>
#include <vector>

#include "core/boundary.hpp"
#include "core/field.hpp"
#include "kernels/advection_kernels.hpp"
#include "solvers/face_projection.hpp"

namespace slurry {

struct NsOptions {
  double nu = 1e-3;                                 // kinematic viscosity [m^2/s]
  Reconstruction advection = Reconstruction::van_leer;
  MultigridOptions pressure;                        // the projection's solver
};

class NsStepper {
 public:
  // The store must hold the cell velocity components "u", "v" (and "w" in 3-D); the stepper adds
  // its work fields. Periodic and no-slip/free-slip boundaries.
  NsStepper(FieldStore& store, const BoundarySet& bc, NsOptions options);
  // Largest stable dt for CFL number cfl (advection) and the explicit viscous limit.
  double stable_dt(double cfl) const;
  // Advances the velocity from t to t + dt into the candidate fields (candidates()); commit()
  // makes them current, so a caller that finds them broken keeps the last good state.
  SolveStats step(double dt);
  const std::vector<std::string>& velocity() const { return vel_; }
  const std::vector<std::string>& candidates() const { return next_; }
  void commit();
  // Makes the initial velocity discretely compatible (one approximate projection).
  SolveStats project_initial();

 private:
  void face_velocities(const std::vector<std::string>& cell, const char* prefix);
  SolveStats approximate_projection(const std::vector<std::string>& cell);
  SolveStats stage(const std::vector<std::string>& in, const std::vector<std::string>& out, double dt, double w_old);

  FieldStore& s_;
  BoundarySet bc_;
  NsOptions opt_;
  std::vector<std::string> vel_, stage_, next_;
  FaceProjection proj_;
};

}  // namespace slurry
