#include "solvers/scalar_advection.hpp"

#include <algorithm>
#include <limits>

#include "core/parallel.hpp"

namespace slurry {

ScalarAdvection::ScalarAdvection(FieldStore& store, std::string scalar, Reconstruction recon,
                                 BoundarySet bc, std::function<void(double)> set_velocity)
    : store_(store), q_(std::move(scalar)), stage_(q_ + "__stage"), next_(q_ + "__next"),
      recon_(recon), time_(recon == Reconstruction::upwind ? TimeScheme::euler : TimeScheme::ssp_rk2),
      bc_(bc), set_velocity_(std::move(set_velocity)) {
  const std::string unit = store_[q_].unit();
  store_.add(next_, unit);
  if (time_ == TimeScheme::ssp_rk2) store_.add(stage_, unit);
}

double ScalarAdvection::cfl_limit() const { return time_ == TimeScheme::euler ? 1.0 : 0.5; }

double ScalarAdvection::stable_dt(double t, double cfl) {
  set_velocity_(t);
  const Grid& g = store_.grid();
  const ConstView ux = store_["u_face_x"].view(), uy = store_["u_face_y"].view();
  const ConstView uz = g.dim == 3 ? store_["u_face_z"].cview() : ConstView{};
  const Box box = cell_box(g.n);
  const double rate = parallel_reduce(
      "advection_rate", box, 0.0, [](double a, double b) { return std::max(a, b); },
      [=](int i, int j, int k) { return outflow_rate(g, ux, uy, uz, i, j, k); });
  return rate > 0 ? cfl / rate : std::numeric_limits<double>::infinity();
}

// out = w_old * q^n + (1 - w_old) * (in + dt L(in))
template <Reconstruction R>
void ScalarAdvection::stage(const std::string& in, const std::string& out, double dt, double w_old) {
  const Grid g = store_.grid();
  fill_ghosts(store_[in].view(), g, bc_, FieldRole::scalar);
  const ConstView qin = store_[in].view(), qold = store_[q_].view();
  const ConstView ux = store_["u_face_x"].view(), uy = store_["u_face_y"].view();
  const ConstView uz = g.dim == 3 ? store_["u_face_z"].cview() : ConstView{};
  const View qout = store_[out].view();
  const double w_new = 1.0 - w_old;
  const Box box = cell_box(g.n);
  parallel_for("advection_stage", box, [=](int i, int j, int k) {
    const double euler = qin(i, j, k) + dt * advective_tendency<R>(g, qin, ux, uy, uz, i, j, k);
    qout(i, j, k) = w_old * qold(i, j, k) + w_new * euler;
  });
}

void ScalarAdvection::stage_dispatch(const std::string& in, const std::string& out, double dt, double w_old) {
  switch (recon_) {
    case Reconstruction::upwind: return stage<Reconstruction::upwind>(in, out, dt, w_old);
    case Reconstruction::minmod: return stage<Reconstruction::minmod>(in, out, dt, w_old);
    case Reconstruction::van_leer: return stage<Reconstruction::van_leer>(in, out, dt, w_old);
    case Reconstruction::superbee: return stage<Reconstruction::superbee>(in, out, dt, w_old);
    case Reconstruction::central: return stage<Reconstruction::central>(in, out, dt, w_old);
  }
}

void ScalarAdvection::step(double t, double dt) {
  set_velocity_(t);
  if (time_ == TimeScheme::euler) {
    stage_dispatch(q_, next_, dt, 0.0);
    return;
  }
  stage_dispatch(q_, stage_, dt, 0.0);
  set_velocity_(t + dt);
  stage_dispatch(stage_, next_, dt, 0.5);
}

void ScalarAdvection::commit() { store_.swap(q_, next_); }

}  // namespace slurry
