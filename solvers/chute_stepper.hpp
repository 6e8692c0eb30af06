#pragma once
// The two-velocity, two-pressure mixture of the chute (Papalexandris et al., seed 001 eqs. (1)-(6);
// DESIGN §4; docs/chute.md): grains (volume fraction phi_s, velocity u_s, divergence-free) and the
// fluid that saturates them (phi_f = 1 - phi_s, velocity u_f), on a 2-D Cartesian grid with x the
// streamwise direction x1 and y the bed-normal x3, periodic in x, walls in y.
//
//   (1) div u_s = 0                                       (5) d phi_s / dt_s = 0
//   (2) rho_s phi_s du_s/dt_s + grad(phi_s p_s) = div(mu_s phi_s S_s) - div(Gamma_s grad phi_s (x) grad phi_s)
//                                                + p_f grad phi_s + delta (u_f - u_s) + rho_s phi_s g
//   (3) div((u_s - u_f) phi_f) = 0
//   (4) rho_f phi_f du_f/dt_f + grad(phi_f p_f) = div(mu_f phi_f S_f) - p_f grad phi_s - delta (u_f - u_s)
//                                                + rho_f phi_f g
//
// S is the strain-rate tensor of a Newtonian stress, grad u + grad u^T - 2/3 div u I (so that in
// simple shear the stress is mu gamma-dot, Boyer et al.'s definition behind (11)-(14); for the
// divergence-free grains the trace part vanishes). With (6), grad(phi_f p_f) + p_f grad phi_s =
// phi_f grad p_f, and the grains' pressure terms are written with the contact pressure
// Pi = phi_s (p_s - p_f):  grad(phi_s p_s) - p_f grad phi_s = grad Pi + phi_s grad p_f (an identity,
// also of the discrete product rule with face means): the grains feel the fluid's pressure gradient
// (buoyancy) and their own contact pressure, and no absolute pressure level enters.
//
// Staggered (MAC) grid: phi_s, p_f, Pi at cell centres; each phase's x velocity on x faces and
// y velocity on y faces, so both projections are exact and a bed at rest balances gravity face by
// face. One step from t^n to t^n + dt:
//  1. phi_s is advanced by the divergence-free face velocities of u_s^n: conservative finite
//     volumes with a limited (minmod by default) reconstruction and SSP-RK2, so the grains' mass is
//     conserved to round-off and phi_s stays in [0, max phi_s^n] for CFL <= 1/2 (unlimited
//     "central" is offered to show why the limiter is there). The fluid's mass is (1 - phi_s) V.
//     Everything below uses phi_s^{n+1}. Optionally step ii) of the paper (regularise).
//  2. Each phase's explicit acceleration on its faces: advection by its own face velocities (a
//     limited upwind flux on the staggered control volumes), gravity, -phi grad p_f^n, (grains)
//     -grad Pi^n, the configuration stress and the cross derivatives of their viscous stress, (fluid)
//     its whole viscous stress (mu_f / rho_f = 1e-6 m^2/s: the explicit limit is seconds).
//  3. Force-balance pressures: the grains' acceleration is projected (coefficient 1 / (rho_s phi^))
//     so that it is divergence-free, the increment going to Pi; then the fluid's, so that
//     div(phi_f a_f) = div(phi_f a_s) (coefficient phi_f / rho_f), the increment to p_f. A bed at
//     rest then meets its statics in one step (hydrostatic p_f, Pi carrying the buoyant weight:
//     tests chute.flat_bed_normal_balance, to 1e-12). Lagged pressures corrected only by the last
//     projections were not enough: the implicit viscous solve damps the divergent part of the
//     predicted velocity before that projection sees it, so each step recovered only a fraction
//     1 / (1 + dt lambda) of Pi's error (17 % of the bed's buoyant weight still missing after ten
//     steps), and the drag handed part of either phase's imbalance to the other.
//  4. Predictors: the fluid by forward Euler; the grains' viscous stress backward-Euler implicit,
//     the normal part d_i(2 mu phi d_i u_i) and the shear part d_j(mu phi d_j u_i) of each
//     component in one multigrid solve per component (the cross derivatives d_j(mu phi d_i u_j)
//     stay explicit: for constant mu the splitting is stable at any dt, the amplification of the
//     explicit part being at most 1/3). viscosity = "explicit" takes it all explicitly, which needs
//     dt < rho_s h^2 / (8 mu_s) and is there to show the failure.
//  5. Drag: each face's pair (u_s, u_f) relaxes over dt by the exact solution of the 2x2 system
//     (kernels/drag_exchange.hpp, delta frozen at the predicted slip): stable for any delta dt /
//     (rho phi), momentum-conserving. drag = "explicit" adds delta (u_f - u_s) to step 2 instead
//     (stable only for delta dt (1/m_s + 1/m_f) < 2).
//  6. Projections: the grains' face velocities onto div u_s = 0, then the fluid's flux phi_f u_f
//     onto div(phi_f u_f) = div(phi_f u_s^{n+1}), eq. (3) discretely at t^{n+1}; the increments
//     go to Pi and p_f.
// Viscosities at cell corners are harmonic means of the four cells (stress continuity across
// the bed's top; kernels/chute_kernels.hpp says why not arithmetic).
//
// Where there are no grains (phi_s -> 0) their momentum equation degenerates; the granular
// coefficients use phi^ = max(phi_s, phi_min) (inertia, weight, buoyancy, drag, the projection's
// 1 / (rho_s phi)): the grains' velocity there is that of a dilute suspension of phi_min, dragged
// by the fluid and settling. Their viscosity mu_s(phi_s) phi_s is not floored (it would give the
// clear water 0.73 mu_f more at phi_min = 1e-3). The transported phi_s itself is never floored.
// (tests: chute.phi_floor_does_not_matter.) The grains' buoyancy -phi^ grad p_f uses p_f^n while
// the fluid's force balance finds p_f of this step: a lag of one step.
//
// A step writes candidates only (every state field's "__next"); commit() swaps them in.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/field.hpp"
#include "kernels/advection_kernels.hpp"
#include "kernels/chute_laws.hpp"
#include "solvers/multigrid.hpp"

namespace slurry {

enum class ChuteViscosity { implicit, explicit_euler };
enum class ChuteDrag { implicit, explicit_euler };

struct ChuteOptions {
  chute::Mixture mixture;
  std::array<double, 2> gravity{0.0, -9.81};  // (g_x1, g_x3) [m/s^2]: g (sin a, -cos a) on the incline
  bool wall_lo_no_slip = true;                // y_lo: no-slip (else free-slip)
  bool wall_hi_no_slip = false;               // y_hi: free-slip (else no-slip)
  double phi_min = 1e-3;                      // floor of phi_s in the granular coefficients [1]
  double phi_max = 0.0;                       // the largest phi_s the transport may reach (the initial
                                              // bed's; a bounded scheme never exceeds it); 0: phi_c
  // Step ii) of the paper's algorithm: on faces where |grad phi_s| h > threshold, phi_s diffuses
  // conservatively over the step with diffusion number D dt / h^2 = strength (<= 1/4: bounded).
  // The strength is per step, as the paper's regularisation is per step: its effect grows with
  // the number of steps, so it does not converge as dt -> 0 (an option, off by default).
  bool regularise = false;
  double regularisation_threshold = 0.2, regularisation_strength = 0.1;
  Reconstruction phi_transport = Reconstruction::minmod;
  Reconstruction momentum_advection = Reconstruction::minmod;
  ChuteViscosity viscosity = ChuteViscosity::implicit;
  ChuteDrag drag = ChuteDrag::implicit;
  MultigridOptions solver;                    // projections and viscous solves
};

class ChuteStepper {
 public:
  // Adds the state fields: s_phi, s_u, s_v, s_pi (grains: volume fraction, x and y face
  // velocities [m/s], contact pressure Pi [Pa]) and f_u, f_v, f_p (fluid: face velocities, pressure
  // [Pa]), with candidates and work fields. `grid` must be 2-D Cartesian, periodic in x.
  ChuteStepper(FieldStore& store, ChuteOptions options);
  ~ChuteStepper();

  // Finds the pressures of the initial state (hydrostatic fluid, the bed's contact pressure) by one
  // step of dt whose velocities and phi_s are then put back.
  void prepare(double dt);

  // Largest dt at CFL number cfl (advective: the larger of both phases' face speeds over h) and the
  // fluid's explicit viscous limit, naming the binding one. The grains' explicit viscosity and drag
  // options are deliberately not limited (they are there to show the failure).
  double stable_dt(double cfl, std::string& limit) const;
  void step(double dt);
  void commit();
  const std::vector<std::string>& state() const { return state_; }
  std::vector<std::pair<std::string, std::string>> monitored() const;
  // A volume fraction outside [0, phi_c) in the candidate, or an unconverged solve, in words.
  std::string candidate_problem() const;

  // The kinetic energy of each phase [J/m] and the power of gravity on both [W/m], from the face
  // velocities and face masses (rho_s phi^ and rho_f phi_f) of the current state or the candidate:
  // what the energy budget of the scene checks (gravity is the only source: pressures do no net
  // work on the mixture, whose volume flux phi_s u_s + phi_f u_f is divergence-free by (1) and (3);
  // viscosity, drag and the limited advection dissipate).
  struct Energy {
    double ke_s, ke_f, gravity_power;
  };
  Energy energy(bool candidate) const;
  // The work [J/m] the configuration stress did on the grains over the last step: its force at
  // phi_s^{n+1} (as the step applied it) on the mean of the old and the candidate face velocities.
  // It is not dissipative (it stores energy in the gradients of phi_s and gives it back), so the
  // energy budget counts it as a source like gravity.
  double configuration_work(double dt) const;

  // The worst solve of the last step.
  const SolveStats& last_stats() const { return worst_; }
  const ChuteOptions& options() const { return opt_; }
  // After a restart: the periodic duplicates and ghosts of the loaded state.
  void restored();

  // Cell-centred velocities (averages of the two faces) into the fields s_uc, s_vc, f_uc, f_vc,
  // the grain-minus-fluid differences du = s_uc - f_uc (the paper's Delta u = u_s1 - u_f1), and
  // p_s = p_f + Pi / phi_s (where phi_s > phi_min, else p_f): what snapshots and diagnostics read.
  void cell_fields();
  // The configuration stress components Gamma phi_x^2, Gamma phi_x phi_y, Gamma phi_y^2 [Pa] at
  // cell centres into s_cxx, s_cxy, s_cyy.
  void configuration_stress_fields();

 private:
  void fill_face_ghosts(const std::string& u, const std::string& v, bool grains);
  void fill_phi_ghosts(const std::string& phi);
  void advance_phi(double dt);
  void regularise_phi();
  void face_coefficients();
  void predict(double dt);
  void implicit_viscous(double dt);
  void drag_exchange(double dt);
  void project(double dt);
  void note(const SolveStats& st);

  FieldStore& s_;
  ChuteOptions opt_;
  Grid g_;
  std::vector<std::string> state_, next_;
  std::unique_ptr<Multigrid> mg_u_, mg_v_;        // the grains' implicit viscous solves
  std::unique_ptr<class FaceProjection> proj_s_, proj_f_;
  FieldStore mg_store_;                            // coefficients and right-hand sides of mg_u_, mg_v_
  SolveStats worst_;
  bool have_pressure_ = false;
};

}  // namespace slurry
