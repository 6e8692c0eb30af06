#pragma once
// Incompressible Navier-Stokes by projection (DESIGN §3): one fluid, or two (a volume fraction
// alpha of suspension in air), on Cartesian 2-D/3-D grids and on axisymmetric (r, z) grids with
// an optional swirl velocity u_theta.
//
//   rho (du/dt + U.grad u) = -grad p + div(mu (grad u + grad u^T)) + rho g      (+ hoop terms)
//   rho = alpha rho_sus + (1 - alpha) rho_air,   mu = alpha mu_sus + (1 - alpha) mu_air
//
// One step from t^n to t^n + dt (docs/ns.md):
//  1. U: face velocities of u^n, exactly divergence-free (each step's last projection leaves
//     them); with two fluids alpha is advanced by them (solvers/vof_advection.hpp) and rho, mu
//     are taken at t^{n+1/2} from the mean of alpha^n and alpha^{n+1}.
//  2. Two stages, predictor and corrector, share the explicit part E (advection by U, gravity,
//     the lagged pressure acceleration -Gp^n/rho, hoop terms u_theta^2/r and -u_r u_theta/r, the
//     explicit viscous remainder) as Heun's method does, and treat
//     L(u) = div(mu grad u_d) - kappa mu u_d / r^2 with weight theta (kernels/viscous_kernels.hpp):
//        rho (u' - u^n) / dt - theta L(u') = rho E_stage + (1 - theta) L(u^n)
//     theta = 0 explicit, 1 backward Euler, 1/2 Crank-Nicolson: one Helmholtz solve per
//     component through the multigrid (a = rho / (theta dt) + kappa mu / r^2, b = mu).
//     E_stage is E(u^n) in the predictor and the mean of E(u^n) and E(u*) in the corrector; the
//     result is second order in time for explicit and Crank-Nicolson viscosity. (Or one
//     Bell-Colella-Glaz stage: solvers/ns_bcg.cpp.)
//  3. W = u' / dt is projected approximately (Almgren, Bell & Szymczak 1996): its face average
//     is projected exactly with beta = 1/rho on faces, each cell takes the mean correction of its
//     faces, and the corrector adds the increment to the lagged pressure acceleration. Projecting
//     only the increment (u' - u^n) / dt let the cell divergence grow without bound at walls;
//     projecting u without the lagged pressure was first order in time (0.99). Gravity enters W,
//     so a fluid at rest has W = g on every face, which the face projection balances exactly
//     (rho_f g / rho_f): the pool stays at rest across any density jump. At a wall the face's
//     pre-projection value is the adjacent cell's tendency (the normal momentum balance), so wall
//     cells see the same correction as inner cells.
//
// Walls: no-slip (moving tangentially: the cavity lid), free-slip, axis; periodic; solid cells
// (a fluid mask) at rest in the r-z plane, optionally spinning (u_theta = omega r: the mill's
// disks). The swirl needs no pressure (axisymmetric: no theta gradient). Inflow/outflow are for
// later scenes and are refused here.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/boundary.hpp"
#include "core/field.hpp"
#include "kernels/advection_kernels.hpp"
#include "solvers/face_projection.hpp"
#include "solvers/vof_advection.hpp"

namespace slurry {

enum class ViscousScheme { explicit_euler, backward_euler, crank_nicolson };

struct NsOptions {
  double rho = 1.0;                                  // density (suspension with two fluids) [kg/m^3]
  double mu = 1e-3;                                  // dynamic viscosity [Pa s]
  bool two_fluid = false;                            // alpha of suspension in air
  double rho_air = 1.2, mu_air = 1.8e-5;             // [kg/m^3], [Pa s]
  std::array<double, 3> gravity{0, 0, 0};            // [m/s^2] (axisymmetric: (0, g_z))
  bool swirl = false;                                // axisymmetric: carry u_theta ("w")
  Reconstruction advection = Reconstruction::van_leer;
  // Bell-Colella-Glaz: one stage with time-centred edge states (slopes limited as `advection`
  // says, central = unlimited; transverse upwind terms; the forcing) and MAC-projected edge velocities at t^{n+1/2}, in place of the
  // two Heun stages (solvers/ns_bcg.cpp). Second order in time with Crank-Nicolson viscosity.
  bool bcg = false;
  ViscousScheme viscous = ViscousScheme::explicit_euler;
  VofOptions vof;
  MultigridOptions pressure;                         // the projections' solver
  MultigridOptions viscous_solver;                   // the implicit viscous solves
};

// Which limit set dt, for the log.
struct StableDt {
  double dt;
  const char* limit;   // "advective CFL", "explicit viscosity", "VOF sweep"
};

class NsStepper {
 public:
  // The store gets the velocity ("u", "v", and "w": z in 3-D, u_theta with swirl), and with
  // two fluids "alpha"; plus the stepper's work fields (only those its options need).
  NsStepper(FieldStore& store, const BoundarySet& bc, NsOptions options);
  ~NsStepper();

  // Solid cells: fluid(i, j, k) = 0 marks a solid; omega [rad/s] spins the solid about the axis
  // (axisymmetric swirl only). Call before project_initial().
  void set_solid(const std::vector<unsigned char>& solid_cells, double omega);

  // Largest stable dt for CFL number cfl and the explicit viscous limit, naming the binding one.
  StableDt stable_dt(double cfl) const;
  // Advances t -> t + dt into the candidate fields; commit() makes them current.
  SolveStats step(double dt);
  const std::vector<std::string>& state() const { return state_; }
  // The cell pressure gradient over rho, gp_x/y/z [m/s^2], lagged into the next step, and the
  // divergence-free face velocities U_adv_x/y/z of the state: with the state, what a checkpoint
  // must hold to restart bit for bit.
  const std::vector<std::string>& pressure_gradient() const { return gradient_; }
  const std::vector<std::string>& candidates() const { return next_; }
  void commit();
  // Makes the initial velocity discretely compatible (one approximate projection).
  SolveStats project_initial();

  // max over cells of |u^{n+1} - u^n| / dt of the last step [m/s^2]: the steady-state residual.
  double last_change_rate() const { return change_rate_; }
  // Worst viscous solve of the last step (converged, iterations, relres).
  const SolveStats& last_viscous_stats() const { return visc_stats_; }
  const NsOptions& options() const { return opt_; }
  // A run resumed after `steps` steps: the VOF sweeps continue in the order they would have.
  void set_step_count(long steps) {
    if (vof_) vof_->set_step_count(steps);
  }
  int components() const { return nc_; }

 private:
  struct Implicit;
  // The name of a face field: prefix + x, y or z.
  static std::string face_field(const char* prefix, int d) { return std::string(prefix) + (d == 0 ? "x" : d == 1 ? "y" : "z"); }
  void properties(const std::string& alpha_a, const std::string& alpha_b);
  void face_velocities(const std::vector<std::string>& cell, const char* prefix, bool pre_too,
                       const std::vector<std::string>* base = nullptr, double base_scale = 0.0);
  SolveStats approximate_projection(const std::vector<std::string>& cell, const std::vector<std::string>& base,
                                    double base_scale, bool keep_gradient);
  void explicit_part(const std::vector<std::string>& in, const std::vector<std::string>& out, bool advection = true);
  SolveStats step_heun(double dt);
  SolveStats step_bcg(double dt);
  void bcg_advection(double dt);
  void implicit_operator_at_old(const std::vector<std::string>& un);
  SolveStats stage(const std::vector<std::string>& out, bool corrector, double dt, bool last);
  void impose_solid(const std::vector<std::string>& fields);
  void faces_from_projection(const char* prefix, double dt);
  FieldRole role(int c) const;
  ConstView fluid() const;

  FieldStore& s_;
  BoundarySet bc_;
  NsOptions opt_;
  int nc_ = 2;
  double theta_ = 0.0;
  bool variable_ = false, has_solid_ = false;
  double omega_ = 0.0;
  std::vector<std::string> vel_, state_, gradient_, star_, next_, e1_, e2_, lold_;
  FaceProjection proj_;
  std::unique_ptr<VofAdvection> vof_;
  std::unique_ptr<Implicit> implicit_;
  double change_rate_ = 0.0;
  SolveStats visc_stats_;
  double last_setup_dt_ = -1.0;
};

}  // namespace slurry
