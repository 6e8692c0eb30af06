#include "solvers/chute_stepper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/diagnostics.hpp"
#include "core/parallel.hpp"
#include "kernels/chute_kernels.hpp"
#include "kernels/divergence.hpp"
#include "kernels/drag_exchange.hpp"
#include "solvers/face_projection.hpp"

namespace slurry {

namespace {

// The velocity boundaries the projections see: periodic in x, walls in y.
BoundarySet chute_bc() {
  BoundarySet bc;
  bc.face[x_lo].type = bc.face[x_hi].type = BcType::periodic;
  bc.face[y_lo].type = bc.face[y_hi].type = BcType::no_slip;
  return bc;
}

// The two implicit solves' grids: the x faces (periodic in x like cells; a no-slip wall half a
// cell below the first row is the multigrid's Dirichlet), and the interior y faces 1..n-1 with
// one extra, masked row standing for the top wall face (so that the grid keeps the cells' size
// and coarsens like them).
PoissonBc u_grid_bc(bool lo_no_slip, bool hi_no_slip) {
  PoissonBc p;
  p.face = {PoissonBcType::periodic, PoissonBcType::periodic, lo_no_slip ? PoissonBcType::dirichlet : PoissonBcType::neumann,
            hi_no_slip ? PoissonBcType::dirichlet : PoissonBcType::neumann, PoissonBcType::periodic, PoissonBcType::periodic};
  return p;
}
PoissonBc v_grid_bc() {
  PoissonBc p;
  p.face = {PoissonBcType::periodic, PoissonBcType::periodic, PoissonBcType::dirichlet,
            PoissonBcType::neumann, PoissonBcType::periodic, PoissonBcType::periodic};
  return p;
}

template <class F>
void with_reconstruction(Reconstruction r, F f) {
  switch (r) {
    case Reconstruction::upwind: f(std::integral_constant<Reconstruction, Reconstruction::upwind>{}); break;
    case Reconstruction::minmod: f(std::integral_constant<Reconstruction, Reconstruction::minmod>{}); break;
    case Reconstruction::van_leer: f(std::integral_constant<Reconstruction, Reconstruction::van_leer>{}); break;
    case Reconstruction::superbee: f(std::integral_constant<Reconstruction, Reconstruction::superbee>{}); break;
    case Reconstruction::central: f(std::integral_constant<Reconstruction, Reconstruction::central>{}); break;
  }
}

Box rows(int i0, int i1, int j0, int j1) {
  Box b;
  b.lo = {i0, j0, 0};
  b.hi = {i1, j1, 1};
  return b;
}

}  // namespace

ChuteStepper::ChuteStepper(FieldStore& store, ChuteOptions options)
    : s_(store), opt_(std::move(options)), g_(store.grid()),
      mg_store_(Grid::make(g_.geometry, g_.n, g_.lo, g_.hi, 1)) {
  if (g_.geometry != Geometry::cartesian2) throw std::invalid_argument("the chute model is 2-D Cartesian (x streamwise, y bed-normal)");
  if (g_.ghost < 2) throw std::invalid_argument("the chute model needs two ghost layers");
  if (!(opt_.phi_min > 0.0 && opt_.phi_min < 0.1)) throw std::invalid_argument("phi_min must lie in (0, 0.1)");
  if (g_.n[1] < 4) throw std::invalid_argument("the chute model needs at least 4 cells across the layer");
  const char* names[] = {"s_phi", "s_u", "s_v", "s_pi", "f_u", "f_v", "f_p"};
  const char* units[] = {"1", "m/s", "m/s", "Pa", "m/s", "m/s", "Pa"};
  for (int n = 0; n < 7; ++n) {
    state_.push_back(names[n]);
    next_.push_back(std::string(names[n]) + "__next");
    s_.add(names[n], units[n]);
    s_.add(next_.back(), units[n]);
  }
  // Work: the RK stage of phi; face masses, projection coefficients and drag; mu phi at cells and
  // corners of each phase; the configuration stress; each phase's explicit acceleration; the
  // fluid's flux velocity and the projection source; cell-centred output fields.
  for (const char* n : {"s_phi__stage", "c_msx", "c_msy", "c_mfx", "c_mfy", "c_bsx", "c_bsy", "c_bfx", "c_bfy", "c_mus", "c_musk",
                        "c_muf", "c_mufk", "s_cxx", "s_cxy", "s_cyy", "s_Eu", "s_Ev", "f_Eu", "f_Ev", "s_pot", "f_pot", "f_Fx", "f_Fy", "f_src"})
    s_.add(n, "");
  for (const char* n : {"s_uc", "s_vc", "f_uc", "f_vc", "du_x", "du_y", "s_p", "f_vorticity"})
    s_.add(n, std::string(n) == "s_p" ? "Pa" : std::string(n) == "f_vorticity" ? "1/s" : "m/s");
  for (const char* n : {"ua", "ubx", "uby", "uf", "va", "vbx", "vby", "vf", "vmask", "vsol"}) mg_store_.add(n, "");
  MultigridOptions mo = opt_.solver;
  mo.pcg = true;  // mu phi spans ten decades between bed and water
  if (opt_.viscosity == ChuteViscosity::implicit) {
    mg_u_ = std::make_unique<Multigrid>(mg_store_.grid(), u_grid_bc(opt_.wall_lo_no_slip, opt_.wall_hi_no_slip), mo);
    mg_v_ = std::make_unique<Multigrid>(mg_store_.grid(), v_grid_bc(), mo);
  }
  proj_s_ = std::make_unique<FaceProjection>(g_, chute_bc(), mo);
  proj_f_ = std::make_unique<FaceProjection>(g_, chute_bc(), mo);
  // The masked top row of the v grid: the top wall face.
  const View m = mg_store_["vmask"].view();
  const int ny = g_.n[1];
  parallel_for("chute_vmask", cell_box(g_.n), [=](int i, int j, int) { m(i, j, 0) = j == ny - 1 ? 0.0 : 1.0; });
}

ChuteStepper::~ChuteStepper() = default;

std::vector<std::pair<std::string, std::string>> ChuteStepper::monitored() const {
  std::vector<std::pair<std::string, std::string>> m;
  for (int n = 0; n < 7; ++n) m.emplace_back(state_[std::size_t(n)], next_[std::size_t(n)]);
  return m;
}

void ChuteStepper::commit() {
  for (std::size_t n = 0; n < state_.size(); ++n) s_.swap(state_[n], next_[n]);
}

void ChuteStepper::restored() {
  fill_phi_ghosts("s_phi");
  fill_face_ghosts("s_u", "s_v", true);
  fill_face_ghosts("f_u", "f_v", false);
}

// --- Ghosts ---------------------------------------------------------------------------------

void ChuteStepper::fill_phi_ghosts(const std::string& name) {
  const View q = s_[name].view();
  const int nx = g_.n[0], ny = g_.n[1];
  // Periodic in x (rows of the interior), then mirrored in y (zero gradient) over the full width.
  parallel_for("chute_ghost_x", rows(0, 2, 0, ny), [=](int i, int j, int) {
    q(-1 - i, j) = q(nx - 1 - i, j);
    q(nx + i, j) = q(i, j);
  });
  parallel_for("chute_ghost_y", rows(-2, nx + 2, 0, 2), [=](int i, int j, int) {
    q(i, -1 - j) = q(i, j);
    q(i, ny + j) = q(i, ny - 1 - j);
  });
}

void ChuteStepper::fill_face_ghosts(const std::string& un, const std::string& vn, bool) {
  const View u = s_[un].view(), v = s_[vn].view();
  const int nx = g_.n[0], ny = g_.n[1];
  const double slo = opt_.wall_lo_no_slip ? -1.0 : 1.0, shi = opt_.wall_hi_no_slip ? -1.0 : 1.0;
  // x faces: face nx is face 0 (periodic), ghosts -2, -1, nx + 1; rows mirrored about the walls
  // (odd for no-slip: zero on the wall; even for free-slip: zero shear).
  parallel_for("chute_ghost_u", rows(0, 2, 0, ny), [=](int i, int j, int) {
    u(-1 - i, j) = u(nx - 1 - i, j);
    u(nx + i, j) = u(i, j);
  });
  parallel_for("chute_ghost_u_y", rows(-2, nx + 2, 0, 2), [=](int i, int j, int) {
    u(i, -1 - j) = slo * u(i, j);
    u(i, ny + j) = shi * u(i, ny - 1 - j);
  });
  // y faces: faces 0 and ny are the walls (v = 0); ghosts mirror oddly about them.
  parallel_for("chute_ghost_v_wall", rows(0, nx, 0, 1), [=](int i, int, int) {
    v(i, 0) = 0.0;
    v(i, ny) = 0.0;
  });
  parallel_for("chute_ghost_v", rows(0, 2, 0, ny + 1), [=](int i, int j, int) {
    v(-1 - i, j) = v(nx - 1 - i, j);
    v(nx + i, j) = v(i, j);
  });
  parallel_for("chute_ghost_v_y", rows(-2, nx + 2, 1, 3), [=](int i, int j, int) {
    v(i, -j) = -v(i, j);
    if (j == 1) v(i, ny + 1) = -v(i, ny - 1);
  });
}

// --- 1. The grains' volume fraction ---------------------------------------------------------

void ChuteStepper::advance_phi(double dt) {
  const Grid g = g_;
  const ConstView ux = s_["s_u"].view(), uy = s_["s_v"].view();
  const ConstView q0 = s_["s_phi"].view();
  const View q1 = s_["s_phi__stage"].view(), out = s_["s_phi__next"].view();
  // SSP-RK2 (Euler for upwind): q1 = q0 + dt L(q0), q2 = (q0 + q1 + dt L(q1)) / 2.
  const bool two_stage = opt_.phi_transport != Reconstruction::upwind;
  with_reconstruction(opt_.phi_transport, [&](auto R) {
    constexpr Reconstruction r = decltype(R)::value;
    parallel_for("chute_phi_stage1", cell_box(g.n), [=](int i, int j, int k) {
      q1(i, j, k) = q0(i, j, k) + dt * advective_tendency<r>(g, q0, ux, uy, ConstView{}, i, j, k);
    });
    if (!two_stage) {
      parallel_for("chute_phi_copy", cell_box(g.n), [=](int i, int j, int k) { out(i, j, k) = q1(i, j, k); });
      return;
    }
    fill_phi_ghosts("s_phi__stage");
    parallel_for("chute_phi_stage2", cell_box(g.n), [=](int i, int j, int k) {
      out(i, j, k) = 0.5 * (q0(i, j, k) + q1(i, j, k) + dt * advective_tendency<r>(g, q1, ux, uy, ConstView{}, i, j, k));
    });
  });
  fill_phi_ghosts("s_phi__next");
}

// Step ii) of the paper: where the interface is steep, a diffusion step (explicit, conservative:
// each face's flux enters one cell and leaves the other) with diffusion number `strength` per
// face, on the faces whose jump |phi_hi - phi_lo| exceeds the threshold. The new value is a convex
// combination of old ones (4 strength <= 1), so the bounds hold.
void ChuteStepper::regularise_phi() {
  const Grid g = g_;
  const ConstView q = s_["s_phi__next"].view();
  const View out = s_["s_phi__stage"].view();
  const double hmin = std::min(g.h[0], g.h[1]);
  const double sx = opt_.regularisation_strength * (hmin / g.h[0]) * (hmin / g.h[0]);
  const double sy = opt_.regularisation_strength * (hmin / g.h[1]) * (hmin / g.h[1]);
  const double thr = opt_.regularisation_threshold;
  const int ny = g.n[1];
  parallel_for("chute_regularise", cell_box(g.n), [=](int i, int j, int k) {
    auto flux = [thr](double s, double a, double b) { return std::fabs(b - a) > thr ? s * (b - a) : 0.0; };
    double d = flux(sx, q(i, j, k), q(i + 1, j, k)) - flux(sx, q(i - 1, j, k), q(i, j, k));
    if (j + 1 < ny) d += flux(sy, q(i, j, k), q(i, j + 1, k));
    if (j > 0) d -= flux(sy, q(i, j - 1, k), q(i, j, k));
    out(i, j, k) = q(i, j, k) + d;
  });
  s_.swap("s_phi__next", "s_phi__stage");
  fill_phi_ghosts("s_phi__next");
}

// --- 2. Coefficients of phi^{n+1} -------------------------------------------------------------

void ChuteStepper::face_coefficients() {
  const Grid g = g_;
  const chute::Mixture m = opt_.mixture;
  const double floor = opt_.phi_min;
  const ConstView phi = s_["s_phi__next"].view();
  const View msx = s_["c_msx"].view(), msy = s_["c_msy"].view(), mfx = s_["c_mfx"].view(), mfy = s_["c_mfy"].view();
  const View bsx = s_["c_bsx"].view(), bsy = s_["c_bsy"].view(), bfx = s_["c_bfx"].view(), bfy = s_["c_bfy"].view();
  const View mus = s_["c_mus"].view(), muf = s_["c_muf"].view(), musk = s_["c_musk"].view(), mufk = s_["c_mufk"].view();
  const int nx = g.n[0], ny = g.n[1];
  // mu phi at every cell with its ghosts (phi's ghosts are filled): mu_s(phi_s) phi_s and
  // mu_f phi_f. The grains' viscosity is the one coefficient not floored: mu_s(phi_min) phi_min =
  // 0.73 mu_f at 1e-3, and the trace grains, dragged along by the water, would lend the clear
  // water that viscosity. A tiny positive value (1e-9 mu_f) keeps the solves' b > 0.
  const double mu_tiny = 1e-9 * m.mu_f;
  parallel_for("chute_mu", rows(-2, nx + 2, -2, ny + 2), [=](int i, int j, int) {
    const double p = std::max(phi(i, j), 0.0);
    mus(i, j) = chute::granular_viscosity(m, p) * p + mu_tiny;
    muf(i, j) = m.mu_f * (1.0 - phi(i, j));
  });
  parallel_for("chute_mu_corner", rows(0, nx + 1, 0, ny + 1), [=](int i, int j, int) {
    musk(i, j) = chute_mac::corner_harmonic(mus, i, j);
    mufk(i, j) = chute_mac::corner_harmonic(muf, i, j);
  });
  // Faces: x faces 0..nx (nx the periodic duplicate), y faces 0..ny (the walls take their cell's).
  parallel_for("chute_face_x", rows(0, nx + 1, 0, ny), [=](int i, int j, int) {
    const double p = 0.5 * (phi(i - 1, j) + phi(i, j));
    msx(i, j) = m.rho_s * std::max(p, floor);
    mfx(i, j) = m.rho_f * (1.0 - p);
    bsx(i, j) = 1.0 / msx(i, j);
    bfx(i, j) = (1.0 - p) / m.rho_f;
  });
  parallel_for("chute_face_y", rows(0, nx, 0, ny + 1), [=](int i, int j, int) {
    const double p = 0.5 * (phi(i, j - 1) + phi(i, j));
    msy(i, j) = m.rho_s * std::max(p, floor);
    mfy(i, j) = m.rho_f * (1.0 - p);
    bsy(i, j) = 1.0 / msy(i, j);
    bfy(i, j) = (1.0 - p) / m.rho_f;
  });
}

void ChuteStepper::configuration_stress_fields() {
  const Grid g = g_;
  const ConstView phi = s_["s_phi"].view();
  const View cxx = s_["s_cxx"].view(), cxy = s_["s_cxy"].view(), cyy = s_["s_cyy"].view();
  const double k2r = opt_.mixture.k2 * opt_.mixture.rho_s;
  parallel_for("chute_conf_out", cell_box(g.n), [=](int i, int j, int) {
    const auto n = chute_mac::configuration_normal(g, phi, k2r, i, j);
    cxx(i, j) = n.xx;
    cyy(i, j) = n.yy;
    // The shear component at the cell centre: the mean of its corners.
    cxy(i, j) = 0.25 * (chute_mac::configuration_shear(g, phi, k2r, i, j) + chute_mac::configuration_shear(g, phi, k2r, i + 1, j) +
                        chute_mac::configuration_shear(g, phi, k2r, i, j + 1) +
                        chute_mac::configuration_shear(g, phi, k2r, i + 1, j + 1));
  });
}

// --- 3. Predictors ------------------------------------------------------------------------------

void ChuteStepper::predict(double dt) {
  const Grid g = g_;
  const chute::Mixture m = opt_.mixture;
  const double floor = opt_.phi_min;
  const double gx = opt_.gravity[0], gy = opt_.gravity[1];
  const int nx = g.n[0], ny = g.n[1];
  const ConstView phi = s_["s_phi__next"].view();
  const ConstView us = s_["s_u"].view(), vs = s_["s_v"].view(), uf = s_["f_u"].view(), vf = s_["f_v"].view();
  const ConstView p = s_["f_p"].view(), Pi = s_["s_pi"].view();
  const ConstView msx = s_["c_msx"].view(), msy = s_["c_msy"].view(), mfx = s_["c_mfx"].view(), mfy = s_["c_mfy"].view();
  const ConstView mus = s_["c_mus"].view(), musk = s_["c_musk"].view(), muf = s_["c_muf"].view(), mufk = s_["c_mufk"].view();
  const View cxx = s_["s_cxx"].view(), cxy = s_["s_cxy"].view(), cyy = s_["s_cyy"].view();
  const View sEu = s_["s_Eu"].view(), sEv = s_["s_Ev"].view(), fEu = s_["f_Eu"].view(), fEv = s_["f_Ev"].view();
  const double k2r = m.k2 * m.rho_s;
  // The configuration stress of phi^{n+1}: normal parts at cells (with periodic ghosts in x for
  // the x faces' differences), shear parts at corners.
  parallel_for("chute_conf_normal", rows(-1, nx + 1, 0, ny), [=](int i, int j, int) {
    const auto n = chute_mac::configuration_normal(g, phi, k2r, i, j);
    cxx(i, j) = n.xx;
    cyy(i, j) = n.yy;
  });
  parallel_for("chute_conf_shear", rows(0, nx + 1, 0, ny + 1), [=](int i, int j, int) {
    cxy(i, j) = chute_mac::configuration_shear(g, phi, k2r, i, j);
  });
  const bool explicit_visc = opt_.viscosity == ChuteViscosity::explicit_euler;
  const bool explicit_drag = opt_.drag == ChuteDrag::explicit_euler;
  with_reconstruction(opt_.momentum_advection, [&](auto R) {
    constexpr Reconstruction r = decltype(R)::value;
    parallel_for("chute_predict_x", rows(0, nx, 0, ny), [=](int i, int j, int) {
      const double pf = 0.5 * (phi(i - 1, j) + phi(i, j)), ph = std::max(pf, floor);
      const double dpdx = (p(i, j) - p(i - 1, j)) / g.h[0];
      // Grains: the force densities over their inertia rho_s phi^.
      double Fs = -ph * dpdx - (Pi(i, j) - Pi(i - 1, j)) / g.h[0] + chute_mac::configuration_force_x(g, cxx, cxy, i, j) +
                  chute_mac::cross_x(g, musk, vs, i, j);
      if (explicit_visc) Fs += chute_mac::normal_x(g, mus, musk, us, i, j);
      double Ff = -(1.0 - pf) * dpdx + chute_mac::normal_x(g, muf, mufk, uf, i, j) + chute_mac::cross_x(g, mufk, vf, i, j) +
                  chute_mac::dilatation_x(g, muf, uf, vf, i, j);
      if (explicit_drag) {
        const double D = chute::drag_coefficient(m, ph, chute_mac::slip_x(us, vs, uf, vf, i, j)) * (uf(i, j) - us(i, j));
        Fs += D;
        Ff -= D;
      }
      sEu(i, j) = chute_mac::advection_x<r>(g, us, vs, i, j) + gx + Fs / msx(i, j);
      fEu(i, j) = chute_mac::advection_x<r>(g, uf, vf, i, j) + gx + Ff / mfx(i, j);
    });
    parallel_for("chute_predict_y", rows(0, nx, 1, ny), [=](int i, int j, int) {
      const double pf = 0.5 * (phi(i, j - 1) + phi(i, j)), ph = std::max(pf, floor);
      const double dpdy = (p(i, j) - p(i, j - 1)) / g.h[1];
      double Fs = -ph * dpdy - (Pi(i, j) - Pi(i, j - 1)) / g.h[1] + chute_mac::configuration_force_y(g, cyy, cxy, i, j) +
                  chute_mac::cross_y(g, musk, us, i, j);
      if (explicit_visc) Fs += chute_mac::normal_y(g, mus, musk, vs, i, j);
      double Ff = -(1.0 - pf) * dpdy + chute_mac::normal_y(g, muf, mufk, vf, i, j) + chute_mac::cross_y(g, mufk, uf, i, j) +
                  chute_mac::dilatation_y(g, muf, uf, vf, i, j);
      if (explicit_drag) {
        const double D = chute::drag_coefficient(m, ph, chute_mac::slip_y(us, vs, uf, vf, i, j)) * (vf(i, j) - vs(i, j));
        Fs += D;
        Ff -= D;
      }
      sEv(i, j) = chute_mac::advection_y<r>(g, us, vs, i, j) + gy + Fs / msy(i, j);
      fEv(i, j) = chute_mac::advection_y<r>(g, uf, vf, i, j) + gy + Ff / mfy(i, j);
    });
  });
  // The grains' contact pressure of this step: the one that makes their explicit acceleration at
  // t^n divergence-free, i.e. the projection of E with coefficient 1 / (rho_s phi^); E becomes the
  // projected acceleration. (The implicit viscous force is left out: for the floored grains above
  // the bed, mu_s phi / (rho_s phi^ h^2) reaches 1e8 1/s, and its explicit value is noise.) (Lagging Pi instead and
  // letting the last projection correct it does not find the statics: the implicit viscous solve
  // damps the predicted velocity's divergent part before the projection sees it, so each step
  // corrects Pi by a fraction 1 / (1 + dt lambda) of its error: 17 % of a bed's buoyant weight
  // after ten steps.) The walls' normal acceleration is zero; the periodic duplicate is face 0's.
  parallel_for("chute_E_walls", rows(0, nx, 0, 1), [=](int i, int, int) {
    sEv(i, 0) = 0.0;
    sEv(i, ny) = 0.0;
  });
  parallel_for("chute_E_periodic", rows(0, 1, 0, ny), [=](int, int j, int) { sEu(nx, j) = sEu(0, j); });
  {
    // E holds -grad Pi^n / (rho_s phi^): the potential is the increment over Pi^n, small once the
    // bed is near its statics (so is then the solver's absolute error, which the floored grains'
    // large coefficient would otherwise turn into velocity noise above the bed).
    const View pi_f = s_["s_pi__next"].view(), inc = s_["s_pot"].view();
    parallel_for("chute_pi_guess", cell_box(g.n), [=](int i, int j, int k) { inc(i, j, k) = 0.0; });
    const SolveStats st = proj_s_->project(sEu, sEv, View{}, inc);
    note(st);
    parallel_for("chute_pi_force", cell_box(g.n), [=](int i, int j, int k) { pi_f(i, j, k) = Pi(i, j, k) + inc(i, j, k); });
  }
  // The fluid's pressure of this step, likewise: its acceleration projected so that the flux
  // phi_f a_f has the divergence of phi_f a_s (eq. (3) differentiated in time), coefficient
  // phi_f / rho_f. (With p_f lagged, the drag handed a fraction of the fluid's imbalance to the
  // grains each step, and p_f found the hydrostatics only geometrically.)
  {
    const ConstView bfx = s_["c_bfx"].view(), bfy = s_["c_bfy"].view();
    const double rho_f = m.rho_f;
    const View Fx = s_["f_Fx"].view(), Fy = s_["f_Fy"].view(), src = s_["f_src"].view(), p_f = s_["f_p__next"].view();
    parallel_for("chute_fE_walls", rows(0, nx, 0, 1), [=](int i, int, int) {
      fEv(i, 0) = 0.0;
      fEv(i, ny) = 0.0;
    });
    parallel_for("chute_fE_periodic", rows(0, 1, 0, ny), [=](int, int j, int) { fEu(nx, j) = fEu(0, j); });
    parallel_for("chute_aflux_s", rows(0, nx + 1, 0, ny + 1), [=](int i, int j, int) {
      if (j < ny) Fx(i, j) = rho_f * bfx(i, j) * sEu(i, j);
      if (i < nx) Fy(i, j) = rho_f * bfy(i, j) * sEv(i, j);
    });
    const View inc = s_["f_pot"].view();
    parallel_for("chute_asource", cell_box(g.n), [=](int i, int j, int k) {
      src(i, j, k) = net_outflow(g, Fx, Fy, ConstView{}, i, j, k) / g.cell_volume(i, j, k);
      inc(i, j, k) = 0.0;
    });
    parallel_for("chute_aflux_f", rows(0, nx + 1, 0, ny + 1), [=](int i, int j, int) {
      if (j < ny) Fx(i, j) = rho_f * bfx(i, j) * fEu(i, j);
      if (i < nx) Fy(i, j) = rho_f * bfy(i, j) * fEv(i, j);
    });
    // E holds -grad p_f^n / rho_f: the potential is the increment over p_f^n.
    note(proj_f_->project(Fx, Fy, View{}, inc, src));
    parallel_for("chute_p_force", cell_box(g.n), [=](int i, int j, int k) { p_f(i, j, k) = p(i, j, k) + inc(i, j, k); });
    parallel_for("chute_aflux_back", rows(0, nx + 1, 0, ny), [=](int i, int j, int) {
      fEu(i, j) = Fx(i, j) / (rho_f * bfx(i, j));
      if (i < nx && j > 0) fEv(i, j) = Fy(i, j) / (rho_f * bfy(i, j));
    });
  }
  // The fluid, and explicitly viscous grains: forward Euler. Implicit grains: the solves below.
  const View usn = s_["s_u__next"].view(), vsn = s_["s_v__next"].view(), ufn = s_["f_u__next"].view(), vfn = s_["f_v__next"].view();
  parallel_for("chute_update_x", rows(0, nx, 0, ny), [=](int i, int j, int) {
    ufn(i, j) = uf(i, j) + dt * fEu(i, j);
    if (explicit_visc) usn(i, j) = us(i, j) + dt * sEu(i, j);
  });
  parallel_for("chute_update_y", rows(0, nx, 1, ny), [=](int i, int j, int) {
    vfn(i, j) = vf(i, j) + dt * fEv(i, j);
    if (explicit_visc) vsn(i, j) = vs(i, j) + dt * sEv(i, j);
  });
  if (!explicit_visc) implicit_viscous(dt);
}

// (m / dt) u* - [d_x(2 m_u d_x u*) + d_y(m_u d_y u*)] = (m / dt) u^n + m E, per component, on the
// faces' own grids (chute_stepper.hpp, step 2).
void ChuteStepper::implicit_viscous(double dt) {
  const Grid g = g_;
  const int nx = g.n[0], ny = g.n[1];
  const ConstView us = s_["s_u"].view(), vs = s_["s_v"].view();
  const ConstView msx = s_["c_msx"].view(), msy = s_["c_msy"].view(), mus = s_["c_mus"].view(), musk = s_["c_musk"].view();
  const ConstView sEu = s_["s_Eu"].view(), sEv = s_["s_Ev"].view();
  const View ua = mg_store_["ua"].view(), ubx = mg_store_["ubx"].view(), uby = mg_store_["uby"].view(), uf = mg_store_["uf"].view();
  const View va = mg_store_["va"].view(), vbx = mg_store_["vbx"].view(), vby = mg_store_["vby"].view(), vf = mg_store_["vf"].view();
  const View vsol = mg_store_["vsol"].view();
  const double hy2 = g.h[1] * g.h[1];
  // x faces: node (i, j) is face (i, j); its x links pass the cell centres i - 1 and i, its y
  // links the corners (i, j) and (i, j + 1).
  parallel_for("chute_visc_u_coef", rows(0, nx + 1, 0, ny + 1), [=](int i, int j, int) {
    if (j < ny) ubx(i, j) = 2.0 * mus(i - 1, j);
    if (i < nx) uby(i, j) = musk(i, j);
    if (i < nx && j < ny) {
      ua(i, j) = msx(i, j) / dt;
      uf(i, j) = msx(i, j) * (us(i, j) / dt + sEu(i, j));
    }
  });
  // Interior y faces 1..ny-1 as nodes 0..ny-2, node ny-1 masked (the top wall). A wall lies one
  // spacing from its neighbouring node, not half: the bottom link's b is halved for the
  // multigrid's half-cell Dirichlet, and the top link enters as its Dirichlet term in a.
  parallel_for("chute_visc_v_coef", rows(0, nx + 1, 0, ny + 1), [=](int i, int j, int) {
    if (j < ny) vbx(i, j) = musk(i, j + 1);
    if (i < nx) {
      const double b = 2.0 * mus(i, std::min(j, ny - 1));
      vby(i, j) = j == 0 ? 0.5 * b : b;
    }
    if (i < nx && j < ny) {
      if (j == ny - 1) {
        va(i, j) = 1.0;
        vf(i, j) = 0.0;
        vsol(i, j) = 0.0;
      } else {
        va(i, j) = msy(i, j + 1) / dt + (j == ny - 2 ? 2.0 * mus(i, ny - 1) / hy2 : 0.0);
        vf(i, j) = msy(i, j + 1) * (vs(i, j + 1) / dt + sEv(i, j + 1));
        vsol(i, j) = vs(i, j + 1);
      }
    }
  });
  const View usn = s_["s_u__next"].view(), vsn = s_["s_v__next"].view();
  parallel_for("chute_visc_u_guess", rows(0, nx, 0, ny), [=](int i, int j, int) { usn(i, j) = us(i, j); });
  mg_u_->set_coefficients(mg_store_["ua"].view(), mg_store_["ubx"].view(), mg_store_["uby"].view(), ConstView{});
  SolveStats su = mg_u_->solve(usn, mg_store_["uf"].view());
  mg_v_->set_coefficients(mg_store_["va"].view(), mg_store_["vbx"].view(), mg_store_["vby"].view(), ConstView{},
                          mg_store_["vmask"].view());
  SolveStats sv = mg_v_->solve(vsol, mg_store_["vf"].view());
  parallel_for("chute_visc_v_copy", rows(0, nx, 1, ny), [=](int i, int j, int) { vsn(i, j) = vsol(i, j - 1); });
  note(su);
  note(sv);
}

// --- 4. Drag ---------------------------------------------------------------------------------

void ChuteStepper::drag_exchange(double dt) {
  const Grid g = g_;
  const chute::Mixture m = opt_.mixture;
  const double floor = opt_.phi_min;
  const int nx = g.n[0], ny = g.n[1];
  const ConstView phi = s_["s_phi__next"].view();
  const ConstView msx = s_["c_msx"].view(), msy = s_["c_msy"].view(), mfx = s_["c_mfx"].view(), mfy = s_["c_mfy"].view();
  const View us = s_["s_u__next"].view(), vs = s_["s_v__next"].view(), uf = s_["f_u__next"].view(), vf = s_["f_v__next"].view();
  fill_face_ghosts("s_u__next", "s_v__next", true);
  fill_face_ghosts("f_u__next", "f_v__next", false);
  // The slip of each face, both components (the other one averaged from the four faces around),
  // is read before any face is updated: the x faces' pass stores its new values in the work
  // fields, the y faces' pass reads only old ones, and then the x faces are written back.
  const View tus = s_["s_Eu"].view(), tuf = s_["f_Eu"].view();
  parallel_for("chute_drag_x", rows(0, nx, 0, ny), [=](int i, int j, int) {
    const double ph = std::max(0.5 * (phi(i - 1, j) + phi(i, j)), floor);
    const double delta = chute::drag_coefficient(m, ph, chute_mac::slip_x(us, vs, uf, vf, i, j));
    const drag::Pair r = drag::exchange(us(i, j), uf(i, j), msx(i, j), mfx(i, j), delta, dt);
    tus(i, j) = r.us;
    tuf(i, j) = r.uf;
  });
  parallel_for("chute_drag_y", rows(0, nx, 1, ny), [=](int i, int j, int) {
    const double ph = std::max(0.5 * (phi(i, j - 1) + phi(i, j)), floor);
    const double delta = chute::drag_coefficient(m, ph, chute_mac::slip_y(us, vs, uf, vf, i, j));
    const drag::Pair r = drag::exchange(vs(i, j), vf(i, j), msy(i, j), mfy(i, j), delta, dt);
    vs(i, j) = r.us;
    vf(i, j) = r.uf;
  });
  parallel_for("chute_drag_x_store", rows(0, nx, 0, ny), [=](int i, int j, int) {
    us(i, j) = tus(i, j);
    uf(i, j) = tuf(i, j);
  });
}

// --- 5. Projections --------------------------------------------------------------------------

// The last projections: the grains' (div u_s = 0), then the fluid's (eq. (3)); their increments
// go to Pi (on this step's force-balance Pi) and p_f.
void ChuteStepper::project(double dt) {
  const Grid g = g_;
  const int nx = g.n[0], ny = g.n[1];
  fill_face_ghosts("s_u__next", "s_v__next", true);
  fill_face_ghosts("f_u__next", "f_v__next", false);
  // Grains: div u_s = 0 with coefficient 1 / (rho_s phi^).
  const View us = s_["s_u__next"].view(), vs = s_["s_v__next"].view();
  // The potentials are increments over this step's force-balance pressures: zero first guesses.
  const View spot = s_["s_pot"].view(), fpot = s_["f_pot"].view();
  parallel_for("chute_pot_guess", cell_box(g.n), [=](int i, int j, int k) {
    spot(i, j, k) = 0.0;
    fpot(i, j, k) = 0.0;
  });
  note(proj_s_->project(us, vs, View{}, spot));
  fill_face_ghosts("s_u__next", "s_v__next", true);
  // Fluid: the flux phi_f u_f with div(phi_f u_f) = div(phi_f u_s^{n+1}), coefficient phi_f / rho_f.
  const ConstView bfx = s_["c_bfx"].view(), bfy = s_["c_bfy"].view();
  const double rho_f = opt_.mixture.rho_f;
  const View uf = s_["f_u__next"].view(), vf = s_["f_v__next"].view(), Fx = s_["f_Fx"].view(), Fy = s_["f_Fy"].view();
  const View src = s_["f_src"].view();
  // Fx, Fy first hold phi_f u_s (for the source), then phi_f u_f*.
  parallel_for("chute_flux_s", rows(0, nx + 1, 0, ny + 1), [=](int i, int j, int) {
    if (j < ny) Fx(i, j) = rho_f * bfx(i, j) * us(i, j);
    if (i < nx) Fy(i, j) = rho_f * bfy(i, j) * vs(i, j);
  });
  parallel_for("chute_source", cell_box(g.n), [=](int i, int j, int k) {
    src(i, j, k) = net_outflow(g, Fx, Fy, ConstView{}, i, j, k) / g.cell_volume(i, j, k);
  });
  parallel_for("chute_flux_f", rows(0, nx + 1, 0, ny + 1), [=](int i, int j, int) {
    if (j < ny) Fx(i, j) = rho_f * bfx(i, j) * uf(i, j);
    if (i < nx) Fy(i, j) = rho_f * bfy(i, j) * vf(i, j);
  });
  note(proj_f_->project(Fx, Fy, View{}, fpot, src));
  parallel_for("chute_flux_back", rows(0, nx + 1, 0, ny + 1), [=](int i, int j, int) {
    if (j < ny) uf(i, j) = Fx(i, j) / (rho_f * bfx(i, j));
    if (i < nx && j > 0 && j < ny) vf(i, j) = Fy(i, j) / (rho_f * bfy(i, j));
  });
  fill_face_ghosts("f_u__next", "f_v__next", false);
  // The pressures take the increments.
  const View p1 = s_["f_p__next"].view(), Pi1 = s_["s_pi__next"].view();
  parallel_for("chute_pressures", cell_box(g.n), [=](int i, int j, int k) {
    p1(i, j, k) += fpot(i, j, k) / dt;
    Pi1(i, j, k) += spot(i, j, k) / dt;
  });
  fill_phi_ghosts("f_p__next");
  fill_phi_ghosts("s_pi__next");
}

void ChuteStepper::note(const SolveStats& st) {
  if (!st.converged) worst_.converged = false;
  if (st.iterations > worst_.iterations) {
    worst_.iterations = st.iterations;
    worst_.relres = st.relres;
  }
  if (!st.converged && worst_.message.empty()) worst_.message = st.message;
}

// --- The step --------------------------------------------------------------------------------

void ChuteStepper::step(double dt) {
  worst_ = SolveStats{};
  worst_.converged = true;
  fill_phi_ghosts("s_phi");
  fill_phi_ghosts("f_p");
  fill_phi_ghosts("s_pi");
  fill_face_ghosts("s_u", "s_v", true);
  fill_face_ghosts("f_u", "f_v", false);
  advance_phi(dt);
  if (opt_.regularise) regularise_phi();
  face_coefficients();
  proj_s_->set_coefficient(s_["c_bsx"].view(), s_["c_bsy"].view(), ConstView{});
  proj_f_->set_coefficient(s_["c_bfx"].view(), s_["c_bfy"].view(), ConstView{});
  predict(dt);
  if (opt_.drag == ChuteDrag::implicit) drag_exchange(dt);
  project(dt);
}

void ChuteStepper::prepare(double dt) {
  // The initial pressures: one step's force balance (step 3 of the header) from the initial state,
  // after which the state is put back and the pressures kept, so that the first snapshot holds
  // them. (The step would find them itself; this is for the output.)
  const std::vector<std::string> keep = {"s_phi", "s_u", "s_v", "f_u", "f_v"};
  FieldStore saved(g_);
  for (const auto& n : keep) {
    saved.add(n, "");
    saved[n].storage() = s_[n].storage();
  }
  step(dt);
  commit();
  for (const auto& n : keep) s_[n].storage() = saved[n].storage();
  restored();
}

double ChuteStepper::stable_dt(double cfl, std::string& limit) const {
  const Grid g = g_;
  const ConstView us = s_["s_u"].view(), vs = s_["s_v"].view(), uf = s_["f_u"].view(), vf = s_["f_v"].view();
  const double rate = parallel_reduce(
      "chute_cfl", cell_box(g.n), 0.0, [](double a, double b) { return std::max(a, b); },
      [=](int i, int j, int) {
        const double s = std::max(std::fabs(us(i, j)), std::fabs(us(i + 1, j))) / g.h[0] +
                         std::max(std::fabs(vs(i, j)), std::fabs(vs(i, j + 1))) / g.h[1];
        const double f = std::max(std::fabs(uf(i, j)), std::fabs(uf(i + 1, j))) / g.h[0] +
                         std::max(std::fabs(vf(i, j)), std::fabs(vf(i, j + 1))) / g.h[1];
        return std::max(s, f);
      });
  double dt = rate > 0 ? cfl / rate : std::numeric_limits<double>::infinity();
  limit = "advective CFL";
  // The configuration stress, explicit, acts across a steep interface like a surface tension
  // sigma ~ Gamma |grad phi|^2 h (its stored energy per area): the capillary limit of Brackbill
  // et al., dt < sqrt(rho_f h^3 / (2 pi sigma)), with the lightest phase's density. It binds only
  // for large k2 (0.1 m^4/s^2: 8e-4 s on 100 x 20; at the paper's 4e-5, 0.04 s, never); past it
  // the energy budget stops the run (k2 = 0.1 at the CFL step: at step 7).
  const double hmin = std::min(g.h[0], g.h[1]);
  if (opt_.mixture.k2 > 0) {
    const ConstView phi = s_["s_phi"].view();
    const int nx = g.n[0], ny = g.n[1];
    const double stiff = parallel_reduce(
        "chute_conf_dt", cell_box(g.n), 0.0, [](double a, double b) { return std::max(a, b); },
        [=](int i, int j, int) {
          const double gx = (phi(i == nx - 1 ? 0 : i + 1, j) - phi(i == 0 ? nx - 1 : i - 1, j)) / (2 * g.h[0]);
          const double gy = (phi(i, j == ny - 1 ? ny - 1 : j + 1) - phi(i, j == 0 ? 0 : j - 1)) / (2 * g.h[1]);
          return phi(i, j) * (gx * gx + gy * gy);
        });
    const double sigma = opt_.mixture.k2 * opt_.mixture.rho_s * stiff * hmin;
    if (sigma > 0) {
      const double cap = std::sqrt(opt_.mixture.rho_f * hmin * hmin * hmin / (2 * pi * sigma));
      if (cap < dt) {
        dt = cap;
        limit = "configuration stress (capillary)";
      }
    }
  }
  // The fluid's explicit viscosity (nu_f = mu_f / rho_f; the normal part carries 2 mu).
  const double visc = opt_.mixture.rho_f * hmin * hmin / (12.0 * opt_.mixture.mu_f);
  if (visc < dt) {
    dt = visc;
    limit = "fluid viscosity";
  }
  return dt;
}

std::string ChuteStepper::candidate_problem() const {
  const Grid g = g_;
  const ConstView phi = s_["s_phi__next"].view();
  struct Ext {
    double lo, hi;
    int ilo, jlo, ihi, jhi;
  };
  const Ext e = parallel_reduce(
      "chute_phi_bounds", cell_box(g.n), Ext{1e300, -1e300, 0, 0, 0, 0},
      [](Ext a, Ext b) {
        Ext r = a;
        if (b.lo < r.lo) { r.lo = b.lo; r.ilo = b.ilo; r.jlo = b.jlo; }
        if (b.hi > r.hi) { r.hi = b.hi; r.ihi = b.ihi; r.jhi = b.jhi; }
        return r;
      },
      [=](int i, int j, int) { return Ext{phi(i, j), phi(i, j), i, j, i, j}; });
  // A bounded transport keeps phi_s in [0, phi_max] up to the projections' residual (their face
  // velocities are divergence-free to the solver's tolerance, and a flux form with div U = e moves
  // a constant phi by phi e dt: 1e-12 measured at tol 1e-9); anything beyond 1e-9 is the scheme's
  // overshoot (or a blow-up), reported, never clamped.
  std::ostringstream o;
  o.precision(15);
  const double top = opt_.phi_max > 0 ? opt_.phi_max : opt_.mixture.phi_c, bound_tol = 1e-9;
  if (!(e.lo >= -bound_tol)) o << "phi_s = " << e.lo << " < 0 at " << cell_text(g, {e.ilo, e.jlo, 0});
  else if (!(e.hi <= top + bound_tol) || !(e.hi < opt_.mixture.phi_c))
    o << "phi_s = " << e.hi << " above " << (opt_.phi_max > 0 ? "the bed's phi_max = " : "phi_c = ") << top << " at "
      << cell_text(g, {e.ihi, e.jhi, 0});
  return o.str();
}

ChuteStepper::Energy ChuteStepper::energy(bool candidate) const {
  const Grid g = g_;
  const chute::Mixture m = opt_.mixture;
  const double floor = opt_.phi_min, gx = opt_.gravity[0], gy = opt_.gravity[1];
  const char* sfx = candidate ? "__next" : "";
  const ConstView phi = s_[std::string("s_phi") + sfx].view();
  const ConstView us = s_[std::string("s_u") + sfx].view(), vs = s_[std::string("s_v") + sfx].view(),
                  uf = s_[std::string("f_u") + sfx].view(), vf = s_[std::string("f_v") + sfx].view();
  const int ny = g.n[1], nx = g.n[0];
  // Each cell owns its low x face and its low y face (the walls' y faces carry no velocity).
  const Energy e = parallel_reduce(
      "chute_energy", cell_box(g.n), Energy{0, 0, 0},
      [](Energy a, Energy b) { return Energy{a.ke_s + b.ke_s, a.ke_f + b.ke_f, a.gravity_power + b.gravity_power}; },
      [=](int i, int j, int) {
        const double V = g.cell_volume(i, j, 0);
        const double px = 0.5 * (phi(i - 1 < 0 ? nx - 1 : i - 1, j) + phi(i, j));
        const double msx = m.rho_s * std::max(px, floor), mfx = m.rho_f * (1 - px);
        Energy r{0.5 * V * msx * us(i, j) * us(i, j), 0.5 * V * mfx * uf(i, j) * uf(i, j), V * gx * (msx * us(i, j) + mfx * uf(i, j))};
        if (j > 0 && j < ny) {
          const double py = 0.5 * (phi(i, j - 1) + phi(i, j));
          const double msy = m.rho_s * std::max(py, floor), mfy = m.rho_f * (1 - py);
          r.ke_s += 0.5 * V * msy * vs(i, j) * vs(i, j);
          r.ke_f += 0.5 * V * mfy * vf(i, j) * vf(i, j);
          r.gravity_power += V * gy * (msy * vs(i, j) + mfy * vf(i, j));
        }
        return r;
      });
  return e;
}

double ChuteStepper::configuration_work(double dt) const {
  if (!(opt_.mixture.k2 > 0)) return 0.0;
  const Grid g = g_;
  const ConstView cxx = s_["s_cxx"].view(), cxy = s_["s_cxy"].view(), cyy = s_["s_cyy"].view();
  const ConstView us = s_["s_u"].view(), vs = s_["s_v"].view(), un = s_["s_u__next"].view(), vn = s_["s_v__next"].view();
  const int ny = g.n[1];
  // The stress fields hold what predict() computed for this step (normal parts at cells, the
  // shear part at corners); after commit() they are overwritten by the cell-centred output.
  return dt * parallel_reduce(
                  "chute_conf_work", cell_box(g.n), 0.0, [](double a, double b) { return a + b; },
                  [=](int i, int j, int) {
                    const double V = g.cell_volume(i, j, 0);
                    double p = V * chute_mac::configuration_force_x(g, cxx, cxy, i, j) * 0.5 * (us(i, j) + un(i, j));
                    if (j > 0 && j < ny) p += V * chute_mac::configuration_force_y(g, cyy, cxy, i, j) * 0.5 * (vs(i, j) + vn(i, j));
                    return p;
                  });
}

void ChuteStepper::cell_fields() {
  const Grid g = g_;
  const ConstView us = s_["s_u"].view(), vs = s_["s_v"].view(), uf = s_["f_u"].view(), vf = s_["f_v"].view();
  const ConstView phi = s_["s_phi"].view(), p = s_["f_p"].view(), Pi = s_["s_pi"].view();
  const View suc = s_["s_uc"].view(), svc = s_["s_vc"].view(), fuc = s_["f_uc"].view(), fvc = s_["f_vc"].view();
  const View dux = s_["du_x"].view(), duy = s_["du_y"].view(), ps = s_["s_p"].view(), om = s_["f_vorticity"].view();
  const double floor = opt_.phi_min;
  const_cast<ChuteStepper*>(this)->fill_face_ghosts("f_u", "f_v", false);
  parallel_for("chute_cell_fields", cell_box(g.n), [=](int i, int j, int) {
    suc(i, j) = 0.5 * (us(i, j) + us(i + 1, j));
    svc(i, j) = 0.5 * (vs(i, j) + vs(i, j + 1));
    fuc(i, j) = 0.5 * (uf(i, j) + uf(i + 1, j));
    fvc(i, j) = 0.5 * (vf(i, j) + vf(i, j + 1));
    dux(i, j) = suc(i, j) - fuc(i, j);
    duy(i, j) = svc(i, j) - fvc(i, j);
    ps(i, j) = phi(i, j) > floor ? p(i, j) + Pi(i, j) / phi(i, j) : p(i, j);
    // dv/dx - du/dy at the cell centre, from the mean of its four corners.
    double w = 0;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) {
        const int ci = i + a, cj = j + b;
        w += (vf(ci, cj) - vf(ci - 1, cj)) / g.h[0] - (uf(ci, cj) - uf(ci, cj - 1)) / g.h[1];
      }
    om(i, j) = 0.25 * w;
  });
}

}  // namespace slurry
