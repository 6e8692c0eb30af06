#pragma once
// The Latz-Schmidt granular phase (GRAIN; seed 000 §2.1, DESIGN §5, docs/granular.md): a
// compressible continuum of bulk density rho, velocity v and granular temperature T,
//   d rho / dt + div(rho v) = 0
//   d(rho v)/dt + div(rho v v) = rho g - grad P + div(2 eta kappa + zeta tr(kappa) I)
//   d(rho T)/dt + div(rho v T) = 2/3 (sigma : kappa + div(lambda grad T)) - rho eps T
// with the laws of kernels/granular_laws.hpp, on 2-D, 3-D and axisymmetric grids (with swirl).
//
// One step from t^n to t^n + dt (every piece is a Helmholtz problem for the multigrid, MG-PCG
// because eta, zeta and lambda span many decades between loose and packed beads):
//  1. Momentum predictor, per component: implicit viscosity (the div(eta grad v) part; of the
//     rest of div(2 eta kappa), the bulk part grad(eta div v) goes with the pressure and the
//     gradient-of-eta terms are explicit: kernels/viscous_kernels.hpp), explicit gravity and the lagged pressure force of the faces,
//     explicit conservative upwind advection by the last step's mass fluxes (the inertia the
//     mass that stays plus the mass that enters), hoop terms on axisymmetric grids.
//  2. Face velocities U* from the predicted cells, with the cells' pressure and gravity swapped
//     for the face's own (momentum interpolation): a bed at rest whose faces balance
//     grad P = rho g stays at rest, and no checkerboard survives.
//  3. Semi-implicit pressure: the face flux rho_up U with U = U* - dt grad(dP) / rho_f and the
//     linearised equation of state dP = c^2 d(rho), c^2 = dP/drho + (zeta + eta) / (rho dt) (the
//     bulk stress (zeta + eta) div v, by the linearised mass balance div v = -d(rho) / (rho dt),
//     is a stiffness like dP/drho: implicit with it; explicit, it blew up in hot dilute cells where
//     eta dt / (rho h^2) > 1), give
//        dP / (c^2 dt^2) - div((rho_up / rho_f) grad dP) = -div(rho_up U*) / dt.
//     Near close packing c^2 -> infinity and the equation becomes the incompressible
//     projection: the step needs no acoustic CFL. A cell that closes more than half its gap to
//     rho_cp in one pass is redone with the chord of the convex P(rho) (the tangent understates
//     the stiffening), up to three times. (pressure = "explicit": U = U*, with P and the bulk
//     stress (zeta + eta) div v lagged: the classical scheme that needs c dt < h, kept to show
//     where it fails.)
//  4. rho^{n+1} = rho^n - dt div(F), F = rho_up U^{n+1}: conservative to round-off, and >= 0
//     under the advective CFL. The cells take the faces' pressure corrections mass-weighted, and
//     their transport by the last step's fluxes is swapped for that by F^{n+1}: the velocity
//     moves with the mass, an almost empty cell next to a dense one is a convex combination
//     (bounded at any density ratio), and a uniform flow feels its whole force.
//  5. Temperature: implicit conduction in one solve with the dissipation rho eps T integrated
//     by an exponential factor: with eps evaluated at a predicted mid-step temperature and
//     phi = (1 - exp(-eps dt)) / eps,
//        rho (T' - T~) / phi = -rho eps T~ + S + 2/3 div(lambda grad T'),
//     T~ the explicit, conservative upwind transport of T by the step's own mass fluxes,
//     which is exact for constant eps, second order for eps(T) (the homogeneous cooling test
//     measures it), positive for any eps dt, and whose steady states balance S = rho eps T
//     exactly (independent of dt). Heating S = 2/3 (2 eta kappa:kappa + zeta (div v)^2
//     - P div v), its bulk part the correction's work (BulkHeating); the expansion part of
//     -P div v (div v > 0) is a sink, linearised as a rate on T (Patankar) so that it never
//     drives T below 0. (dissipation = "explicit": phi = dt and
//     T' = T (1 - eps dt) + ..., negative once eps dt > 1: kept to show where it fails.)
//
// Floors (documented in docs/granular.md): below rho_floor [kg/m^3] a cell counts as (partly)
// empty of grains: its viscosities and conductivity are scaled by rho / rho_floor (the kinetic
// forms do not vanish as rho -> 0, and a massless cell with a viscosity heats without bound),
// and rho_floor stands in for rho as the inertia of the implicit solves and as the least face
// density of the pressure force. T_floor [m^2/s^2] is the least temperature, because the dense
// viscosities grow as 1/sqrt(T). Neither changes the mass.
//
// Validity is checked every step (candidate_problem()): rho >= rho_cp, rho < 0 or T < 0 are
// reported with the cell, never clamped.
//
// Walls: no_slip (with a wall velocity; the swirl component of an axisymmetric wall is its
// velocity[2]), free_slip, axis, periodic; and a Coulomb-friction wall (a no_slip face named in
// GranularOptions::coulomb) whose shear stress is min(no-slip stress, mu_w P). Walls are
// adiabatic (no heat flux). An outlet: part of the face y_lo (the silo's orifice) where grains
// leave with the velocity of the cell above (outflow only) and no pressure acts. Solid cells
// (set_solid: the mill's shaft and disks), optionally spinning about the axis: their faces are
// no_slip walls moving with the solid (coupled cell by cell, 2 eta / h as the domain's walls),
// closed to mass and heat, and the solid cells hold no grains.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/boundary.hpp"
#include "core/field.hpp"
#include "kernels/advection_kernels.hpp"
#include "kernels/granular_laws.hpp"
#include "solvers/multigrid.hpp"

namespace slurry {

enum class GranularPressure { semi_implicit, explicit_update };
enum class GranularDissipation { implicit_exponential, explicit_update };
// The viscous heating of the temperature balance: 2 eta kappa:kappa of the cell-centred strain
// rate (cell_strain), or with its eta |grad v|^2 part taken face by face as the momentum's
// viscous operator dissipates it (momentum_faces: half of eta_f A / h |v_nb - v|^2 from each
// face of the cell, the walls' half-cell coupling through their ghosts), so that the kinetic
// energy the stresses take from the beads is the heat they gain. Where the velocity jumps at a
// wall within a cell the central differences see half the jump: in the mill they heated 16 %
// less than the momentum lost (docs/mill.md).
enum class GranularHeating { cell_strain, momentum_faces };
// The heating of a partly empty cell (rho < rho_floor, whose viscosities are already scaled by
// rho / rho_floor): scaled by rho / rho_floor once more (fill_scaled: its momentum moves the
// inertia rho_floor, so its kinetic energy booked with rho changes by rho / rho_floor of the
// stresses' work, and the heat follows that), or the seed's 2/3 (2 eta kappa:kappa + ...) with
// those viscosities (seed: the heat is what the momentum's operator dissipates). In the mill's
// closed chamber fill_scaled leaves 1.9 points more of the energy balance open (docs/mill.md).
enum class PartlyEmptyHeating { fill_scaled, seed };
// The bulk viscous heating zeta (div v)^2 with the semi-implicit pressure. The correction applies
// the bulk stress (zeta + eta) div v through its linearised mass balance, div v = -d(rho) / (rho dt)
// = div(rho_up U) / max(rho, rho_floor): as a share of dP, whose work on the corrected faces,
// -dP_bulk div U, is (zeta + eta) (div U)^2 only where rho is uniform (div(rho_up U) / rho is div U
// plus the advective U.grad(rho) / rho, of either sign). Where the density falls steeply along the
// flow (dilute beads streaming off a hot bed) zeta (div U)^2 of the cell (cell_divergence, the
// scheme until 2026-12-25) heated more than the stress took, T and zeta ~ sqrt(T) rose, and the loop
// made energy from nothing (the mill at h = 0.5 mm, docs/mill.md). stress_work heats the beads by
// that work less the eta (div U)^2 that 2 eta kappa:kappa already holds (zeta (div U)^2 where rho is
// uniform); a cell whose heating that makes negative (the advective part accelerated the flow; or
// the face heating's correction, which the clip at 0 dropped before) pays the difference from its
// T as a Patankar rate, booked with the expansion (a rate cannot take more than the cell's
// 3/2 rho T in a step: the rest would be energy from nothing, unbooked).
// (The explicit pressure lags the bulk stress and heats by cell_divergence.)
enum class BulkHeating { stress_work, cell_divergence };

// stress_work's bulk heating [W/m^3] of one cell: the share bulk / ce of the correction dP [Pa]
// times -div U [1/s] of the corrected faces, less eta (div U)^2 (eta [Pa s]). bulk = (zeta + eta)
// / (max(rho, rho_floor) dt) [m^2/s^2] and ce [m^2/s^2] the stiffness the solve used, dP/drho +
// bulk or more where the solve's cap stiffened the cell (the cap stands for a larger dP/drho, so
// the bulk part keeps its own size). With dP = -ce dt div(rho_up U) it is (zeta + eta) div U
// div(rho_up U) / max(rho, rho_floor) - eta (div U)^2: zeta (div U)^2 where div(rho_up U) = rho
// div U and rho >= rho_floor.
inline double bulk_stress_work(double dP, double div, double ce, double bulk, double eta) noexcept {
  return (ce > 0.0 ? -dP * div * bulk / ce : 0.0) - eta * div * div;
}

struct GranularOptions {
  std::string prefix;                          // field names: prefix + rho, u, v, w, T, P, ...
  granular::Material material;
  std::array<double, 3> gravity{0, 0, 0};      // [m/s^2] (axisymmetric: (0, g_z))
  bool swirl = false;                          // axisymmetric: carry u_theta ("w")
  GranularPressure pressure = GranularPressure::semi_implicit;
  GranularDissipation dissipation = GranularDissipation::implicit_exponential;
  GranularHeating heating = GranularHeating::cell_strain;  // momentum_faces: no Coulomb walls, no outlet
  PartlyEmptyHeating partly_empty_heating = PartlyEmptyHeating::fill_scaled;
  BulkHeating bulk_heating = BulkHeating::stress_work;
  double rho_floor = 80.0;                     // [kg/m^3] (the scene: 5 % of rho_cp)
  double T_floor = 1e-6;                       // [m^2/s^2]
  std::array<bool, 6> coulomb{};               // no_slip faces with Coulomb friction
  double wall_friction = 0.0;                  // mu_w [1] of those faces
  // The outlet: cells [outlet_lo, outlet_hi) of face y_lo along x are open (none if equal).
  int outlet_lo = 0, outlet_hi = 0;
  // The reconstruction of the momentum on the faces its transport carries it through: upwind
  // (first order), or minmod or van_leer (the limited second-order correction of
  // kernels/advection_kernels.hpp transport_correction, explicit), which take less kinetic
  // energy where the velocity varies. The temperature is always upwind.
  Reconstruction momentum_transport = Reconstruction::upwind;
  MultigridOptions solver;                     // all solves (pcg recommended)
};

// Where the temperature step's fluctuation energy 3/2 rho T went [J] (per unit depth on a plane
// grid), each channel as the step's integrator moved it, not a quadrature of the end states: the
// removal of cell i is S_i + C_i - rho_i (T'_i - T~_i) / dt (S the heating, C the conduction of
// the solve, T~ the transported T), split among the decay rates it was integrated with (eps, the
// expansion's Patankar rate, the extra sink) in proportion to them, exact for rates frozen over
// the step. A coupled model books these, so that its energy balance counts what the step did.
// (C is taken as a T' - f of the solve, so the solve's residual, 1e-9 relative in the mill, is
// booked as removal too.)
struct TemperatureLedger {
  double heated = 0;       // 3/2 S V dt: the heating the step added (viscous, bulk, compression)
  double dissipated = 0;   // the inelastic collisions' share, 3/2 rho eps T
  double expanded = 0;     // the expansion's share, 3/2 P div v (div v > 0), and a negative bulk heating's: work, not a loss
  double sunk = 0;         // the extra sink's share (set_temperature_sink)
  double floor_added = 0;  // 3/2 rho (T_floor - T') V where the floor raised T'
  // Not in T': the heat PartlyEmptyHeating::fill_scaled kept from partly empty cells, (1 - rho /
  // rho_floor) of their unscaled heating (0 with the seed's heating). In a steady flow the work
  // that enters such a cell passes through it, so this is what the books lose there.
  double withheld = 0;
};

// What the last step saw, for the log and the tests.
struct GranularStepStats {
  double rho_min = 0, rho_max = 0;             // of the candidate [kg/m^3]
  int worst_iterations = 0;                    // of the step's solves
  bool converged = true;
  double outflow = 0;                          // mass leaving through the outlet this step [kg]
  int chord_passes = 0;                        // pressure corrections redone with the chord of P
  TemperatureLedger temperature;               // of the candidate's temperature step
  // The kinetic energy the momentum's transport changed [J] (per unit depth on a plane grid):
  // sum of 1/2 rho^{n+1} |v~|^2 - 1/2 rho^n |v^n|^2 V, v~ = v^n carried alone by the step's mass
  // fluxes. A transport keeps the kinetic energy but for what it carries through open faces;
  // the rest is the scheme's: what its reconstruction dissipates (upwind: 1/2 rho c (1 - c)
  // sum |dv|^2 V per step in a uniform stream, c = U dt / h; tests/test_granular_transport.cpp),
  // and what it does not conserve where a partly empty cell's velocity moves by its increment
  // over rho_floor (not rho) or the inflow's cap binds.
  double transport_energy = 0;
  // What the solids' and the box's no-slip walls did to the beads' swirl over the step, with the
  // force the predictor applied, A tau, tau = viscous::swirl_face_traction: eta_f (w_wall - w*) /
  // (h / 2) on an axial face, the wall's traction on a radial one (eta_f the face viscosity of the
  // step's start, w* the predicted swirl, w_wall = omega r_f on a solid's face, wall_swirl on the
  // box's; the drag pair that follows holds that force constant over the step). Their torques are
  // the angular momentum the predictor gives the beads exactly where eta is uniform; where it
  // varies, the split operator's interior terms (the hoop coefficient with the cell's eta, the
  // explicit remainder with w^n) do not telescope, and that difference is no wall's.
  // turning_work [J] = sum A tau w_wall dt over the moving faces, the energy they put in;
  // turning_torque [N m] = sum A tau r_f over them, their torque on the beads; resting_torque
  // [N m] the same over the faces at rest (solids with solid_omega = 0, the box's no-slip faces
  // with no swirl). Coulomb walls and the outlet are left out. Axisymmetric swirl only, else 0.
  double turning_work = 0;
  double turning_torque = 0;
  double resting_torque = 0;
};

class GranularStepper {
 public:
  GranularStepper(FieldStore& store, const BoundarySet& bc, GranularOptions options);
  ~GranularStepper();

  std::string field(const std::string& base) const { return opt_.prefix + base; }
  int components() const { return nc_; }
  const GranularOptions& options() const { return opt_; }
  const std::vector<std::string>& velocity() const { return vel_; }

  // State: rho, velocity, T, and the face velocities U_x/y/z of the last step (its mass fluxes
  // advect the next step's momentum), each with its candidate in the same order.
  const std::vector<std::string>& state() const { return state_; }
  const std::vector<std::string>& candidates() const { return next_; }
  std::vector<std::pair<std::string, std::string>> monitored() const;

  // Solid cells: solid_cells[g.cell_index(i, j, k)] != 0; omega_cells [rad/s] the spin of each
  // (axisymmetric swirl only; empty: none spins). Grains in a solid cell are removed. Adds the
  // fields prefix + "open" (1 open, 0 solid) and, if one spins, prefix + "solid_omega". Call
  // before prepare().
  void set_solid(const std::vector<unsigned char>& solid_cells, const std::vector<double>& omega_cells);
  // Face velocities from the initial cell velocities (U = mean of the two cells) and P.
  void prepare();
  // Advances into the candidates; commit() makes them current. step() is predict_momentum()
  // then finish(): a coupled model changes the predicted velocity predicted() in between (the
  // drag pair with a fluid), and finish() takes it from there (faces, pressure, mass, T).
  void step(double dt);
  void predict_momentum(double dt);
  void finish(double dt);
  const std::vector<std::string>& predicted() const { return vstar_; }
  // A cell field [1/s] of an extra decay rate of T, integrated with the dissipation (implicit,
  // exponential): d(rho T)/dt gains -rho k T. The caller owns and fills it before each step
  // (the mill: the liquid's damping of the beads' fluctuations). "": none.
  void set_temperature_sink(const std::string& cell_field) { temperature_sink_ = cell_field; }
  // Face fields [m/s^2], one per direction, of an extra acceleration of the grains on each
  // interior face, added to gravity wherever gravity acts (the cells' accelerations and the face
  // velocities): the mill's buoyancy -grad p / rho_bead. The caller owns and fills them before
  // each step. Empty: none.
  void set_face_acceleration(const std::vector<std::string>& face_fields) { face_acceleration_ = face_fields; }
  void commit();
  // "" when the candidate is physical, else what is wrong and where (rho at or above rho_cp,
  // rho < 0, T < 0), in words.
  const std::string& candidate_problem() const { return problem_; }
  const GranularStepStats& last_stats() const { return stats_; }

  // Largest stable dt for the advective CFL number cfl on the current state (cells holding
  // grains), with the acoustic limit c dt <= cfl h when the pressure is explicit. It depends on
  // the state alone, so a restarted run takes the steps the uninterrupted one took.
  double stable_dt(double cfl, std::string& limit) const;
  // The pressure P(rho, T) [Pa] of the current state into prefix + "P" (an output field).
  void update_pressure();

 private:
  struct Solvers;
  static std::string xyz_name(int d);
  ConstView cv(const std::string& name) const { return s_[name].cview(); }
  View vw(const std::string& name) { return s_[name].view(); }
  void fill_state_ghosts(const std::string& rho, const std::string& T, const std::vector<std::string>& vel);
  void turning_solids(double dt);
  void properties(const std::string& rho, const std::string& T);
  void momentum_forces();
  void mass_fluxes(const std::vector<std::string>& faces);
  void predictor(double dt);
  void face_velocities(double dt);
  void pressure_correction(double dt);
  void mass_update(double dt);
  void chord_stiffness();
  // The pressure the momentum sees: P, or with the explicit scheme P - (zeta + eta) div U^n.
  std::string momentum_pressure() const {
    return field(opt_.pressure == GranularPressure::explicit_update ? "P_momentum" : "P");
  }
  void velocity_correction(double dt);
  void temperature(double dt);
  void track(const SolveStats& st);
  // The bulk heating taken from the pressure correction's work (BulkHeating::stress_work).
  bool correction_heats() const {
    return opt_.pressure == GranularPressure::semi_implicit && opt_.bulk_heating == BulkHeating::stress_work;
  }
  ConstView open_cells() const { return has_solid_ ? cv(field("open")) : ConstView{}; }
  // The solids' velocity into the solid cells of `vel` (0 in the plane, omega r as swirl).
  void impose_solid(const std::vector<std::string>& vel);
  void solid_property_ghosts();

  FieldStore& s_;
  BoundarySet bc_;
  GranularOptions opt_;
  int nc_ = 2;
  std::vector<std::string> vel_, vnext_, vstar_, acc_, faces_, faces_next_, ustar_, flux_, state_, next_;
  std::unique_ptr<Solvers> solvers_;
  std::string problem_;
  GranularStepStats stats_;
  double sqrt_volume_ = 1;
  double closing_ = 0;      // the largest fraction of its gap to rho_cp a cell closed this pass
  bool has_solid_ = false, spinning_ = false;
  std::string temperature_sink_;
  std::vector<std::string> face_acceleration_;
};

}  // namespace slurry
