#include "solvers/mill_stepper.hpp"

#include <array>
#include <cmath>
#include <utility>
#include <vector>
#include <cstdio>
#include <stdexcept>

#include "core/parallel.hpp"
#include "core/profile.hpp"
#include "kernels/advection_kernels.hpp"
#include "kernels/divergence.hpp"
#include "kernels/drag_exchange.hpp"
#include "kernels/mixture.hpp"

namespace slurry {

MillStepper::MillStepper(FieldStore& store, const BoundarySet& fluid_bc, NsStepper& fluid, GranularStepper& beads,
                         MillCouplingOptions options)
    : s_(store), bc_(fluid_bc), fluid_(fluid), beads_(beads), opt_(std::move(options)) {
  const Grid& g = s_.grid();
  if (fluid_.components() != beads_.components())
    throw std::invalid_argument("mill: the fluid and the beads need the same velocity components (both with swirl or neither)");
  if (!(opt_.bead_density > 0) || !(opt_.bead_diameter > 0))
    throw std::invalid_argument("mill: the bead density and diameter must be positive");
  if (opt_.bead_density < beads_.options().material.rho_cp)
    throw std::invalid_argument("mill: the beads' close packing rho_cp exceeds their own density (a bead fraction above 1)");
  nc_ = fluid_.components();
  const char* xyz = "xyz";
  for (const auto& [n, unit] : std::vector<std::pair<const char*, const char*>>{
           {"beta", "kg/(m^3 s)"}, {"drag_power", "W/m^3"}, {"gamma_f", "1"}, {"gamma_s", "1"}, {"lock", "1"}})
    s_.add(field(n), unit);
  if (opt_.fluctuation_damping) s_.add(field("T_damping"), "1/s");  // (a field that is off is not allocated)
  for (int c = 0; c < nc_; ++c) {
    vpred_.push_back(field("vpred_") + std::to_string(c));
    upre_.push_back(field("upre_") + std::to_string(c));
    s_.add(vpred_.back(), "m/s");
    s_.add(upre_.back(), "m/s");
  }
  for (int d = 0; d < g.dim; ++d) {
    factor_.push_back(field("factor_") + xyz[d]);
    for (double& v : s_.add(factor_.back(), "1").storage()) v = 1.0;
  }
  for (double& v : s_[field("gamma_f")].storage()) v = 1.0;
  if (opt_.implicit) fluid_.set_projection_factor(factor_, field("gamma_f"));
  if (opt_.fluctuation_damping) beads_.set_temperature_sink(field("T_damping"));
  if (opt_.buoyancy) {
    for (int d = 0; d < g.dim; ++d) {
      buoyancy_.push_back(field("buoyancy_") + xyz[d]);
      s_.add(buoyancy_.back(), "m/s^2");
    }
    beads_.set_face_acceleration(buoyancy_);
  }
  if (opt_.displaced_volume) {
    s_.add(field("displacement"), "1/s");
    fluid_.set_projection_source(field("displacement"));
  }
  fluid_.set_stage_hook([this](const std::vector<std::string>& predicted, double dt, bool last) { exchange(predicted, dt, last); });
}

MillStepper::~MillStepper() { fluid_.set_stage_hook(nullptr); }

double MillStepper::fluid_density(int i, int j, int k) const {
  return fluid_.options().two_fluid ? s_[fluid_.field("rho")].cview()(i, j, k) : fluid_.options().rho;
}

double MillStepper::stable_dt(double cfl, std::string& limit) const {
  const StableDt f = fluid_.stable_dt(cfl);
  std::string bl;
  const double b = beads_.stable_dt(cfl, bl);
  if (b < f.dt) {
    limit = "beads: " + bl;
    return b;
  }
  limit = std::string("fluid: ") + f.limit;
  return f.dt;
}

// beta, gamma_f and gamma_s per cell from the state, and the face factors of the projection.
void MillStepper::drag_coefficients(double dt) {
  const Grid g = s_.grid();
  const bool two = fluid_.options().two_fluid;
  const ConstView rf = two ? s_[fluid_.field("rho")].cview() : ConstView{}, mf = two ? s_[fluid_.field("mu")].cview() : ConstView{};
  const double rho_f1 = fluid_.options().rho, mu_f1 = fluid_.options().mu;
  const ConstView rb = s_[beads_.field("rho")].cview();
  const ConstView open = open_cells();
  const bool masks = open.p != nullptr;
  ConstView u[3], v[3];
  for (int c = 0; c < nc_; ++c) {
    u[c] = s_[fluid_.velocity()[std::size_t(c)]].cview();
    v[c] = s_[beads_.velocity()[std::size_t(c)]].cview();
  }
  const int nc = nc_;
  const bead_drag::Law law = opt_.law;
  const double rho_bead = opt_.bead_density, d = opt_.bead_diameter;
  const bool implicit = opt_.implicit;
  const View beta = s_[field("beta")].view(), gf = s_[field("gamma_f")].view(), gs = s_[field("gamma_s")].view();
  const bool damp = opt_.fluctuation_damping;
  const View power = s_[field("drag_power")].view(), lock = s_[field("lock")].view(),
             damping = damp ? s_[field("T_damping")].view() : View{};
  parallel_for("mill_drag_coefficients", cell_box(g.n), [=](int i, int j, int k) {
    if (masks && open(i, j, k) < 0.5) {
      lock(i, j, k) = 0.0;
      if (damp) damping(i, j, k) = 0.0;
      beta(i, j, k) = 0.0;
      power(i, j, k) = 0.0;
      gf(i, j, k) = 1.0;
      gs(i, j, k) = 0.0;
      return;
    }
    double w2 = 0.0;
    for (int c = 0; c < nc; ++c) w2 += (u[c](i, j, k) - v[c](i, j, k)) * (u[c](i, j, k) - v[c](i, j, k));
    const double rho_f = two ? rf(i, j, k) : rho_f1, mu_f = two ? mf(i, j, k) : mu_f1;
    const double b = bead_drag::beta(law, rb(i, j, k) / rho_bead, rho_f, mu_f, d, std::sqrt(w2));
    beta(i, j, k) = b;
    power(i, j, k) = b * w2;
    // How far the drag locks the slip over the step, 1 - exp(-k dt), k = beta (1/rho_b + 1/rho_f).
    const double ms = rb(i, j, k);
    lock(i, j, k) = ms > 0.0 ? -std::expm1(-b * dt * (1.0 / ms + 1.0 / rho_f)) : 0.0;
    // beta is proportional to rho_b, so 2 beta / rho_b stays finite as the beads thin out.
    if (damp) damping(i, j, k) = ms > 0.0 ? 2.0 * b / ms : 0.0;
    const drag::Response q = implicit ? drag::fluid_force_response(rb(i, j, k), rho_f, b, dt) : drag::Response{1.0, 0.0};
    gf(i, j, k) = q.fluid;
    gs(i, j, k) = q.solid;
  });
  if (!implicit) {
    struct Worst {
      double v;
      int i, j, k;
    };
    const Worst w = parallel_reduce(
        "mill_explicit_bound", cell_box(g.n), Worst{0.0, 0, 0, 0}, [](Worst a, Worst b) { return b.v > a.v ? b : a; },
        [=](int i, int j, int k) {
          const double ms = rb(i, j, k), rho_f = two ? rf(i, j, k) : rho_f1;
          return Worst{ms > 0.0 ? beta(i, j, k) * dt * (1.0 / ms + 1.0 / rho_f) : 0.0, i, j, k};
        });
    explicit_bound_ = w.v;
    bound_cell_[0] = w.i;
    bound_cell_[1] = w.j;
    bound_cell_[2] = w.k;
    return;
  }
  // The face factor: the two cells' gamma_f weighted by their fluid's density (a wall's or a
  // solid's face: the open cell's; across a periodic seam the far cell). With the faces' velocities
  // the same mass-weighted means (NsStepper::face_velocities), that bounds the projections' loop
  // by the factored coefficient (docs/ns.md, the face velocities of two fluids); the plain mean
  // bounded it only by twice that.
  const ConstView gfc = gf;
  const ConstView rfc = rf;
  for (int dd = 0; dd < g.dim; ++dd) {
    const View fac = s_[factor_[std::size_t(dd)]].view();
    const bool periodic = bc_.periodic(dd);
    const int n = g.n[dd];
    parallel_for("mill_projection_factor", face_box(g.n, dd), [=](int i, int j, int k) {
      int lo[3] = {i, j, k}, hi[3] = {i, j, k};
      lo[dd] -= 1;
      if (periodic) {
        if (lo[dd] < 0) lo[dd] = n - 1;
        if (hi[dd] >= n) hi[dd] = 0;
      }
      const bool lo_in = lo[dd] >= 0 && (!masks || open(lo[0], lo[1], lo[2]) > 0.5);
      const bool hi_in = hi[dd] < n && (!masks || open(hi[0], hi[1], hi[2]) > 0.5);
      const double a = lo_in ? gfc(lo[0], lo[1], lo[2]) : 0.0, b = hi_in ? gfc(hi[0], hi[1], hi[2]) : 0.0;
      const double wa = two && lo_in ? rfc(lo[0], lo[1], lo[2]) : 1.0, wb = two && hi_in ? rfc(hi[0], hi[1], hi[2]) : 1.0;
      fac(i, j, k) = lo_in && hi_in ? mixture::face_mass_mean(wa, a, wb, b) : lo_in ? a : hi_in ? b : 1.0;
    });
  }
}

void MillStepper::update_fields() {
  drag_coefficients(1.0);
  buoyancy();
  // (The displacement field keeps the last step's source, the divergence of the state's faces:
  // the next step computes its own from the same state.)
}

ConstView MillStepper::open_cells() const {
  return s_.has(fluid_.field("fluid")) ? s_[fluid_.field("fluid")].cview() : ConstView{};
}

// S = -div(phi_b (v - u)) per open cell from the state's face velocities (see the option).
void MillStepper::displacement() {
  if (!opt_.displaced_volume) return;
  const Grid g = s_.grid();
  const ConstView rb = s_[beads_.field("rho")].cview();
  const ConstView open = open_cells();
  const bool masks = open.p != nullptr;
  const double inv_bead = 1.0 / opt_.bead_density;
  const char* xyz = "xyz";
  ConstView V[3], U[3];
  bool periodic[3] = {false, false, false}, outlet[6] = {};
  for (int d = 0; d < g.dim; ++d) {
    V[d] = s_[beads_.field(std::string("U_") + xyz[d])].cview();
    U[d] = s_[fluid_.field(std::string("U_adv_") + xyz[d])].cview();
    periodic[d] = bc_.periodic(d);
    outlet[2 * d] = bc_.face[std::size_t(2 * d)].type == BcType::outflow;
    outlet[2 * d + 1] = bc_.face[std::size_t(2 * d + 1)].type == BcType::outflow;
  }
  const int dim = g.dim;
  const View S = s_[field("displacement")].view();
  parallel_for("mill_displacement", cell_box(g.n), [=](int i, int j, int k) {
    if (masks && open(i, j, k) < 0.5) {
      S(i, j, k) = 0.0;
      return;
    }
    // The bead volume slipping through the low face of cell c along d [m/s], A times a volume flux.
    auto slip = [&](int d, int ci, int cj, int ck) {
      const int c[3] = {ci, cj, ck}, n = g.n[d], f = c[d];
      int lo[3] = {ci, cj, ck}, hi[3] = {ci, cj, ck};
      lo[d] -= 1;
      if (periodic[d]) {
        if (lo[d] < 0) lo[d] = n - 1;
        if (hi[d] >= n) hi[d] = 0;
      } else if (f == 0 || f == n) {
        // An outlet passes the fluid and holds the beads: phi_b (0 - U) with the inside's
        // fraction, whichever way the fluid crosses; nothing slips through a wall or the feed.
        if (!outlet[2 * d + (f == n)]) return 0.0;
        return -U[d](ci, cj, ck) * rb(f == 0 ? hi[0] : lo[0], f == 0 ? hi[1] : lo[1], f == 0 ? hi[2] : lo[2]) * inv_bead;
      }
      if (masks && (open(lo[0], lo[1], lo[2]) < 0.5 || open(hi[0], hi[1], hi[2]) < 0.5)) return 0.0;
      const double rl = rb(lo[0], lo[1], lo[2]), rh = rb(hi[0], hi[1], hi[2]);
      return (upwind_flux(V[d](ci, cj, ck), rl, rh) - upwind_flux(U[d](ci, cj, ck), rl, rh)) * inv_bead;
    };
    double out = 0.0;
    for (int d = 0; d < dim; ++d) {
      const int di = d == 0, dj = d == 1, dk = d == 2;
      out += g.face_area(d, i + di, j + dj, k + dk) * slip(d, i + di, j + dj, k + dk) - g.face_area(d, i, j, k) * slip(d, i, j, k);
    }
    S(i, j, k) = -out / g.cell_volume(i, j, k);
  });
}

// The pressure's work on the displaced volume over the step just taken [J]: dt times the sum of
// (p^{n+1} + rho Phi) S V, the candidate pressure (the one the step's projections imposed) with
// the step's source, Phi = -g.x the potential per unit mass. On faces U^{n+1} whose pressure
// force were the face gradient of p^{n+1}, with sum_f A_f U_f = V S, summation by parts makes
// that the pressure's and gravity's work, less what the outlets' pressure does through them (U = 0
// on the walls; the mill's energy_out books p_b U A on an outlet); the scheme's
// approximate projection (the lagged cell gradient, the beads' share of it) and the VOF's
// density of the added liquid agree with it to its order, not to round-off. The kinetic energy
// the source's mass carries, 1/2 rho |u|^2 S, is the fluid's transport's (its ledger books it).
// The liquid the step's VOF adds through the divergence of the state's faces U_adv (which the
// last step's projection gave the divergence S) [m^3]: its sweeps' correction term keeps a cell
// whose alpha^n > 1/2 full, dt times the cell's net outflow (solvers/vof_advection.hpp).
double MillStepper::displaced_liquid(double dt) const {
  if (!opt_.displaced_volume || !fluid_.options().two_fluid) return 0.0;  // (one fluid: no VOF, no books)
  const Grid g = s_.grid();
  const ConstView alpha = s_[fluid_.field("alpha")].cview();
  const ConstView open = open_cells();
  const bool masks = open.p != nullptr;
  const char* xyz = "xyz";
  ConstView U[3];
  for (int d = 0; d < g.dim; ++d) U[d] = s_[fluid_.field(std::string("U_adv_") + xyz[d])].cview();
  return dt * parallel_reduce("mill_displaced_liquid", cell_box(g.n), 0.0, [](double a, double b) { return a + b; },
                              [=](int i, int j, int k) {
                                if ((masks && open(i, j, k) < 0.5) || !(alpha(i, j, k) > 0.5)) return 0.0;
                                return net_outflow(g, U[0], U[1], U[2], i, j, k);
                              });
}

double MillStepper::displacement_work(double dt) const {
  if (!opt_.displaced_volume) return 0.0;
  const Grid g = s_.grid();
  const ConstView S = s_[field("displacement")].cview(), p = s_[fluid_.field("p__next")].cview();
  const bool two = fluid_.options().two_fluid;
  const ConstView rf = two ? s_[fluid_.field("rho")].cview() : ConstView{};
  const double rho_f1 = fluid_.options().rho;
  const std::array<double, 3> grav = fluid_.options().gravity;
  return dt * parallel_reduce("mill_displacement_work", cell_box(g.n), 0.0, [](double a, double b) { return a + b; },
                              [=](int i, int j, int k) {
                                const double x[3] = {g.centre(0, i), g.centre(1, j), g.dim == 3 ? g.centre(2, k) : 0.0};
                                const double potential = -(grav[0] * x[0] + grav[1] * x[1] + grav[2] * x[2]);
                                return (p(i, j, k) + (two ? rf(i, j, k) : rho_f1) * potential) * S(i, j, k) * g.cell_volume(i, j, k);
                              });
}

// -grad p / rho_bead on every face between two open cells (p the fluid's state pressure); 0 on
// walls and solids' faces, where the beads' face velocity is 0 anyway.
void MillStepper::buoyancy() {
  if (!opt_.buoyancy) return;
  const Grid g = s_.grid();
  const ConstView p = s_[fluid_.field("p")].cview();
  const ConstView open = open_cells();
  const bool masks = open.p != nullptr;
  const double rho_bead = opt_.bead_density;
  for (int d = 0; d < g.dim; ++d) {
    const int di = d == 0, dj = d == 1, dk = d == 2, n = g.n[d];
    const double h = g.h[d];
    const bool periodic = bc_.periodic(d);
    const View a = s_[buoyancy_[std::size_t(d)]].view();
    parallel_for("mill_buoyancy", face_box(g.n, d), [=](int i, int j, int k) {
      const int f = d == 0 ? i : d == 1 ? j : k;
      int lo[3] = {i - di, j - dj, k - dk}, hi[3] = {i, j, k};
      if (periodic) {  // across the seam the far cell
        if (lo[d] < 0) lo[d] = n - 1;
        if (hi[d] >= n) hi[d] = 0;
      }
      if ((!periodic && (f == 0 || f == n)) ||
          (masks && (open(lo[0], lo[1], lo[2]) < 0.5 || open(hi[0], hi[1], hi[2]) < 0.5))) {
        a(i, j, k) = 0.0;
        return;
      }
      a(i, j, k) = -(p(hi[0], hi[1], hi[2]) - p(lo[0], lo[1], lo[2])) / (h * rho_bead);
    });
  }
}

// The drag pair after a fluid predictor (the stage hook): the fluid's predicted velocity in
// `predicted` is replaced by the coupled one; after the final stage the beads' predicted
// velocity is too, and the dissipated energy is summed.
void MillStepper::exchange(const std::vector<std::string>& predicted, double dt, bool last) {
  const profile::Scope scope("mill: drag pair");
  const Grid g = s_.grid();
  const bool two = fluid_.options().two_fluid;
  const ConstView rf = two ? s_[fluid_.field("rho")].cview() : ConstView{};
  const double rho_f1 = fluid_.options().rho;
  const ConstView rb = s_[beads_.field("rho")].cview(), beta = s_[field("beta")].cview();
  const ConstView open = open_cells();
  const bool masks = open.p != nullptr, implicit = opt_.implicit;
  double total = 0.0;
  for (int c = 0; c < nc_; ++c) {
    const ConstView u0 = s_[fluid_.velocity()[std::size_t(c)]].cview(), v0 = s_[beads_.velocity()[std::size_t(c)]].cview();
    const ConstView vp = s_[vpred_[std::size_t(c)]].cview();
    const View up = s_[predicted[std::size_t(c)]].view();
    const View vout = last ? s_[beads_.predicted()[std::size_t(c)]].view() : View{};
    const View usave = last ? s_[upre_[std::size_t(c)]].view() : View{};
    total += parallel_reduce(
        "mill_drag_pair", cell_box(g.n), 0.0, [](double a, double b) { return a + b; },
        [=](int i, int j, int k) {
          if (masks && open(i, j, k) < 0.5) return 0.0;
          const double ms = rb(i, j, k), mf = two ? rf(i, j, k) : rho_f1, b = beta(i, j, k);
          const double us = v0(i, j, k), uf = u0(i, j, k);
          double vs, vf, diss;
          if (implicit) {
            const double as = (vp(i, j, k) - us) / dt, af = (up(i, j, k) - uf) / dt;
            const drag::Pair r = drag::exchange_forced(us, uf, as, af, ms, mf, b, dt);
            vs = r.us;
            vf = r.uf;
            diss = drag::dissipated(us, uf, as, af, ms, mf, b, dt);
          } else {
            // beta is proportional to the bead fraction: beta / rho_b stays finite as rho_b -> 0.
            vs = vp(i, j, k) + (ms > 0.0 ? dt * b * (uf - us) / ms : 0.0);
            vf = up(i, j, k) + dt * b * (us - uf) / mf;
            diss = b * (us - uf) * (us - uf) * dt;
          }
          up(i, j, k) = vf;
          if (last) {
            vout(i, j, k) = vs;
            usave(i, j, k) = vf;
          }
          return diss * g.cell_volume(i, j, k);
        });
  }
  if (last) dissipated_ = total;
}

// The beads' share of the fluid's final projection: gamma_s / gamma_f of the fluid's change.
void MillStepper::share_projection() {
  if (!opt_.implicit) return;
  const Grid g = s_.grid();
  const ConstView gf = s_[field("gamma_f")].cview(), gs = s_[field("gamma_s")].cview();
  const ConstView open = open_cells();
  const bool masks = open.p != nullptr;
  for (int c = 0; c < g.dim; ++c) {  // (the swirl has no pressure)
    const ConstView un = s_[fluid_.candidates()[std::size_t(c)]].cview(), up = s_[upre_[std::size_t(c)]].cview();
    const View vs = s_[beads_.predicted()[std::size_t(c)]].view();
    parallel_for("mill_share_projection", cell_box(g.n), [=](int i, int j, int k) {
      if (masks && open(i, j, k) < 0.5) return;
      vs(i, j, k) += gs(i, j, k) / gf(i, j, k) * (un(i, j, k) - up(i, j, k));
    });
  }
}

// The fluid's in-plane cell velocities from its final, exactly divergence-free face velocities
// (the mean of each cell's two faces per direction), as far as the drag locks the slip there:
// u = l U_faces + (1 - l) u with l = 1 - exp(-k dt). Where there are no beads (the air, the clear
// suspension) the approximate projection's own cell velocity stays: replacing it there too made
// the swirling free surface blow up at 2000 rpm on 50 x 200.
void MillStepper::cells_from_faces() {
  const Grid g = s_.grid();
  const ConstView open = open_cells();
  const bool masks = open.p != nullptr;
  const char* xyz = "xyz";
  const bool two = fluid_.options().two_fluid;
  const ConstView rf = two ? s_[fluid_.field("rho")].cview() : ConstView{};
  const double rho_f1 = fluid_.options().rho;
  double change = 0.0;
  for (int d = 0; d < g.dim; ++d) {
    const ConstView U = s_[fluid_.field(std::string("U_adv_next_") + xyz[d])].cview();
    const View u = s_[fluid_.candidates()[std::size_t(d)]].view();
    const int di = d == 0, dj = d == 1, dk = d == 2;
    const ConstView l = s_[field("lock")].cview();
    change += parallel_reduce("mill_cells_from_faces", cell_box(g.n), 0.0, [](double a, double b) { return a + b; },
                              [=](int i, int j, int k) {
                                if (masks && open(i, j, k) < 0.5) return 0.0;
                                const double faces = 0.5 * (U(i, j, k) + U(i + di, j + dj, k + dk)), before = u(i, j, k);
                                u(i, j, k) = l(i, j, k) * faces + (1.0 - l(i, j, k)) * before;
                                const double rho = two ? rf(i, j, k) : rho_f1;
                                return 0.5 * rho * (u(i, j, k) * u(i, j, k) - before * before) * g.cell_volume(i, j, k);
                              });
  }
  cells_from_faces_energy_ = change;
}

SolveStats MillStepper::step(double dt) {
  const profile::Scope scope("mill: step");
  const Grid g = s_.grid();
  drag_coefficients(dt);
  buoyancy();
  displaced_liquid_ = displaced_liquid(dt);  // (before the fluid's step moves alpha and U_adv)
  displacement();
  beads_.predict_momentum(dt);
  for (int c = 0; c < nc_; ++c) {
    const ConstView a = s_[beads_.predicted()[std::size_t(c)]].cview();
    const View b = s_[vpred_[std::size_t(c)]].view();
    parallel_for("mill_copy_vpred", cell_box(g.n), [=](int i, int j, int k) { b(i, j, k) = a(i, j, k); });
  }
  const SolveStats st = fluid_.step(dt);
  displacement_work_ = displacement_work(dt);
  share_projection();
  cells_from_faces_energy_ = 0.0;
  if (opt_.cells_from_faces) cells_from_faces();
  beads_.finish(dt);
  return st;
}

const std::string& MillStepper::candidate_problem() const {
  problem_ = beads_.candidate_problem();
  if (problem_.empty() && !opt_.implicit && !(explicit_bound_ < 2.0)) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "explicit drag unstable: beta dt (1/rho_b + 1/rho_f) = %.3g >= 2 at cell (%d, %d, %d), which amplifies the "
                  "slip each step (mill.drag_scheme = \"implicit\" has no such bound)",
                  explicit_bound_, bound_cell_[0], bound_cell_[1], bound_cell_[2]);
    problem_ = buf;
  }
  return problem_;
}

void MillStepper::commit() {
  fluid_.commit();
  beads_.commit();
}

}  // namespace slurry
