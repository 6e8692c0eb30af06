// The Bell-Colella-Glaz step of the incompressible stepper (Bell, Colella & Glaz 1989, J. Comput.
// Phys. 85, 257; with the approximate projection of Almgren, Bell & Szymczak 1996):
//  1. the forcing f = g - Gp^n / rho + viscous and hoop terms at t^n, per cell;
//  2. normal velocities extrapolated to the faces at t^{n+1/2} (Taylor series in space and time:
//     van Leer slopes, the normal and transverse upwind advection, f) and MAC-projected;
//  3. every component extrapolated the same way and upwinded by those face velocities: the
//     advective term at t^{n+1/2} in flux form;
//  4. one semi-implicit stage (Crank-Nicolson viscosity) and one approximate projection.
// Two Poisson solves per step as with Heun, but one viscous solve per component instead of two
// and one evaluation of the explicit terms.

#include <cmath>

#include "core/parallel.hpp"
#include "kernels/bcg_edge_state.hpp"
#include "solvers/ns_stepper.hpp"

namespace slurry {


// Steps 2 and 3: the MAC-projected face velocities at t^{n+1/2} go to U_pre_, the advective
// terms -(1/V) sum_f A_f U_f q_f to e2_.
void NsStepper::bcg_advection(double dt) {
  const Grid g = s_.grid();
  for (int c = 0; c < nc_; ++c) {
    fill_ghosts(s_[vel_[std::size_t(c)]].view(), g, bc_, role(c));
    fill_ghosts(s_[e1_[std::size_t(c)]].view(), g, bc_, role(c));
  }
  ConstView vel[3] = {};
  for (int d = 0; d < g.dim; ++d) vel[d] = s_[vel_[std::size_t(d)]].view();
  const ConstView m = fluid();
  const bool masks = has_solid_;

  // Normal velocities on their faces, then the exact projection.
  for (int d = 0; d < g.dim; ++d) {
    const bcg::EdgeState es{g, vel[d], s_[e1_[std::size_t(d)]].view(), {vel[0], vel[1], vel[2]}, dt, opt_.advection};
    const ConstView Un = s_[face_field("U_adv_", d)].view();
    const View U = s_[face_field("U_pre_", d)].view();
    const ConstView Ub = s_[face_field("U_in_", d)].view();
    const Box faces = face_box(g.n, d);
    const int n = g.n[d];
    const bool periodic = bc_.periodic(d);
    const bool open_lo = bc_.face[std::size_t(2 * d)].type == BcType::outflow;
    const bool open_hi = bc_.face[std::size_t(2 * d + 1)].type == BcType::outflow;
    parallel_for("bcg_edge_velocity", faces, [=](int i, int j, int k) {
      const int f = d == 0 ? i : d == 1 ? j : k;
      int lo[3] = {i, j, k};
      lo[d] -= 1;
      // Boundary faces: prescribed (walls 0, inflow U_in_), or an outflow's extrapolated state.
      const bool boundary = !periodic && (f == 0 || f == n);
      const bool open = (f == 0 && open_lo) || (f == n && open_hi);
      const bool solid = masks && (m(i, j, k) < 0.5 || m(lo[0], lo[1], lo[2]) < 0.5);
      U(i, j, k) = solid ? 0.0 : (boundary && !open) ? Ub(i, j, k) : es.upwind(d, i, j, k, Un(i, j, k));
    });
  }
  // The source of the phase's projection holds for these face velocities too (S at t^{n+1/2}).
  proj_.set_absolute_tolerance(opt_.divergence_floor * sqrt_volume_);
  proj_.project(s_[face_field("U_pre_", 0)].view(), s_[face_field("U_pre_", 1)].view(),
                g.dim == 3 ? s_[face_field("U_pre_", 2)].view() : View{}, s_[cell_field("phi_adv__next")].view(),
                source(), 1.0);

  // Every component upwinded by the projected face velocities, in flux form.
  const ConstView ux = s_[face_field("U_pre_", 0)].view(), uy = s_[face_field("U_pre_", 1)].view();
  const ConstView uz = g.dim == 3 ? s_[face_field("U_pre_", 2)].cview() : ConstView{};
  // The flux U q_f of each face once (into U_post_, free until the stage's projection), then
  // each cell's net outflow of them.
  for (int c = 0; c < nc_; ++c) {
    const bcg::EdgeState es{g, s_[vel_[std::size_t(c)]].view(), s_[e1_[std::size_t(c)]].view(), {vel[0], vel[1], vel[2]}, dt, opt_.advection};
    View F[3] = {};
    for (int d = 0; d < g.dim; ++d) {
      F[d] = s_[face_field("U_post_", d)].view();
      const View Fd = F[d];
      const ConstView Ud = d == 0 ? ux : d == 1 ? uy : uz;
      parallel_for("bcg_face_flux", face_box(g.n, d), [=](int i, int j, int k) {
        const double U = Ud(i, j, k);
        Fd(i, j, k) = U == 0.0 ? 0.0 : U * es.upwind(d, i, j, k, U);
      });
    }
    const View o = s_[e2_[std::size_t(c)]].view();
    const ConstView Fx = F[0], Fy = F[1], Fz = F[2];
    parallel_for("bcg_advective_term", cell_box(g.n), [=](int i, int j, int k) {
      if (masks && m(i, j, k) < 0.5) { o(i, j, k) = 0.0; return; }
      const ConstView Fl[3] = {Fx, Fy, Fz};
      double net = 0.0;
      for (int d = 0; d < g.dim; ++d) {
        const int di = d == 0, dj = d == 1, dk = d == 2;
        net += g.face_area(d, i + di, j + dj, k + dk) * Fl[d](i + di, j + dj, k + dk) - g.face_area(d, i, j, k) * Fl[d](i, j, k);
      }
      o(i, j, k) = -net / g.cell_volume(i, j, k);
    });
  }
}

SolveStats NsStepper::step_bcg(double dt) {
  const Grid g = s_.grid();
  // 1. The forcing at t^n: everything but advection (the explicit viscous term when explicit;
  //    with Crank-Nicolson its explicit half is added below).
  copy_field(cell_field("phi_adv"), cell_field("phi_adv__next"));
  explicit_part(vel_, e1_, "U_adv_", false);
  implicit_operator_at_old(vel_);
  if (!lold_.empty() && theta_step_ == 0.5) {
    const ConstView rho = variable_ ? s_[cell_field("rho")].cview() : ConstView{};
    const bool variable = variable_;
    const double rho0 = opt_.rho, w = 1.0 / (1.0 - theta_step_);
    for (int c = 0; c < nc_; ++c) {
      const View f = s_[e1_[std::size_t(c)]].view();
      const ConstView lo = s_[lold_[std::size_t(c)]].view();
      parallel_for("bcg_forcing_viscous", cell_box(g.n), [=](int i, int j, int k) {
        f(i, j, k) += w * lo(i, j, k) / (variable ? rho(i, j, k) : rho0);
      });
    }
  }
  // 2-3. Face velocities at t^{n+1/2} and the advective terms.
  bcg_advection(dt);
  // E = the forcing without its implicit viscous part, plus advection (the forcing as it is when
  // no Crank-Nicolson half was added to it).
  if (!lold_.empty() && theta_step_ == 0.5) explicit_part(vel_, e1_, "U_adv_", false);
  for (int c = 0; c < nc_; ++c) {
    const View e = s_[e1_[std::size_t(c)]].view();
    const ConstView a = s_[e2_[std::size_t(c)]].view();
    parallel_for("bcg_explicit_part", cell_box(g.n), [=](int i, int j, int k) { e(i, j, k) += a(i, j, k); });
  }
  // 4. One stage, one approximate projection; its face velocities advect the next step.
  predict(next_, false, dt);
  const SolveStats st = project(next_, dt, true);
  faces_from_projection("U_adv_next_", dt);
  return st;
}

}  // namespace slurry
