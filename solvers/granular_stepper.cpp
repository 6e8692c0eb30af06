#include "solvers/granular_stepper.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "core/diagnostics.hpp"
#include "core/parallel.hpp"
#include "core/profile.hpp"
#include "kernels/advection_kernels.hpp"
#include "kernels/divergence.hpp"
#include "kernels/hoop_terms.hpp"
#include "kernels/strain_rate.hpp"
#include "kernels/viscous_kernels.hpp"
#include "solvers/velocity_solve_bc.hpp"

namespace slurry {

namespace {

// A value with the cell where it was found, reduced deterministically (ties: the first cell).
struct Extreme {
  double v;
  int i, j, k;
};
Extreme lower(Extreme a, Extreme b) { return b.v < a.v ? b : a; }
Extreme upper(Extreme a, Extreme b) { return b.v > a.v ? b : a; }

// x / (1 - exp(-x)) for x >= 0 (1 at 0): rho / phi = (rho / dt) q(eps dt) in the exponential
// dissipation step; finite for any x (expm1(-x) -> -1).
double exp_factor(double x) noexcept { return x > 1e-300 ? x / -std::expm1(-x) : 1.0; }

// The mean over the open face neighbours (m > 0.5, inside the grid: the periodic seam is left
// out) of a solid cell of value(ni, nj, nk, e, side), neighbour (ni, nj, nk) across the cell's face
// side of direction e; `fallback` when it has none. A solid's ghost values (impose_solid,
// solid_property_ghosts).
template <class Value>
double open_neighbour_mean(const Grid& g, ConstView m, int i, int j, int k, Value value, double fallback) noexcept {
  double sum = 0.0;
  int count = 0;
  for (int e = 0; e < g.dim; ++e)
    for (int side = 0; side < 2; ++side) {
      const int ni = i + (e == 0 ? (side ? 1 : -1) : 0), nj = j + (e == 1 ? (side ? 1 : -1) : 0), nk = k + (e == 2 ? (side ? 1 : -1) : 0);
      const int nn[3] = {ni, nj, nk};
      if (nn[e] < 0 || nn[e] >= g.n[e] || !(m(ni, nj, nk) > 0.5)) continue;
      sum += value(ni, nj, nk, e, side);
      ++count;
    }
  return count > 0 ? sum / count : fallback;
}

}  // namespace

struct GranularStepper::Solvers {
  Grid grid;
  FieldStore work;
  std::vector<std::unique_ptr<Multigrid>> velocity;
  std::unique_ptr<Multigrid> pressure, temperature;
  explicit Solvers(const Grid& g) : grid(Grid::make(g.geometry, g.n, g.lo, g.hi, 1)), work(grid) {
    for (const char* n : {"a", "rhs", "bx", "by", "T_carried", "heat", "eps_share", "expansion_share"}) work.add(n, "");
    if (grid.dim == 3) work.add("bz", "");
  }
  View b(int d) { return work[d == 0 ? "bx" : d == 1 ? "by" : "bz"].view(); }
  void set(Multigrid& mg, ConstView mask = {}) {
    mg.set_coefficients(work["a"].view(), work["bx"].view(), work["by"].view(), grid.dim == 3 ? work["bz"].cview() : ConstView{}, mask);
  }
};

GranularStepper::GranularStepper(FieldStore& store, const BoundarySet& bc, GranularOptions options)
    : s_(store), bc_(bc), opt_(std::move(options)) {
  const Grid& g = s_.grid();
  const granular::Material& m = opt_.material;
  if (!(m.rho_cp > 0) || !(m.rho_co >= 0) || !(m.rho_co < m.rho_cp))
    throw std::invalid_argument("granular: need 0 <= rho_co < rho_cp");
  if (!(m.T_o >= 0) || !(m.eta0 > 0) || !(m.zeta0 >= 0) || !(m.lambda0 > 0) || !(m.eps0 >= 0))
    throw std::invalid_argument("granular: need T_o >= 0, eta0 > 0, zeta0 >= 0, lambda0 > 0, eps0 >= 0");
  if (!(opt_.rho_floor > 0) || !(opt_.T_floor > 0)) throw std::invalid_argument("granular: the floors must be positive");
  if (opt_.heating == GranularHeating::momentum_faces) {
    bool coulomb = false;
    for (bool c : opt_.coulomb) coulomb = coulomb || c;
    if (coulomb || opt_.outlet_hi > opt_.outlet_lo)
      throw std::invalid_argument("granular: the heating from the momentum's faces takes its walls through ghosts, which a Coulomb wall or "
                                  "an outlet does not have (use the cell-centred strain rate there)");
  }
  if (opt_.swirl && !g.axisymmetric()) throw std::invalid_argument("granular: the swirl needs an axisymmetric grid");
  if (g.ghost < 1) throw std::invalid_argument("granular: the grid needs a ghost layer");
  const Reconstruction mt = opt_.momentum_transport;
  if (mt != Reconstruction::upwind && mt != Reconstruction::minmod && mt != Reconstruction::van_leer)
    throw std::invalid_argument("granular: the momentum's transport is upwind, minmod or van_leer (limited)");
  if (mt != Reconstruction::upwind && g.ghost < 2)
    throw std::invalid_argument("granular: the limited momentum transport needs two ghost layers");
  for (int f = 0; f < 2 * g.dim; ++f) {
    const BcType t = bc_.face[std::size_t(f)].type;
    if (t != BcType::periodic && t != BcType::no_slip && t != BcType::free_slip && t != BcType::axis)
      throw std::invalid_argument(std::string("granular: faces are periodic, no_slip, free_slip or axis; ") + face_name(f) +
                                  " is " + bc_name(t));
    if (opt_.coulomb[std::size_t(f)] && t != BcType::no_slip)
      throw std::invalid_argument(std::string("granular: a Coulomb wall is a no_slip face; ") + face_name(f) + " is " + bc_name(t));
  }
  if (opt_.outlet_hi > opt_.outlet_lo &&
      (bc_.face[y_lo].type == BcType::periodic || opt_.outlet_lo < 0 || opt_.outlet_hi > g.n[0]))
    throw std::invalid_argument("granular: the outlet is a range of cells of a wall face y_lo");
  nc_ = g.dim + (opt_.swirl ? 1 : 0);
  const char* names[3] = {"u", "v", "w"};
  const std::string p = opt_.prefix;
  s_.add(p + "rho", "kg/m^3");
  s_.add(p + "rho__next", "kg/m^3");
  for (int c = 0; c < nc_; ++c) {
    vel_.push_back(p + names[c]);
    vnext_.push_back(p + names[c] + "__next");
    vstar_.push_back(p + "vstar_" + names[c]);
    for (const auto* list : {&vel_, &vnext_, &vstar_}) s_.add(list->back(), "m/s");
  }
  s_.add(p + "T", "m^2/s^2");
  s_.add(p + "T__next", "m^2/s^2");
  for (int d = 0; d < g.dim; ++d) {
    faces_.push_back(p + "U_" + xyz_name(d));
    faces_next_.push_back(p + "U_next_" + xyz_name(d));
    ustar_.push_back(p + "Ustar_" + xyz_name(d));
    s_.add(ustar_.back(), "m/s");
    flux_.push_back(p + "F_" + xyz_name(d));
    acc_.push_back(p + "acc_" + xyz_name(d));
    s_.add(faces_.back(), "m/s");
    s_.add(faces_next_.back(), "m/s");
    s_.add(flux_.back(), "kg/(m^2 s)");
    s_.add(acc_.back(), "m/s^2");
    s_.add(p + "eta_" + xyz_name(d), "Pa s");
    s_.add(p + "rhof_" + xyz_name(d), "kg/m^3");
  }
  for (const auto& [n, unit] : std::vector<std::pair<const char*, const char*>>{
           {"P", "Pa"}, {"eta", "Pa s"}, {"zeta", "Pa s"}, {"lambda", "kg/(m s)"}, {"c2", "m^2/s^2"}, {"dP", "Pa"}, {"rho_star", "kg/m^3"}})
    s_.add(p + n, unit);
  // The predictor's inertia and, per component, its transport by the last step's fluxes, which
  // velocity_correction swaps for the transport by the step's own (the mass update's) fluxes.
  s_.add(p + "moved", "kg/m^3");
  for (int c = 0; c < nc_; ++c) s_.add(p + "transport_" + std::to_string(c), "kg/(m^2 s^2)");
  if (opt_.pressure == GranularPressure::explicit_update) s_.add(p + "P_momentum", "Pa");
  if (correction_heats()) s_.add(p + "bulk_heat", "W/m^3");
  state_ = {p + "rho"};
  next_ = {p + "rho__next"};
  for (int c = 0; c < nc_; ++c) {
    state_.push_back(vel_[std::size_t(c)]);
    next_.push_back(vnext_[std::size_t(c)]);
  }
  state_.push_back(p + "T");
  next_.push_back(p + "T__next");
  for (int d = 0; d < g.dim; ++d) {
    state_.push_back(faces_[std::size_t(d)]);
    next_.push_back(faces_next_[std::size_t(d)]);
  }

  solvers_ = std::make_unique<Solvers>(g);
  {
    double V = 0;
    for (int k = 0; k < g.n[2]; ++k)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i) V += g.cell_volume(i, j, k);
    sqrt_volume_ = std::sqrt(V);  // rms -> the solvers' volume-weighted L2 norms
  }
  MultigridOptions so = opt_.solver;
  PoissonBc scalar_bc;
  for (int f = 0; f < 6; ++f)
    scalar_bc.face[std::size_t(f)] = face_dir(f) >= g.dim || bc_.face[std::size_t(f)].type == BcType::periodic
                                         ? PoissonBcType::periodic : PoissonBcType::neumann;
  solvers_->pressure = std::make_unique<Multigrid>(solvers_->grid, scalar_bc, so);
  solvers_->temperature = std::make_unique<Multigrid>(solvers_->grid, scalar_bc, so);
  // Coulomb walls and the outlet's floor couple cell by cell (the predictor's wall terms).
  std::array<bool, 6> cell_by_cell = opt_.coulomb;
  if (opt_.outlet_hi > opt_.outlet_lo) cell_by_cell[y_lo] = true;
  for (int c = 0; c < nc_; ++c) solvers_->velocity.push_back(make_velocity_solver(solvers_->grid, bc_, c, so, cell_by_cell));
}

GranularStepper::~GranularStepper() = default;

std::string GranularStepper::xyz_name(int d) { return std::string(1, "xyz"[d]); }

std::vector<std::pair<std::string, std::string>> GranularStepper::monitored() const {
  std::vector<std::pair<std::string, std::string>> m;
  for (std::size_t q = 0; q < std::size_t(2 + nc_); ++q) m.emplace_back(state_[q], next_[q]);
  return m;
}

void GranularStepper::fill_state_ghosts(const std::string& rho, const std::string& T, const std::vector<std::string>& vel) {
  const Grid& g = s_.grid();
  fill_ghosts(vw(rho), g, bc_, FieldRole::scalar);
  fill_ghosts(vw(T), g, bc_, FieldRole::scalar);
  for (int c = 0; c < nc_; ++c) {
    const View v = vw(vel[std::size_t(c)]);
    fill_ghosts(v, g, bc_, c >= g.dim ? FieldRole::swirl : c == 0 ? FieldRole::velocity_x : c == 1 ? FieldRole::velocity_y : FieldRole::velocity_z);
    // The outlet is open: its ghosts continue the cells above (zero gradient), not a wall.
    for (int i = opt_.outlet_lo; i < opt_.outlet_hi; ++i)
      for (int k = 0; k < g.n[2]; ++k) v(i, -1, k) = v(i, 0, k);
  }
  if (has_solid_) {
    impose_solid(vel);
    for (int c = 0; c < nc_; ++c)
      fill_ghosts(vw(vel[std::size_t(c)]), g, bc_, c >= g.dim ? FieldRole::swirl : c == 0 ? FieldRole::velocity_x : c == 1 ? FieldRole::velocity_y : FieldRole::velocity_z);
  }
}

// P, eta, zeta, lambda, c^2 = dP/drho at (rho, T), with ghosts.
void GranularStepper::properties(const std::string& rho_name, const std::string& T_name) {
  const profile::Scope scope("granular: properties");
  const Grid g = s_.grid();
  const granular::Material m = opt_.material;
  const ConstView rho = cv(rho_name), T = cv(T_name);
  const View P = vw(field("P")), eta = vw(field("eta")), zeta = vw(field("zeta")), lam = vw(field("lambda")), c2 = vw(field("c2"));
  const double empty = opt_.rho_floor;
  parallel_for("granular_properties", cell_box(g.n), [=](int i, int j, int k) {
    const double r = rho(i, j, k), t = T(i, j, k);
    const granular::Transport tr = granular::transport(m, r, t);
    // The kinetic viscosities and conductivity do not vanish as rho -> 0 (a dilute gas's do not
    // depend on its density), but a cell without grains has no stress and no heat flux: below
    // rho_floor they are scaled by rho / rho_floor (the floor of docs/granular.md).
    const double fill = std::min(1.0, r / empty);
    P(i, j, k) = granular::pressure(m, r, t);
    eta(i, j, k) = fill * tr.eta;
    zeta(i, j, k) = fill * tr.zeta;
    lam(i, j, k) = fill * tr.lambda;
    c2(i, j, k) = granular::pressure_density_derivative(m, r, t);
  });
  solid_property_ghosts();
  for (const char* n : {"P", "eta", "zeta", "lambda"}) fill_ghosts(vw(field(n)), g, bc_, FieldRole::scalar);
}

// From the state's properties: the face viscosities, and the cells' face forces g - grad P / rho_f
// (acc_*), with the explicit scheme's lagged bulk stress in P.
void GranularStepper::momentum_forces() {
  const profile::Scope scope("granular: momentum forces");
  const Grid g = s_.grid();
  const ConstView rho = cv(field("rho")), P = cv(field("P")), eta = cv(field("eta")), zeta = cv(field("zeta"));
  if (opt_.pressure == GranularPressure::explicit_update) {
    // The explicit scheme lags the bulk stress (zeta + eta) div v too (the semi-implicit one
    // takes it with its pressure correction): the momentum sees P - (zeta + eta) div U^n.
    const ConstView Ux = cv(faces_[0]), Uy = cv(faces_[1]), Uz = g.dim == 3 ? cv(faces_[2]) : ConstView{};
    const View Pm = vw(field("P_momentum"));
    parallel_for("granular_explicit_bulk", cell_box(g.n), [=](int i, int j, int k) {
      Pm(i, j, k) = P(i, j, k) - (zeta(i, j, k) + eta(i, j, k)) * net_outflow(g, Ux, Uy, Uz, i, j, k) / g.cell_volume(i, j, k);
    });
    fill_ghosts(Pm, g, bc_, FieldRole::scalar);
  }
  const ConstView Pf = cv(momentum_pressure());  // what accelerates the faces and cells
  const double floor = opt_.rho_floor;
  const ConstView m = open_cells();
  const bool masks = has_solid_;
  for (int d = 0; d < g.dim; ++d) {
    const int di = d == 0, dj = d == 1, dk = d == 2;
    const View ef = vw(field("eta_" + xyz_name(d)));
    parallel_for("granular_face_eta", face_box(g.n, d), [=](int i, int j, int k) {
      // A solid's face is its wall: the viscosity of the grains beside it (the solid holds none).
      const bool solid_lo = masks && m(i - di, j - dj, k - dk) < 0.5, solid_hi = masks && m(i, j, k) < 0.5;
      ef(i, j, k) = solid_lo ? eta(i, j, k) : solid_hi ? eta(i - di, j - dj, k - dk) : 0.5 * (eta(i - di, j - dj, k - dk) + eta(i, j, k));
    });
    // The mean over the cell's interior faces in d (a wall face carries no pressure force of its own).
    const View acc = vw(acc_[std::size_t(d)]);
    const bool periodic = bc_.periodic(d);
    const int n = g.n[d];
    const double gd = opt_.gravity[std::size_t(d)], h = g.h[d];
    const int olo = opt_.outlet_lo, ohi = opt_.outlet_hi;
    const bool extra = !face_acceleration_.empty();
    const ConstView xa = extra ? cv(face_acceleration_[std::size_t(d)]) : ConstView{};
    parallel_for("granular_cell_acc", cell_box(g.n), [=](int i, int j, int k) {
      const int c[3] = {i, j, k};
      // The faces' accelerations weighted by their masses: a bed whose faces balance stays at
      // rest, gravity is exact, and a face half empty (the surface of a bed) does not give the
      // cell its doubled acceleration (the plain mean did, and fed energy into the dust there).
      double sum = 0.0, mass = 0.0;
      for (int side = 0; side < 2; ++side) {
        const int f = c[d] + side;  // the face index along d
        if (d == 1 && f == 0 && i >= olo && i < ohi) {
          // The outlet: no pressure outside, half a cell below the centre.
          const double rf = std::max(rho(i, 0, k), floor);
          sum += rf * (gd - 2.0 * Pf(i, 0, k) / (h * rf));
          mass += rf;
          continue;
        }
        if (!periodic && (f == 0 || f == n)) continue;
        const int li = side ? i : i - di, lj = side ? j : j - dj, lk = side ? k : k - dk;  // the face's low cell
        if (masks && (m(li, lj, lk) < 0.5 || m(li + di, lj + dj, lk + dk) < 0.5)) continue;  // a solid's wall
        const double rf = std::max(0.5 * (rho(li, lj, lk) + rho(li + di, lj + dj, lk + dk)), floor);
        sum += rf * (gd + (extra ? xa(li + di, lj + dj, lk + dk) : 0.0)) - (Pf(li + di, lj + dj, lk + dk) - Pf(li, lj, lk)) / h;
        mass += rf;
      }
      acc(i, j, k) = mass > 0 ? sum / mass : 0.0;
    });
    fill_ghosts(acc, g, bc_, FieldRole::scalar);
  }
}

void GranularStepper::update_pressure() {
  const Grid g = s_.grid();
  const granular::Material m = opt_.material;
  const ConstView rho = cv(field("rho")), T = cv(field("T"));
  const View P = vw(field("P"));
  parallel_for("granular_pressure", cell_box(g.n), [=](int i, int j, int k) { P(i, j, k) = granular::pressure(m, rho(i, j, k), T(i, j, k)); });
}

void GranularStepper::set_solid(const std::vector<unsigned char>& solid_cells, const std::vector<double>& omega_cells) {
  const Grid g = s_.grid();
  if (solid_cells.size() != g.cells() || !(omega_cells.empty() || omega_cells.size() == g.cells()))
    throw std::invalid_argument("granular set_solid: one flag per cell, and one spin per cell or none");
  bool spins = false;
  for (std::size_t q = 0; q < omega_cells.size(); ++q) spins = spins || (solid_cells[q] && omega_cells[q] != 0.0);
  if (spins && !opt_.swirl) throw std::invalid_argument("granular: a spinning solid needs the axisymmetric swirl");
  if (!s_.has(field("open"))) s_.add(field("open"), "1");
  for (double& v : s_[field("open")].storage()) v = 1.0;
  const View m = vw(field("open"));
  const unsigned char* sc = solid_cells.data();
  parallel_for("granular_solid", cell_box(g.n), [=](int i, int j, int k) { m(i, j, k) = sc[g.cell_index(i, j, k)] ? 0.0 : 1.0; });
  fill_ghosts(m, g, bc_, FieldRole::scalar);  // periodic ghosts see the solid across the seam
  if (spins) {
    if (!s_.has(field("solid_omega"))) s_.add(field("solid_omega"), "rad/s");
    for (double& v : s_[field("solid_omega")].storage()) v = 0.0;
    const View sp = vw(field("solid_omega"));
    const double* oc = omega_cells.data();
    parallel_for("granular_solid_spin", cell_box(g.n), [=](int i, int j, int k) {
      const std::size_t q = g.cell_index(i, j, k);
      sp(i, j, k) = sc[q] ? oc[q] : 0.0;
    });
    fill_ghosts(sp, g, bc_, FieldRole::scalar);
  }
  has_solid_ = true;
  spinning_ = spins;
  const View rho = vw(field("rho")), T = vw(field("T"));
  const double Tf = opt_.T_floor;
  parallel_for("granular_solid_empty", cell_box(g.n), [=](int i, int j, int k) {
    if (m(i, j, k) < 0.5) {
      rho(i, j, k) = 0.0;
      T(i, j, k) = Tf;
    }
  });
  impose_solid(vel_);
}

// A solid cell beside open ones is their ghost, as a domain wall's ghost is: the mean over its
// open neighbours of the no-slip reflection 2 u_wall - u (u_wall = 0 in the plane, omega r at
// the shared face as swirl), so that every stencil reaching into it (strain rates, the explicit
// viscous remainders) sees the wall. Solid cells without open neighbours hold the solid's velocity.
void GranularStepper::impose_solid(const std::vector<std::string>& vel) {
  if (!has_solid_) return;
  const Grid g = s_.grid();
  const ConstView m = open_cells(), spin = spinning_ ? cv(field("solid_omega")) : ConstView{};
  const bool spinning = spinning_;
  for (int c = 0; c < nc_; ++c) {
    const View v = vw(vel[std::size_t(c)]);
    const bool swirl = c >= g.dim && spinning;
    parallel_for("granular_impose_solid", cell_box(g.n), [=](int i, int j, int k) {
      if (!(m(i, j, k) < 0.5)) return;
      const double om = swirl ? spin(i, j, k) : 0.0;
      auto reflection = [=](int ni, int nj, int nk, int e, int side) {
        const double rf = e == 0 ? g.face(0, side ? i + 1 : i) : g.centre(0, i);
        return 2.0 * om * rf - v(ni, nj, nk);
      };
      v(i, j, k) = open_neighbour_mean(g, m, i, j, k, reflection, om * g.centre(0, i));
    });
  }
}

// The cell properties of a solid beside open cells: the mean of its open neighbours' (the zero
// gradient a wall's ghost has), so that the gradient of eta across a solid's face is not the
// jump to the solid's 0.
void GranularStepper::solid_property_ghosts() {
  if (!has_solid_) return;
  const Grid g = s_.grid();
  const ConstView m = open_cells();
  for (const char* n : {"eta", "zeta", "lambda", "P"}) {
    const View q = vw(field(n));
    parallel_for("granular_solid_property", cell_box(g.n), [=](int i, int j, int k) {
      if (!(m(i, j, k) < 0.5)) return;
      q(i, j, k) = open_neighbour_mean(g, m, i, j, k, [=](int ni, int nj, int nk, int, int) { return q(ni, nj, nk); }, 0.0);
    });
  }
}

void GranularStepper::prepare() {
  const Grid g = s_.grid();
  fill_state_ghosts(field("rho"), field("T"), vel_);
  for (int d = 0; d < g.dim; ++d) {
    const int di = d == 0, dj = d == 1, dk = d == 2;
    const ConstView v = cv(vel_[std::size_t(d)]);
    const View U = vw(faces_[std::size_t(d)]);
    const bool periodic = bc_.periodic(d);
    const int n = g.n[d];
    const ConstView m = open_cells();
    const bool masks = has_solid_;
    parallel_for("granular_initial_faces", face_box(g.n, d), [=](int i, int j, int k) {
      const int f = d == 0 ? i : d == 1 ? j : k;
      const bool wall = (!periodic && (f == 0 || f == n)) || (masks && (m(i - di, j - dj, k - dk) < 0.5 || m(i, j, k) < 0.5));
      U(i, j, k) = wall ? 0.0 : 0.5 * (v(i - di, j - dj, k - dk) + v(i, j, k));
    });
  }
  update_pressure();
}

void GranularStepper::track(const SolveStats& st) {
  stats_.worst_iterations = std::max(stats_.worst_iterations, st.iterations);
  stats_.converged = stats_.converged && st.converged;
}

void GranularStepper::step(double dt) {
  // The whole step (bench/run_granular_cost.sh reads it); a coupled model calls the two halves
  // itself, each with its own region.
  const profile::Scope scope("granular: step");
  predict_momentum(dt);
  finish(dt);
}

void GranularStepper::predict_momentum(double dt) {
  const profile::Scope scope("granular: momentum prediction");
  problem_.clear();
  stats_ = GranularStepStats{};
  fill_state_ghosts(field("rho"), field("T"), vel_);
  properties(field("rho"), field("T"));
  momentum_forces();
  predictor(dt);
}

void GranularStepper::finish(double dt) {
  const profile::Scope scope("granular: correction and temperature");
  const Grid g = s_.grid();
  impose_solid(vstar_);
  for (int c = 0; c < nc_; ++c)
    fill_ghosts(vw(vstar_[std::size_t(c)]), g, bc_,
                c >= g.dim ? FieldRole::swirl : c == 0 ? FieldRole::velocity_x : c == 1 ? FieldRole::velocity_y : FieldRole::velocity_z);
  face_velocities(dt);
  // The linearised equation of state underestimates the stiffening of the convex P(rho): a cell
  // that closes more than half its gap to rho_cp in one step is redone with the chord of P
  // between rho^n and the overshooting rho (stiffer, so it closes less), up to three times.
  for (int pass = 0;; ++pass) {
    problem_.clear();
    pressure_correction(dt);
    mass_update(dt);
    if (opt_.pressure == GranularPressure::explicit_update || pass == 3 || !(closing_ > 0.5)) break;
    chord_stiffness();
    ++stats_.chord_passes;
  }
  velocity_correction(dt);
  if (problem_.empty()) {
    temperature(dt);
  } else {
    const ConstView T = cv(field("T"));
    const View Tn = vw(field("T__next"));
    parallel_for("granular_T_keep", cell_box(g.n), [=](int i, int j, int k) { Tn(i, j, k) = T(i, j, k); });
  }
}

// The mass fluxes rho_up U of the face velocities `faces` (upwind density rho^n) into F_x/y/z.
void GranularStepper::mass_fluxes(const std::vector<std::string>& faces) {
  const Grid g = s_.grid();
  const ConstView rho = cv(field("rho"));
  for (int d = 0; d < g.dim; ++d) {
    const int di = d == 0, dj = d == 1, dk = d == 2;
    const ConstView U = cv(faces[std::size_t(d)]);
    const View F = vw(flux_[std::size_t(d)]);
    parallel_for("granular_mass_flux", face_box(g.n, d), [=](int i, int j, int k) {
      F(i, j, k) = upwind_flux(U(i, j, k), rho(i - di, j - dj, k - dk), rho(i, j, k));
    });
  }
}

// Velocity predictor: per component c,
//   (m/dt + sum_in w + hoop + walls) v* - div(eta grad v*) = m v^n / dt + sum_in w v_up + C
//       + rho~ (acc + hoop inertia) + explicit rest of div(2 eta kappa) + the walls' pull,
// with w = A |F| / V over the faces through which the last step's mass flux F enters the cell,
// m = rho~ - dt sum_out w the mass that stays, C the limited reconstruction's correction (none
// for upwind). The transport part, sum_in w v_up + C - sum_in w v^n, is kept in "transport_c"
// and m + dt sum_in w in "moved" for velocity_correction's swap.
void GranularStepper::predictor(double dt) {
  const profile::Scope scope("granular: predictor (viscous solves)");
  const Grid g = s_.grid();
  const ConstView rho = cv(field("rho")), P = cv(field("P")), eta = cv(field("eta"));
  // The mass fluxes of the state's face velocities (upwind density).
  mass_fluxes(faces_);
  const ConstView Fx = cv(flux_[0]), Fy = cv(flux_[1]), Fz = g.dim == 3 ? cv(flux_[2]) : ConstView{};
  const viscous::FaceMu mu{cv(field("eta_x")), cv(field("eta_y")), g.dim == 3 ? cv(field("eta_z")) : ConstView{}};
  ConstView v[3] = {cv(vel_[0]), cv(vel_[1]), nc_ > 2 ? cv(vel_[2]) : ConstView{}};
  const double floor = opt_.rho_floor, mu_w = opt_.wall_friction;
  const bool swirl = opt_.swirl, outlet = opt_.outlet_hi > opt_.outlet_lo;
  const int olo = opt_.outlet_lo, ohi = opt_.outlet_hi;
  // Faces coupled cell by cell (no_slip faces that are Coulomb walls or hold the outlet).
  std::array<bool, 6> coupled{};
  std::array<std::array<double, 3>, 6> wall_velocity{};
  for (int f = 0; f < 2 * g.dim; ++f) {
    const FaceBc& b = bc_.face[std::size_t(f)];
    coupled[std::size_t(f)] = b.type == BcType::no_slip && (opt_.coulomb[std::size_t(f)] || (outlet && f == y_lo));
    wall_velocity[std::size_t(f)] = b.velocity;
  }
  const std::array<bool, 6> coulomb = opt_.coulomb;
  const ConstView open = open_cells(), spin = spinning_ ? cv(field("solid_omega")) : ConstView{};
  const bool masks = has_solid_, spinning = spinning_;
  Solvers& sv = *solvers_;
  for (int d = 0; d < g.dim; ++d) {
    const ConstView ef = mu[d];
    const View b = sv.b(d);
    parallel_for("granular_visc_b", face_box(g.n, d), [=](int i, int j, int k) { b(i, j, k) = ef(i, j, k); });
  }
  for (int c = 0; c < nc_; ++c) {
    const ConstView vc = v[c], acc = c < g.dim ? cv(acc_[std::size_t(c)]) : ConstView{};
    const View a = sv.work["a"].view(), f = sv.work["rhs"].view(), out = vw(vstar_[std::size_t(c)]);
    const View moved = vw(field("moved")), transport = vw(field("transport_" + std::to_string(c)));
    const Reconstruction recon = opt_.momentum_transport;
    const ConstView vin = vc;  // v^n with its ghosts and the solids' mirror values (fill_state_ghosts)
    const bool kappa = g.axisymmetric() && (c == 0 || c >= g.dim);
    const int comp = c < g.dim ? c : 2;  // the wall velocity's entry
    parallel_for("granular_predictor_rhs", cell_box(g.n), [=](int i, int j, int k) {
      const double V = g.cell_volume(i, j, k), rc = std::max(rho(i, j, k), floor);
      const ConstView F[3] = {Fx, Fy, Fz};
      const Inflow in = upwind_inflow(g, F, vin, i, j, k);
      // Explicit, conservative upwind transport: the inertia is the mass that stays in the cell
      // (>= 0 under the advective CFL) and the mass that enters.
      const double stay = std::max(rc - dt * in.leaving, 0.0), win = in.rate;
      const double wq = in.carried + transport_correction(recon, g, F, vin, i, j, k);
      moved(i, j, k) = stay + dt * win;
      transport(i, j, k) = wq - win * vc(i, j, k);
      double force = c < g.dim ? rc * acc(i, j, k) : 0.0;
      double rest = 0.0;
      if (c < g.dim) rest = viscous::gradient_remainder(g, eta, v, c, i, j, k);
      else rest = viscous::swirl_remainder(g, mu, vc, i, j, k);
      if (swirl) {
        const double r = g.centre(0, i);
        if (c == 0) force += rc * hoop::centripetal(v[2](i, j, k), r);
        if (c == 2) force += rc * hoop::coriolis(v[0](i, j, k), v[2](i, j, k), r);
      }
      // Walls coupled cell by cell: the no-slip half-cell coupling 2 eta_f / h, or for the
      // tangential components of a Coulomb wall the least of it and mu_w P / |v_t|.
      double wall_a = 0.0, wall_f = 0.0;
      const int cell[3] = {i, j, k};
      for (int fc = 0; fc < 2 * g.dim; ++fc) {
        if (!coupled[std::size_t(fc)]) continue;
        const int e = fc / 2;
        const bool high = fc % 2 == 1;
        if (cell[e] != (high ? g.n[e] - 1 : 0)) continue;
        if (fc == y_lo && i >= olo && i < ohi) continue;  // the open outlet
        const int fi = high && e == 0 ? i + 1 : i, fj = high && e == 1 ? j + 1 : j, fk = high && e == 2 ? k + 1 : k;
        const double A = g.face_area(e, fi, fj, fk), etaf = mu[e](fi, fj, fk);
        const double target = (c == e) ? 0.0 : wall_velocity[std::size_t(fc)][std::size_t(comp)];
        double kcoef = 2.0 * etaf / g.h[e];
        if (coulomb[std::size_t(fc)] && c != e) {
          const double slip = std::fabs(vc(i, j, k) - target);
          kcoef = std::min(kcoef, mu_w * P(i, j, k) / std::max(slip, 1e-12));
        }
        wall_a += kcoef * A / V;
        wall_f += kcoef * A / V * target;
      }
      // The faces of solids: no-slip walls moving with the solid (u_theta = omega r at the face).
      if (masks && open(i, j, k) > 0.5)
        for (int fc = 0; fc < 2 * g.dim; ++fc) {
          const int e = fc / 2;
          const bool high = fc % 2 == 1;
          const int ni = i + (e == 0 ? (high ? 1 : -1) : 0), nj = j + (e == 1 ? (high ? 1 : -1) : 0),
                    nk = k + (e == 2 ? (high ? 1 : -1) : 0);
          if (!(open(ni, nj, nk) < 0.5)) continue;
          const int fi = high && e == 0 ? i + 1 : i, fj = high && e == 1 ? j + 1 : j, fk = high && e == 2 ? k + 1 : k;
          const double A = g.face_area(e, fi, fj, fk), kcoef = 2.0 * mu[e](fi, fj, fk) / g.h[e];
          const double rf = e == 0 ? g.face(0, fi) : g.centre(0, i);
          const double target = (c >= g.dim && spinning) ? spin(ni, nj, nk) * rf : 0.0;
          wall_a += kcoef * A / V;
          wall_f += kcoef * A / V * target;
        }
      a(i, j, k) = stay / dt + win + viscous::hoop_coefficient(g, eta(i, j, k), kappa, i) + wall_a;
      f(i, j, k) = stay / dt * vc(i, j, k) + wq + force + rest + wall_f;
      out(i, j, k) = vc(i, j, k);
    });
    sv.set(*sv.velocity[std::size_t(c)], open);
    track(sv.velocity[std::size_t(c)]->solve(out, f));
  }
  for (int c = 0; c < nc_; ++c)
    fill_ghosts(vw(vstar_[std::size_t(c)]), g, bc_,
                c >= g.dim ? FieldRole::swirl : c == 0 ? FieldRole::velocity_x : c == 1 ? FieldRole::velocity_y : FieldRole::velocity_z);
  turning_solids(dt);
}

// GranularStepStats::turning_work, turning_torque and resting_torque of the predicted swirl.
void GranularStepper::turning_solids(double dt) {
  stats_.turning_work = stats_.turning_torque = stats_.resting_torque = 0.0;
  const Grid g = s_.grid();
  if (!(opt_.swirl && g.axisymmetric())) return;
  const ConstView open = open_cells(), spin = spinning_ ? cv(field("solid_omega")) : ConstView{}, w = cv(vstar_[2]);
  const ConstView mx = cv(field("eta_x")), my = cv(field("eta_y"));
  const bool masks = has_solid_, spinning = spinning_;
  bool wall[4];
  FaceBc box[4];  // the box's walls (their swirl: core/boundary.hpp wall_swirl)
  for (int f = 0; f < 4; ++f) {
    box[f] = bc_.face[std::size_t(f)];
    wall[f] = box[f].type == BcType::no_slip && !opt_.coulomb[std::size_t(f)];
  }
  const int olo = opt_.outlet_lo, ohi = opt_.outlet_hi;
  const bool periodic[2] = {bc_.periodic(0), bc_.periodic(1)};
  struct Sum {
    double work, turning, resting;
  };
  const Sum total = parallel_reduce(
      "granular_turning_solids", cell_box(g.n), Sum{0.0, 0.0, 0.0},
      [](Sum a, Sum b) { return Sum{a.work + b.work, a.turning + b.turning, a.resting + b.resting}; },
      [=](int i, int j, int k) {
        Sum out{0.0, 0.0, 0.0};
        if (masks && !(open(i, j, k) > 0.5)) return out;
        for (int e = 0; e < 2; ++e)
          for (int side = 0; side < 2; ++side) {
            const int ni = i + (e == 0 ? (side ? 1 : -1) : 0), nj = j + (e == 1 ? (side ? 1 : -1) : 0);
            // (Across a periodic seam the ghost holds the far cell, as the predictor reads it.)
            const bool outside = (ni < 0 || nj < 0 || ni >= g.n[0] || nj >= g.n[1]) && !periodic[e];
            if (outside ? !wall[2 * e + side] || (e == 1 && side == 0 && i >= olo && i < ohi) : !masks || open(ni, nj, k) > 0.5) continue;
            const int fi = e == 0 && side ? i + 1 : i, fj = e == 1 && side ? j + 1 : j;
            const double rf = e == 0 ? g.face(0, fi) : g.centre(0, i), A = g.face_area(e, fi, fj, k), half = 0.5 * g.h[e];
            const double target = outside ? wall_swirl(box[2 * e + side], rf) : spinning ? spin(ni, nj, k) * rf : 0.0;
            const double mu = e == 0 ? mx(fi, fj, k) : my(fi, fj, k);
            const double tau = viscous::swirl_face_traction(e, mu, target, w(i, j, k), half, rf, side == 0);
            if (target != 0.0) {
              out.work += A * tau * target * dt;
              out.turning += A * tau * rf;
            } else {
              out.resting += A * tau * rf;
            }
          }
        return out;
      });
  stats_.turning_work = total.work;
  stats_.turning_torque = total.turning;
  stats_.resting_torque = total.resting;
}

// U* on every face: the mean of the predicted cells with their mean pressure and gravity force
// replaced by the face's own. Walls 0; the outlet passes the cell above's downward velocity.
void GranularStepper::face_velocities(double dt) {
  const Grid g = s_.grid();
  const ConstView rho = cv(field("rho")), P = cv(momentum_pressure());
  const double floor = opt_.rho_floor;
  const int olo = opt_.outlet_lo, ohi = opt_.outlet_hi;
  const ConstView m = open_cells();
  const bool masks = has_solid_;
  for (int d = 0; d < g.dim; ++d) {
    const int di = d == 0, dj = d == 1, dk = d == 2;
    const ConstView vs = cv(vstar_[std::size_t(d)]), acc = cv(acc_[std::size_t(d)]);
    const View U = vw(ustar_[std::size_t(d)]);
    const bool periodic = bc_.periodic(d);
    const int n = g.n[d];
    const double gd = opt_.gravity[std::size_t(d)], h = g.h[d];
    const bool extra = !face_acceleration_.empty();
    const ConstView xa = extra ? cv(face_acceleration_[std::size_t(d)]) : ConstView{};
    parallel_for("granular_face_velocity", face_box(g.n, d), [=](int i, int j, int k) {
      const int f = d == 0 ? i : d == 1 ? j : k;
      if (d == 1 && f == 0 && i >= olo && i < ohi) {
        // The outlet face (pressure 0 outside); grains only leave.
        const double af = gd - 2.0 * P(i, 0, k) / (h * std::max(rho(i, 0, k), floor));
        U(i, j, k) = std::min(0.0, vs(i, 0, k) - dt * acc(i, 0, k) + dt * af);
        return;
      }
      if ((!periodic && (f == 0 || f == n)) || (masks && (m(i - di, j - dj, k - dk) < 0.5 || m(i, j, k) < 0.5))) {
        U(i, j, k) = 0.0;  // a wall, or a solid's face
        return;
      }
      const double rf = std::max(0.5 * (rho(i - di, j - dj, k - dk) + rho(i, j, k)), floor);
      const double af = gd + (extra ? xa(i, j, k) : 0.0) - (P(i, j, k) - P(i - di, j - dj, k - dk)) / (h * rf);
      U(i, j, k) = 0.5 * (vs(i - di, j - dj, k - dk) + vs(i, j, k)) - dt * 0.5 * (acc(i - di, j - dj, k - dk) + acc(i, j, k)) + dt * af;
    });
  }
}

// dP / (c^2 dt^2) - div((rho_up / rho_f) grad dP) = -div(rho_up U*) / dt, then
// U = U* - dt grad(dP) / rho_f on the interior faces.
void GranularStepper::pressure_correction(double dt) {
  const Grid g = s_.grid();
  const View dP = vw(field("dP"));
  for (int d = 0; d < g.dim; ++d) {
    const ConstView us = cv(ustar_[std::size_t(d)]);
    const View U = vw(faces_next_[std::size_t(d)]);
    parallel_for("granular_ustar_copy", face_box(g.n, d), [=](int i, int j, int k) { U(i, j, k) = us(i, j, k); });
  }
  if (opt_.pressure == GranularPressure::explicit_update) {
    parallel_for("granular_dP_zero", cell_box(g.n), [=](int i, int j, int k) { dP(i, j, k) = 0.0; });
    fill_ghosts(dP, g, bc_, FieldRole::scalar);
    return;
  }
  const profile::Scope scope("granular: pressure correction (solve)");
  const ConstView rho = cv(field("rho")), c2 = cv(field("c2")), zeta = cv(field("zeta")), eta = cv(field("eta"));
  const double floor = opt_.rho_floor;
  Solvers& sv = *solvers_;
  // The predicted mass fluxes rho_up U* and the density they would leave, rho*.
  mass_fluxes(faces_next_);
  {
    const ConstView Fx = cv(flux_[0]), Fy = cv(flux_[1]), Fz = g.dim == 3 ? cv(flux_[2]) : ConstView{};
    const View rs = vw(field("rho_star"));
    parallel_for("granular_rho_star", cell_box(g.n), [=](int i, int j, int k) {
      rs(i, j, k) = std::max(rho(i, j, k) - dt * net_outflow(g, Fx, Fy, Fz, i, j, k) / g.cell_volume(i, j, k), 0.0);
    });
    fill_ghosts(rs, g, bc_, FieldRole::scalar);
  }
  // The face density that the pressure correction accelerates: the larger of the means of rho^n
  // and rho*, so that a face into which grains arrive this step (empty before it) is not taken
  // as massless. b = rho_up / rho_f keeps the corrected flux rho_up U consistent with it.
  const ConstView rs = cv(field("rho_star"));
  for (int d = 0; d < g.dim; ++d) {
    const int di = d == 0, dj = d == 1, dk = d == 2;
    const ConstView U = cv(faces_next_[std::size_t(d)]);
    const View b = sv.b(d), rf = vw(field("rhof_" + xyz_name(d)));
    const bool periodic = bc_.periodic(d);
    const int n = g.n[d];
    parallel_for("granular_pressure_b", face_box(g.n, d), [=](int i, int j, int k) {
      const int f = d == 0 ? i : d == 1 ? j : k;
      const double u = U(i, j, k), rl = rho(i - di, j - dj, k - dk), rr = rho(i, j, k);
      const bool boundary = !periodic && (f == 0 || f == n);
      const double up = u >= 0 ? rl : rr;
      const double face_rho = std::max({0.5 * (rl + rr), 0.5 * (rs(i - di, j - dj, k - dk) + rs(i, j, k)), floor});
      rf(i, j, k) = face_rho;
      b(i, j, k) = boundary ? 1.0 : std::max(up / face_rho, 1e-6);
    });
  }
  const ConstView Fx = cv(flux_[0]), Fy = cv(flux_[1]), Fz = g.dim == 3 ? cv(flux_[2]) : ConstView{};
  const View a = sv.work["a"].view(), f = sv.work["rhs"].view();
  const int olo = opt_.outlet_lo, ohi = opt_.outlet_hi;
  double inv_h2 = 0;
  for (int d = 0; d < g.dim; ++d) inv_h2 += 2.0 / (g.h[d] * g.h[d]);
  // A cell whose acoustic CFL c dt / h is below 0.05 is taken as if it were 0.05: there the
  // lagged pressure is already accurate and the correction's difference is 0.25 % of the
  // predicted compression at most, but the solves then take 4-13 MG-PCG iterations on the
  // 100 x 200 silo instead of 18-174 (nearly empty cells at 1 / (c^2 dt^2) ~ 1e7 / h^2 made
  // the coarse levels see the bed's free surface as a Dirichlet wall).
  const double acap = 100.0 * inv_h2;
  // The bulk stress's share of the stiffness dP/drho the correction uses [m^2/s^2]; the rest is c^2.
  const auto bulk_share = [=](int i, int j, int k) {
    return (zeta(i, j, k) + eta(i, j, k)) / (std::max(rho(i, j, k), floor) * dt);
  };
  parallel_for("granular_pressure_rhs", cell_box(g.n), [=](int i, int j, int k) {
    const double ce = c2(i, j, k) + bulk_share(i, j, k);
    a(i, j, k) = std::min(1.0 / (ce * dt * dt), acap);
    // An outlet face: dP = 0 outside, half a cell away (b = rho_up / rho_f = 1 there).
    if (j == 0 && i >= olo && i < ohi) a(i, j, k) += 2.0 * g.face_area(1, i, 0, k) / (g.h[1] * g.cell_volume(i, j, k));
    f(i, j, k) = -net_outflow(g, Fx, Fy, Fz, i, j, k) / (g.cell_volume(i, j, k) * dt);
    dP(i, j, k) = 0.0;
  });
  sv.set(*sv.pressure, open_cells());
  // The solve also stops once the density error it leaves, |r| dt^2 per step (rms), is below
  // 1e-9 rho_cp: far below anything the mass balance resolves.
  sv.pressure->set_absolute_tolerance(1e-9 * opt_.material.rho_cp / (dt * dt) * sqrt_volume_);
  track(sv.pressure->solve(dP, f));
  fill_ghosts(dP, g, bc_, FieldRole::scalar);
  for (int d = 0; d < g.dim; ++d) {
    const int di = d == 0, dj = d == 1, dk = d == 2;
    const View U = vw(faces_next_[std::size_t(d)]);
    const bool periodic = bc_.periodic(d);
    const int n = g.n[d];
    const double h = g.h[d];
    const ConstView rf = cv(field("rhof_" + xyz_name(d)));
    const ConstView m = open_cells();
    const bool masks = has_solid_;
    parallel_for("granular_face_correct", face_box(g.n, d), [=](int i, int j, int k) {
      const int fi = d == 0 ? i : d == 1 ? j : k;
      if (masks && (m(i - di, j - dj, k - dk) < 0.5 || m(i, j, k) < 0.5)) return;  // a solid's face stays closed
      if (d == 1 && fi == 0 && i >= olo && i < ohi) {
        U(i, j, k) = std::min(0.0, U(i, j, k) - dt * 2.0 * dP(i, 0, k) / (h * rf(i, 0, k)));
        return;
      }
      if (!periodic && (fi == 0 || fi == n)) return;
      U(i, j, k) -= dt * (dP(i, j, k) - dP(i - di, j - dj, k - dk)) / (h * rf(i, j, k));
    });
  }
  if (!correction_heats()) return;
  // The bulk stress's share of dP is (zeta + eta) / (rho dt) of the stiffness the solve used
  // (where the cap a <= acap stiffened a cell it stood for a larger dP/drho: the bulk part keeps
  // its size): its work on the corrected faces, -dP_bulk div U, less the eta (div U)^2 that
  // 2 eta kappa:kappa heats (BulkHeating).
  const ConstView Ux = cv(faces_next_[0]), Uy = cv(faces_next_[1]), Uz = g.dim == 3 ? cv(faces_next_[2]) : ConstView{};
  const View q = vw(field("bulk_heat"));
  const double ce_capped = 1.0 / (acap * dt * dt);
  parallel_for("granular_bulk_heat", cell_box(g.n), [=](int i, int j, int k) {
    const double bulk = bulk_share(i, j, k);
    const double div = net_outflow(g, Ux, Uy, Uz, i, j, k) / g.cell_volume(i, j, k);
    q(i, j, k) = bulk_stress_work(dP(i, j, k), div, std::max(c2(i, j, k) + bulk, ce_capped), bulk, eta(i, j, k));
  });
}

// rho' = rho - dt div(rho_up U) with the corrected faces; the candidate's bounds.
void GranularStepper::mass_update(double dt) {
  const Grid g = s_.grid();
  const ConstView rho = cv(field("rho"));
  mass_fluxes(faces_next_);
  const ConstView Fx = cv(flux_[0]), Fy = cv(flux_[1]), Fz = g.dim == 3 ? cv(flux_[2]) : ConstView{};
  const View rn = vw(field("rho__next"));
  parallel_for("granular_mass", cell_box(g.n), [=](int i, int j, int k) {
    rn(i, j, k) = rho(i, j, k) - dt * net_outflow(g, Fx, Fy, Fz, i, j, k) / g.cell_volume(i, j, k);
  });
  const ConstView r1 = rn;
  const Extreme lo = parallel_reduce("granular_rho_min", cell_box(g.n), Extreme{1e300, 0, 0, 0}, lower,
                                     [=](int i, int j, int k) { return Extreme{r1(i, j, k), i, j, k}; });
  const Extreme hi = parallel_reduce("granular_rho_max", cell_box(g.n), Extreme{-1e300, 0, 0, 0}, upper,
                                     [=](int i, int j, int k) { return Extreme{r1(i, j, k), i, j, k}; });
  const double rcp = opt_.material.rho_cp;
  // The fastest relative closing of the gap to close packing, (rho' - rho) / ((rho_cp - rho) dt).
  const double rate = parallel_reduce("granular_compaction", cell_box(g.n), 0.0, [](double x, double y) { return std::max(x, y); },
                                      [=](int i, int j, int k) {
                                        const double r0 = rho(i, j, k);
                                        return (r1(i, j, k) - r0) / ((rcp - r0) * dt);
                                      });
  stats_.rho_min = lo.v;
  stats_.rho_max = hi.v;
  closing_ = rate * dt;
  double out = 0.0;
  for (int i = opt_.outlet_lo; i < opt_.outlet_hi; ++i)
    for (int k = 0; k < g.n[2]; ++k) out -= dt * g.face_area(1, i, 0, k) * Fy(i, 0, k);
  stats_.outflow = out;
  char buf[320];
  if (!(hi.v < rcp)) {
    std::snprintf(buf, sizeof buf, "granular density reached close packing: rho = %.6g kg/m^3 >= rho_cp = %.6g at %s", hi.v, rcp,
                  cell_text(g, {hi.i, hi.j, hi.k}).c_str());
    problem_ = buf;
    if (opt_.pressure == GranularPressure::explicit_update)
      problem_ += " (the explicit granular pressure needs c dt < h and (zeta + eta) dt < rho h^2 / (2 dim); the semi-implicit granular pressure does not)";
    else
      problem_ += " (the linearised pressure step overshot: reduce time.cfl)";
  } else if (!(lo.v >= -1e-9 * opt_.rho_floor)) {  // (a cell emptied exactly may keep -1e-15: round-off, a void)
    std::snprintf(buf, sizeof buf, "granular density negative: rho = %.6g kg/m^3 at %s (the advective CFL was exceeded)", lo.v,
                  cell_text(g, {lo.i, lo.j, lo.k}).c_str());
    problem_ = buf;
  }
}

// c^2 := the chord (P(rho') - P(rho^n)) / (rho' - rho^n) where it exceeds the current stiffness
// (infinite where rho' reached rho_cp: that cell then takes no more mass this step).
void GranularStepper::chord_stiffness() {
  const Grid g = s_.grid();
  const granular::Material m = opt_.material;
  const ConstView rho = cv(field("rho")), rn = cv(field("rho__next")), T = cv(field("T"));
  const View c2 = vw(field("c2"));
  parallel_for("granular_chord", cell_box(g.n), [=](int i, int j, int k) {
    const double r0 = rho(i, j, k), r1 = rn(i, j, k), t = T(i, j, k);
    if (!(r1 > r0)) return;
    const double chord = (granular::pressure(m, r1, t) - granular::pressure(m, r0, t)) / (r1 - r0);
    if (chord > c2(i, j, k)) c2(i, j, k) = chord;
  });
}

// The cells take the mean pressure correction of their interior faces.
void GranularStepper::velocity_correction(double dt) {
  const Grid g = s_.grid();
  const ConstView dP = cv(field("dP"));
  for (int c = 0; c < nc_; ++c) {
    const ConstView vs = cv(vstar_[std::size_t(c)]);
    const View out = vw(vnext_[std::size_t(c)]);
    if (c >= g.dim || opt_.pressure == GranularPressure::explicit_update) {  // no correction
      parallel_for("granular_swirl_copy", cell_box(g.n), [=](int i, int j, int k) { out(i, j, k) = vs(i, j, k); });
      continue;
    }
    const int d = c, di = d == 0, dj = d == 1, dk = d == 2;
    const bool periodic = bc_.periodic(d);
    const int n = g.n[d];
    const double h = g.h[d];
    const ConstView rf = cv(field("rhof_" + xyz_name(d)));
    const int olo = opt_.outlet_lo, ohi = opt_.outlet_hi;
    const ConstView m = open_cells();
    const bool masks = has_solid_;
    parallel_for("granular_velocity_correct", cell_box(g.n), [=](int i, int j, int k) {
      const int cc[3] = {i, j, k};
      // Mass-weighted like the cells' accelerations (properties()): sum grad dP / sum rho_f.
      double sum = 0.0, mass = 0.0;
      for (int side = 0; side < 2; ++side) {
        const int f = cc[d] + side;
        if (d == 1 && f == 0 && i >= olo && i < ohi) {  // the outlet: dP = 0 half a cell below
          sum += 2.0 * dP(i, 0, k) / h;
          mass += rf(i, 0, k);
          continue;
        }
        if (!periodic && (f == 0 || f == n)) continue;
        const int li = side ? i : i - di, lj = side ? j : j - dj, lk = side ? k : k - dk;
        if (masks && (m(li, lj, lk) < 0.5 || m(li + di, lj + dj, lk + dk) < 0.5)) continue;
        sum += (dP(li + di, lj + dj, lk + dk) - dP(li, lj, lk)) / h;
        mass += rf(li + di, lj + dj, lk + dk);
      }
      out(i, j, k) = vs(i, j, k) - (mass > 0 ? dt * sum / mass : 0.0);
    });
  }
  // The predictor moved the momentum by the last step's mass fluxes (the step's own were not
  // known yet); the mass has now moved by the step's own, F^{n+1}. Its transport acceleration
  // transport_lag / moved is swapped for theirs, transport_new / rho^{n+1}, so that the velocity
  // is carried by the fluxes that carry the mass (at the flow's speed: tests/
  // test_granular_transport.cpp, the accelerating stream). The swap is explicit, after the
  // implicit solve and a coupled model's drag pair: where viscosity, walls or the drag damped the
  // lagged transport's effect on v*, the swap still removes all of it, so the two agree only as
  // far as the fluxes do (in a steady flow the swap is ~0). The new transport's weight on the
  // entering velocities is capped at 1 (as the temperature's), which bounds it where the mass
  // that stays, rho^n - dt sum_out w, would be negative.
  const ConstView rn = cv(field("rho__next"));
  {
    // flux_ holds the mass update's F^{n+1} (mass_update's, nothing has written it since).
    const ConstView F[3] = {cv(flux_[0]), cv(flux_[1]), g.dim == 3 ? cv(flux_[2]) : ConstView{}};
    const ConstView moved = cv(field("moved"));
    const double floor = opt_.rho_floor;
    const Reconstruction recon = opt_.momentum_transport;
    const ConstView r0 = cv(field("rho"));
    // The transport's own kinetic energy change (the ledger of the header), component by
    // component: v^n carried alone to v~ = v^n + dt transport_new / rho^{n+1}.
    double carried = 0.0;
    for (int c = 0; c < nc_; ++c) {
      const ConstView vn = cv(vel_[std::size_t(c)]), lag = cv(field("transport_" + std::to_string(c)));
      const View out = vw(vnext_[std::size_t(c)]);
      carried += parallel_reduce("granular_transport_swap", cell_box(g.n), 0.0, [](double a, double b) { return a + b; },
                                 [=](int i, int j, int k) {
                                   const Inflow in = upwind_inflow(g, F, vn, i, j, k);
                                   const double r1 = std::max(rn(i, j, k), floor), m = moved(i, j, k);
                                   const double cap = dt * in.rate > r1 ? r1 / (dt * in.rate) : 1.0;
                                   const double now = cap * (in.carried + transport_correction(recon, g, F, vn, i, j, k) - in.rate * vn(i, j, k));
                                   out(i, j, k) += dt * (now / r1 - (m > 0.0 ? lag(i, j, k) / m : 0.0));
                                   const double v0 = vn(i, j, k), v1 = v0 + dt * now / r1;
                                   return 0.5 * (rn(i, j, k) * v1 * v1 - r0(i, j, k) * v0 * v0) * g.cell_volume(i, j, k);
                                 });
    }
    stats_.transport_energy = carried;
  }
  // A cell without grains has no velocity of its own (left alone it would fall forever and set
  // the CFL): a void cell's velocity is 0. Grains arriving bring theirs by the upwind inflow.
  const double void_rho = 1e-9 * opt_.rho_floor;
  for (int c = 0; c < nc_; ++c) {
    const View out = vw(vnext_[std::size_t(c)]);
    parallel_for("granular_void_velocity", cell_box(g.n), [=](int i, int j, int k) {
      if (rn(i, j, k) < void_rho) out(i, j, k) = 0.0;
    });
  }
  impose_solid(vnext_);
}

// The temperature step (see the header): one Helmholtz solve for T'.
void GranularStepper::temperature(double dt) {
  const profile::Scope scope("granular: temperature (solve)");
  const Grid g = s_.grid();
  fill_state_ghosts(field("rho__next"), field("T"), vnext_);
  properties(field("rho__next"), field("T"));
  const granular::Material m = opt_.material;
  const ConstView rho = cv(field("rho__next")), T = cv(field("T")), P = cv(field("P")), eta = cv(field("eta")),
                  zeta = cv(field("zeta")), lam = cv(field("lambda"));
  const ConstView Fx = cv(flux_[0]), Fy = cv(flux_[1]), Fz = g.dim == 3 ? cv(flux_[2]) : ConstView{};
  const ConstView Ux = cv(faces_next_[0]), Uy = cv(faces_next_[1]), Uz = g.dim == 3 ? cv(faces_next_[2]) : ConstView{};
  const ConstView v0 = cv(vnext_[0]), v1 = cv(vnext_[1]), v2 = nc_ > 2 ? cv(vnext_[2]) : ConstView{};
  const int nc = nc_;
  const double floor = opt_.rho_floor, Tf = opt_.T_floor;
  const bool implicit = opt_.dissipation == GranularDissipation::implicit_exponential;
  const bool faces_heat = opt_.heating == GranularHeating::momentum_faces;
  const bool seed_heating = opt_.partly_empty_heating == PartlyEmptyHeating::seed;
  const bool work_heats = correction_heats();
  const ConstView bulk_heat = work_heats ? cv(field("bulk_heat")) : ConstView{};
  const viscous::FaceMu mu{cv(field("eta_x")), cv(field("eta_y")), g.dim == 3 ? cv(field("eta_z")) : ConstView{}};
  // An extra decay rate of T [1/s] a coupled model supplies (a liquid damping the fluctuations),
  // or none.
  const bool damped = !temperature_sink_.empty();
  const ConstView sink = damped ? cv(temperature_sink_) : ConstView{};
  auto damp = [=](int i, int j, int k) { return damped ? sink(i, j, k) : 0.0; };
  Solvers& sv = *solvers_;
  for (int d = 0; d < g.dim; ++d) {
    const int di = d == 0, dj = d == 1, dk = d == 2;
    const View b = sv.b(d);
    // The harmonic mean: the series conductance of the two half cells, so that no heat flows
    // into a cell without grains (lambda = 0 there).
    parallel_for("granular_conduction_b", face_box(g.n, d), [=](int i, int j, int k) {
      const double l = lam(i - di, j - dj, k - dk), r = lam(i, j, k);
      b(i, j, k) = l + r > 0 ? (2.0 / 3.0) * 2.0 * l * r / (l + r) : 0.0;
    });
  }
  const View a = sv.work["a"].view(), f = sv.work["rhs"].view(), out = vw(field("T__next"));
  const View carried = sv.work["T_carried"].view(), heat_of = sv.work["heat"].view(), eps_share = sv.work["eps_share"].view(),
             exp_share = sv.work["expansion_share"].view();
  const double void_rho = 1e-9 * floor;
  parallel_for("granular_temperature_rhs", cell_box(g.n), [=](int i, int j, int k) {
    // The heat capacity is the true rho (the sources and conductivity of a partly empty cell
    // are scaled by its fill, so per unit mass they stay finite); a cell without grains holds
    // no heat and sits at T_floor.
    const double V = g.cell_volume(i, j, k), rc = rho(i, j, k);
    if (rc < void_rho) {
      a(i, j, k) = 1.0;
      f(i, j, k) = Tf;
      out(i, j, k) = Tf;
      carried(i, j, k) = Tf;
      heat_of(i, j, k) = 0.0;
      eps_share(i, j, k) = 0.0;
      exp_share(i, j, k) = 0.0;
      return;
    }
    // T carried by the step's mass fluxes, explicit upwind and conservative: rho^{n+1} T~ =
    // (rho^n - dt leaving) T^n + dt carried, with rho^{n+1} = rho^n - dt leaving + dt rate (the
    // mass update's own fluxes), a convex combination of T^n and the entering T. (With T^n's
    // own cell implicit on the inflow side, T moved at 1 / (1 + CFL) of the beads' speed.)
    const ConstView F[3] = {Fx, Fy, Fz};
    const Inflow in = upwind_inflow(g, F, T, i, j, k);
    const double entering = std::min(1.0, dt * in.rate / rc);
    const double t = (1.0 - entering) * T(i, j, k) + (in.rate > 0.0 ? entering * in.carried / in.rate : 0.0);
    // Strain rate of the new velocity (central differences), divergence of the new faces.
    double gr[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    const ConstView vel[3] = {v0, v1, v2};
    for (int c = 0; c < nc; ++c)
      for (int d = 0; d < g.dim; ++d) {
        const int di = d == 0, dj = d == 1, dk = d == 2;
        gr[c][d] = (vel[c](i + di, j + dj, k + dk) - vel[c](i - di, j - dj, k - dk)) / (2.0 * g.h[d]);
      }
    strain::Invariants inv;
    if (g.axisymmetric()) {
      const double r = g.centre(0, i);
      inv = strain::axisymmetric(gr, v0(i, j, k) / r, nc > 2 ? v2(i, j, k) / r : 0.0);
    } else {
      inv = strain::cartesian(gr);
    }
    const double div = net_outflow(g, Ux, Uy, Uz, i, j, k) / V;
    const double p = P(i, j, k);
    // momentum_faces: the eta |grad v|^2 part of 2 eta kappa:kappa (the hoop terms u^2 / r^2 are
    // the same in both) replaced by the faces' share of the viscous operator's dissipation.
    double lap_fix = 0.0;
    if (faces_heat) {
      double central = 0.0, faces = 0.0;
      for (int c = 0; c < nc; ++c)
        for (int d = 0; d < g.dim; ++d) central += gr[c][d] * gr[c][d];
      for (int d = 0; d < g.dim; ++d) {
        const int di = d == 0, dj = d == 1, dk = d == 2;
        const double klo = 0.5 * g.face_area(d, i, j, k) * mu[d](i, j, k) / g.h[d];
        const double khi = 0.5 * g.face_area(d, i + di, j + dj, k + dk) * mu[d](i + di, j + dj, k + dk) / g.h[d];
        for (int c = 0; c < nc; ++c) {
          const double dl = vel[c](i, j, k) - vel[c](i - di, j - dj, k - dk), dh = vel[c](i + di, j + dj, k + dk) - vel[c](i, j, k);
          faces += klo * dl * dl + khi * dh * dh;
        }
      }
      lap_fix = faces / V - eta(i, j, k) * central;
    }
    // A partly empty cell moves with the inertia rho_floor > rho (predictor, pressure): the
    // kinetic energy its stresses take is rho / rho_floor of what the full rates say, and so is
    // the heat (without the factor the dust above a bed gained energy from nothing), unless the
    // options take the seed's heating (PartlyEmptyHeating).
    const double fill = seed_heating ? 1.0 : std::min(1.0, rc / floor);
    const double bulk = work_heats ? bulk_heat(i, j, k) : zeta(i, j, k) * div * div;
    const double source = fill * (2.0 / 3.0) * (2.0 * eta(i, j, k) * inv.kk + lap_fix + bulk + (div < 0 ? -p * div : 0.0));
    const double heat = std::max(0.0, source);
    // The expansion's work and a negative heating (BulkHeating) as rates [1/s] on T, scaled as the heat.
    const double expansion = ((div > 0 ? fill * (2.0 / 3.0) * p * div : 0.0) + (work_heats ? heat - source : 0.0)) / (rc * t);
    const double eps_n = granular::transport(m, rho(i, j, k), t).eps;
    if (implicit) {
      // The mid-step temperature of the cell's own balance dT/dt = S / rho - eps T over dt / 2
      // (with eps frozen): exact for constant eps, and T itself in a steady state, so that
      // steady states do not depend on dt.
      const double rate = eps_n + expansion + damp(i, j, k);
      const double phi_half = rate * dt > 1e-300 ? -std::expm1(-0.5 * rate * dt) / rate : 0.5 * dt;
      // Heating only adds, so the exact cooling of the cell alone over dt / 2 bounds it from below:
      // where eps dt >> 1 the linear estimate falls to ~0 and eps(T_mid) with it (a step that
      // barely cooled); the bound keeps such steps cooling (too slowly still: docs/granular.md).
      const double t_mid = std::max({t * (1.0 - rate * phi_half) + phi_half * heat / rc,
                                     granular::homogeneous_cooling_temperature(m, rho(i, j, k), t, 0.5 * dt), Tf});
      const double eps_mid = granular::transport(m, rho(i, j, k), t_mid).eps;
      const double eps = eps_mid + expansion + damp(i, j, k);
      const double x = eps * dt, q = exp_factor(x);
      a(i, j, k) = rc * q / dt;
      f(i, j, k) = rc * t * (q - x) / dt + heat;
      eps_share(i, j, k) = eps > 0 ? eps_mid / eps : 0.0;
      exp_share(i, j, k) = eps > 0 ? expansion / eps : 0.0;
    } else {
      const double rate = eps_n + expansion + damp(i, j, k);
      a(i, j, k) = rc / dt;
      f(i, j, k) = rc * t / dt - rc * rate * t + heat;
      eps_share(i, j, k) = rate > 0 ? eps_n / rate : 0.0;
      exp_share(i, j, k) = rate > 0 ? expansion / rate : 0.0;
    }
    out(i, j, k) = t;
    carried(i, j, k) = t;
    heat_of(i, j, k) = heat;
  });
  sv.set(*sv.temperature, open_cells());
  track(sv.temperature->solve(out, f));
  const ConstView Tn = out;
  // The positivity is judged on the fluctuation energy rho T': the solve's tolerance is on the
  // balance of rho T, so in a cell that beads are just entering (rho a millionth of the floor,
  // its coefficients as small) T' is that much less accurate, and a T' of -5e-6 m^2/s^2 there is
  // round-off of no energy (the floor then raises it, booked), not a failure. One pass: the least
  // rho T' and the largest rho T^n.
  struct Bounds {
    Extreme rhoT;
    double rhoT_max;
  };
  const Bounds b = parallel_reduce(
      "granular_T_bounds", cell_box(g.n), Bounds{Extreme{1e300, 0, 0, 0}, 0.0},
      [](Bounds x, const Bounds& y) { return Bounds{lower(x.rhoT, y.rhoT), std::max(x.rhoT_max, y.rhoT_max)}; },
      [=](int i, int j, int k) {
        const double r = rho(i, j, k);
        return Bounds{Extreme{r * Tn(i, j, k), i, j, k}, r * T(i, j, k)};
      });
  const Extreme lo_energy = b.rhoT;
  const double rhoT_max = b.rhoT_max;
  // The implicit step is positive up to the solver's tolerance; anything below that is a failure.
  if (!(lo_energy.v >= -1e-6 * rhoT_max)) {
    char buf[320];
    const int ci = lo_energy.i, cj = lo_energy.j, ck = lo_energy.k;
    const double eps = granular::transport(m, rho(ci, cj, ck), T(ci, cj, ck)).eps;
    std::snprintf(buf, sizeof buf, "granular temperature negative: T = %.6g m^2/s^2 (rho = %.4g kg/m^3) at %s, where eps dt = %.3g%s",
                  Tn(ci, cj, ck), rho(ci, cj, ck), cell_text(g, {ci, cj, ck}).c_str(), eps * dt,
                  implicit ? "" : " (explicit dissipation needs eps dt < 1; the implicit dissipation does not)");
    problem_ = buf;
    return;
  }
  // The ledger, then the floor, in one pass: the removal of each cell is what its heating and
  // conduction brought minus what its thermal energy gained (a T' - f is the conduction the solve
  // balanced), before the floor raises T'.
  const ConstView A = a, F = f, Tc = carried, H = heat_of, Se = eps_share, Sx = exp_share;
  const ConstView open = open_cells();
  const bool masks = has_solid_;
  const double h15 = 1.5 * dt;
  const bool scaled = opt_.partly_empty_heating == PartlyEmptyHeating::fill_scaled;
  const TemperatureLedger sums = parallel_reduce(
      "granular_temperature_ledger", cell_box(g.n), TemperatureLedger{},
      [](TemperatureLedger x, const TemperatureLedger& y) {
        x.heated += y.heated;
        x.dissipated += y.dissipated;
        x.expanded += y.expanded;
        x.sunk += y.sunk;
        x.floor_added += y.floor_added;
        x.withheld += y.withheld;
        return x;
      },
      [=](int i, int j, int k) {
        TemperatureLedger e;
        const double rc = rho(i, j, k), t1 = Tn(i, j, k);
        out(i, j, k) = std::max(t1, Tf);
        if (rc < void_rho || (masks && open(i, j, k) < 0.5)) return e;
        const double V = g.cell_volume(i, j, k);
        const double removed = H(i, j, k) + (A(i, j, k) * t1 - F(i, j, k)) - rc * (t1 - Tc(i, j, k)) / dt;
        e.heated = h15 * H(i, j, k) * V;
        e.dissipated = h15 * removed * Se(i, j, k) * V;
        e.expanded = h15 * removed * Sx(i, j, k) * V;
        e.sunk = h15 * removed * (1.0 - Se(i, j, k) - Sx(i, j, k)) * V;
        e.floor_added = t1 < Tf ? 1.5 * rc * (Tf - t1) * V : 0.0;
        // The heat the fill scaling kept from a partly empty cell: (1 - fill) of the unscaled
        // heating, which is H / fill (the clip at 0 commutes with fill > 0).
        const double fill = std::min(1.0, rc / floor);
        if (scaled && fill < 1.0) e.withheld = h15 * H(i, j, k) * (1.0 - fill) / fill * V;
        return e;
      });
  stats_.temperature = sums;
}

void GranularStepper::commit() {
  for (std::size_t q = 0; q < state_.size(); ++q) s_.swap(state_[q], next_[q]);
  update_pressure();
}

double GranularStepper::stable_dt(double cfl, std::string& limit) const {
  const Grid g = s_.grid();
  const ConstView Ux = cv(faces_[0]), Uy = cv(faces_[1]), Uz = g.dim == 3 ? cv(faces_[2]) : ConstView{};
  const ConstView v0 = cv(vel_[0]), v1 = cv(vel_[1]), v2 = g.dim == 3 ? cv(vel_[2]) : ConstView{};
  const ConstView rho = cv(field("rho"));
  const double void_rho = 1e-9 * opt_.rho_floor;
  // The fastest crossing rate |v| / h of a cell holding grains, from its faces and itself (a void
  // cell's faces carry no mass, and the density's positivity is all the CFL protects).
  const double rate = parallel_reduce("granular_cfl", cell_box(g.n), 0.0, [](double x, double y) { return std::max(x, y); },
                                      [=](int i, int j, int k) {
                                        if (rho(i, j, k) < void_rho) return 0.0;
                                        double r = std::max(std::fabs(Ux(i, j, k)), std::fabs(Ux(i + 1, j, k))) / g.h[0] +
                                                   std::max(std::fabs(Uy(i, j, k)), std::fabs(Uy(i, j + 1, k))) / g.h[1];
                                        r = std::max(r, std::fabs(v0(i, j, k)) / g.h[0] + std::fabs(v1(i, j, k)) / g.h[1]);
                                        if (g.dim == 3)
                                          r += std::max({std::fabs(Uz(i, j, k)), std::fabs(Uz(i, j, k + 1)), std::fabs(v2(i, j, k))}) / g.h[2];
                                        return r;
                                      });
  double dt = rate > 0 ? cfl / rate : std::numeric_limits<double>::infinity();
  limit = "advective CFL";
  if (opt_.pressure == GranularPressure::explicit_update) {
    const granular::Material m = opt_.material;
    const ConstView T = cv(field("T"));
    double hmin = g.h[0];
    for (int d = 1; d < g.dim; ++d) hmin = std::min(hmin, g.h[d]);
    const double c2 = parallel_reduce("granular_sound", cell_box(g.n), 0.0, [](double x, double y) { return std::max(x, y); },
                                      [=](int i, int j, int k) { return granular::pressure_density_derivative(m, rho(i, j, k), T(i, j, k)); });
    if (c2 > 0 && cfl * hmin / std::sqrt(c2) < dt) {
      dt = cfl * hmin / std::sqrt(c2);
      limit = "acoustic CFL";
    }
    // And the lagged bulk stress: explicit diffusion of the compression, (zeta + eta) dt < rho h^2 / (2 dim).
    const double floor = opt_.rho_floor;
    const int dim = g.dim;
    const double nu = parallel_reduce("granular_bulk_nu", cell_box(g.n), 0.0, [](double x, double y) { return std::max(x, y); },
                                      [=](int i, int j, int k) {
                                        const granular::Transport tr = granular::transport(m, rho(i, j, k), T(i, j, k));
                                        const double fill = std::min(1.0, rho(i, j, k) / floor);
                                        return fill * (tr.zeta + tr.eta) / std::max(rho(i, j, k), floor);
                                      });
    if (nu > 0 && cfl * hmin * hmin / (2 * dim * nu) < dt) {
      dt = cfl * hmin * hmin / (2 * dim * nu);
      limit = "explicit bulk viscosity";
    }
  }
  return dt;
}

}  // namespace slurry
