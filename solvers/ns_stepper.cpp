#include "solvers/ns_stepper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.hpp"

namespace slurry {

namespace {
const char* face_name3(const char* prefix, int d, std::string& buf) {
  buf = std::string(prefix) + (d == 0 ? "x" : d == 1 ? "y" : "z");
  return buf.c_str();
}
FieldRole role(int d) { return d == 0 ? FieldRole::velocity_x : d == 1 ? FieldRole::velocity_y : FieldRole::velocity_z; }
}  // namespace

NsStepper::NsStepper(FieldStore& store, const BoundarySet& bc, NsOptions options)
    : s_(store), bc_(bc), opt_(options), proj_(store.grid(), bc, options.pressure) {
  const Grid& g = s_.grid();
  const char* names[3] = {"u", "v", "w"};
  for (int d = 0; d < g.dim; ++d) {
    vel_.push_back(names[d]);
    stage_.push_back(std::string(names[d]) + "__stage");
    next_.push_back(std::string(names[d]) + "__next");
    s_.add(stage_.back(), "m/s");
    s_.add(next_.back(), "m/s");
  }
  std::string buf;
  for (int d = 0; d < g.dim; ++d) {
    s_.add(face_name3("U_adv_", d, buf), "m/s");
    s_.add(face_name3("U_pre_", d, buf), "m/s");
    s_.add(face_name3("U_post_", d, buf), "m/s");
    s_.add(face_name3("beta_", d, buf), "m^3/kg");
    for (double& v : s_[buf].storage()) v = 1.0;  // constant density: beta = 1 (phi is dt p / rho)
  }
  s_.add("phi", "m^2/s");
  proj_.set_coefficient(s_["beta_x"].view(), s_["beta_y"].view(), g.dim == 3 ? s_["beta_z"].cview() : ConstView{});
}

double NsStepper::stable_dt(double cfl) const {
  const Grid g = s_.grid();
  ConstView c[3];
  for (int d = 0; d < g.dim; ++d) c[d] = s_[vel_[std::size_t(d)]].view();
  const ConstView cx = c[0], cy = c[1], cz = c[2];
  const double rate = parallel_reduce(
      "ns_cfl", cell_box(g.n), 0.0, [](double a, double b) { return std::max(a, b); },
      [=](int i, int j, int k) {
        double r = std::fabs(cx(i, j, k)) / g.h[0] + std::fabs(cy(i, j, k)) / g.h[1];
        if (g.dim == 3) r += std::fabs(cz(i, j, k)) / g.h[2];
        return r;
      });
  double inv_h2 = 0;
  for (int d = 0; d < g.dim; ++d) inv_h2 += 1.0 / (g.h[d] * g.h[d]);
  const double viscous = 0.5 / (2.0 * opt_.nu * inv_h2);  // explicit diffusion with SSP-RK2
  const double advective = rate > 0 ? cfl / rate : std::numeric_limits<double>::infinity();
  return std::min(advective, viscous);
}

// Face velocities (prefix + x/y/z) as the average of the two cells beside each face.
void NsStepper::face_velocities(const std::vector<std::string>& cell, const char* prefix) {
  const Grid g = s_.grid();
  std::string buf;
  for (int d = 0; d < g.dim; ++d) {
    fill_ghosts(s_[cell[std::size_t(d)]].view(), g, bc_, role(d));
    const ConstView q = s_[cell[std::size_t(d)]].view();
    const View U = s_[face_name3(prefix, d, buf)].view();
    Box faces = cell_box(g.n);
    faces.hi[d] += 1;
    const int n = g.n[d];
    const bool periodic = bc_.periodic(d);
    parallel_for("ns_face_velocity", faces, [=](int i, int j, int k) {
      int lo[3] = {i, j, k};
      lo[d] -= 1;
      const int f = d == 0 ? i : d == 1 ? j : k;
      // Walls: the normal velocity is the wall's (0 for no-slip and free-slip).
      U(i, j, k) = (!periodic && (f == 0 || f == n)) ? 0.0 : 0.5 * (q(i, j, k) + q(lo[0], lo[1], lo[2]));
    });
  }
}

SolveStats NsStepper::approximate_projection(const std::vector<std::string>& cell) {
  const Grid g = s_.grid();
  face_velocities(cell, "U_pre_");
  std::string buf;
  for (int d = 0; d < g.dim; ++d) {
    const ConstView a = s_[face_name3("U_pre_", d, buf)].view();
    const View b = s_[face_name3("U_post_", d, buf)].view();
    Box faces = cell_box(g.n);
    faces.hi[d] += 1;
    parallel_for("ns_copy_faces", faces, [=](int i, int j, int k) { b(i, j, k) = a(i, j, k); });
  }
  const SolveStats st = proj_.project(s_["U_post_x"].view(), s_["U_post_y"].view(),
                                      g.dim == 3 ? s_["U_post_z"].view() : View{}, s_["phi"].view());
  for (int d = 0; d < g.dim; ++d) {
    const ConstView pre = s_[face_name3("U_pre_", d, buf)].view(), post = s_[face_name3("U_post_", d, buf)].view();
    const View q = s_[cell[std::size_t(d)]].view();
    parallel_for("ns_cell_correction", cell_box(g.n), [=](int i, int j, int k) {
      int hi[3] = {i, j, k};
      hi[d] += 1;
      q(i, j, k) += 0.5 * ((post(i, j, k) - pre(i, j, k)) + (post(hi[0], hi[1], hi[2]) - pre(hi[0], hi[1], hi[2])));
    });
  }
  return st;
}

SolveStats NsStepper::project_initial() { return approximate_projection(vel_); }

// out = w_old u^n + (1 - w_old) (in + dt P F(in)): the tendency F (advection and viscosity) is
// projected, not the velocity. Projecting the whole velocity at every stage instead re-applies
// the (not idempotent) approximate projection to u and costs the method its second order in time
// (measured: order 0.99; test ns.taylor_green_second_order_in_time).
SolveStats NsStepper::stage(const std::vector<std::string>& in, const std::vector<std::string>& out, double dt,
                             double w_old) {
  const Grid g = s_.grid();
  // Exactly divergence-free advecting velocities from the stage's input.
  face_velocities(in, "U_adv_");
  proj_.project(s_["U_adv_x"].view(), s_["U_adv_y"].view(), g.dim == 3 ? s_["U_adv_z"].view() : View{}, s_["phi"].view());
  const ConstView ux = s_["U_adv_x"].view(), uy = s_["U_adv_y"].view();
  const ConstView uz = g.dim == 3 ? s_["U_adv_z"].cview() : ConstView{};
  const double nu = opt_.nu;
  for (int d = 0; d < g.dim; ++d) {
    fill_ghosts(s_[in[std::size_t(d)]].view(), g, bc_, role(d));
    const ConstView q = s_[in[std::size_t(d)]].view();
    const View o = s_[out[std::size_t(d)]].view();
    auto kernel = [=](auto tag, int i, int j, int k) {
      constexpr Reconstruction R = decltype(tag)::value;
      double lap = (q(i + 1, j, k) - 2 * q(i, j, k) + q(i - 1, j, k)) / (g.h[0] * g.h[0]) +
                   (q(i, j + 1, k) - 2 * q(i, j, k) + q(i, j - 1, k)) / (g.h[1] * g.h[1]);
      if (g.dim == 3) lap += (q(i, j, k + 1) - 2 * q(i, j, k) + q(i, j, k - 1)) / (g.h[2] * g.h[2]);
      o(i, j, k) = advective_tendency<R>(g, q, ux, uy, uz, i, j, k) + nu * lap;
    };
    auto launch = [&](auto tag) {
      parallel_for("ns_tendency", cell_box(g.n), [=](int i, int j, int k) { kernel(tag, i, j, k); });
    };
    switch (opt_.advection) {
      case Reconstruction::upwind: launch(std::integral_constant<Reconstruction, Reconstruction::upwind>{}); break;
      case Reconstruction::minmod: launch(std::integral_constant<Reconstruction, Reconstruction::minmod>{}); break;
      case Reconstruction::van_leer: launch(std::integral_constant<Reconstruction, Reconstruction::van_leer>{}); break;
      case Reconstruction::superbee: launch(std::integral_constant<Reconstruction, Reconstruction::superbee>{}); break;
      case Reconstruction::central: launch(std::integral_constant<Reconstruction, Reconstruction::central>{}); break;
    }
  }
  // The tendency's face average is projected exactly, its cells approximately; with no normal
  // flow through walls the tendency's boundary faces are 0 as well.
  const SolveStats st = approximate_projection(out);
  const double w_new = 1.0 - w_old;
  for (int d = 0; d < g.dim; ++d) {
    const ConstView q = s_[in[std::size_t(d)]].view(), q0 = s_[vel_[std::size_t(d)]].view();
    const View o = s_[out[std::size_t(d)]].view();
    parallel_for("ns_stage_update", cell_box(g.n), [=](int i, int j, int k) {
      o(i, j, k) = w_old * q0(i, j, k) + w_new * (q(i, j, k) + dt * o(i, j, k));
    });
  }
  return st;
}

SolveStats NsStepper::step(double dt) {
  stage(vel_, stage_, dt, 0.0);
  return stage(stage_, next_, dt, 0.5);
}

void NsStepper::commit() {
  for (std::size_t d = 0; d < vel_.size(); ++d) s_.swap(vel_[d], next_[d]);
}

}  // namespace slurry
