#include "apps/ns_scene.hpp"

#include <cmath>
#include <cstdio>

#include "apps/common_keys.hpp"
#include "core/parallel.hpp"
#include "solvers/ns_stepper.hpp"

namespace slurry {

Schema ns_schema() {
  Schema s;
  s.real("ns.nu", 1e-3, "m^2/s", "kinematic viscosity (explicit: it limits dt to h^2 / (8 nu) in 2-D)").positive();
  s.choice("ns.scheme", "van_leer", {"upwind", "minmod", "van_leer", "superbee", "central"},
           "reconstruction of the advected velocity");
  s.choice("ns.initial", "taylor_green", {"taylor_green", "rest"},
           "initial velocity: the Taylor-Green vortex u = -U0 cos(x/L0) sin(y/L0), v = U0 sin(x/L0) cos(y/L0), or rest");
  s.real("ns.U0", 1.0, "m/s", "Taylor-Green amplitude").positive();
  s.real("ns.L0", 1.0, "m", "Taylor-Green length: the periodic box is 2 pi L0 wide").positive();
  s.real("ns.pressure_tol", 1e-10, "1", "relative residual of the pressure solves").range(1e-15, 1e-2);
  return s;
}

namespace {

class NsModel final : public Model {
 public:
  explicit NsModel(Scene& scene) : grid_(read_grid(scene, 2)), store_(grid_) {
    if (scene.has_errors()) scene.throw_if_errors();
    bc_ = read_boundaries(scene, grid_);
    if (grid_.axisymmetric()) scene.error("grid.geometry", "the ns scene runs on Cartesian grids (axisymmetric: issue 4)");
    for (int f = 0; f < 2 * grid_.dim; ++f) {
      const BcType t = bc_.face[std::size_t(f)].type;
      if (t != BcType::periodic && t != BcType::no_slip && t != BcType::free_slip)
        scene.error(std::string("boundary.") + face_name(f) + ".type",
                    "the ns scene supports periodic, no_slip and free_slip faces so far");
      if (t == BcType::no_slip && bc_.face[std::size_t(f)].velocity != std::array<double, 3>{0, 0, 0})
        scene.error(std::string("boundary.") + face_name(f) + ".velocity", "moving walls are not supported yet");
    }
    nu_ = scene.get_real("ns.nu");
    U0_ = scene.get_real("ns.U0");
    L0_ = scene.get_real("ns.L0");
    tg_ = scene.get_string("ns.initial") == "taylor_green";
    cfl_ = scene.get_real("time.cfl");
    dt_fixed_ = scene.get_real("time.dt");
    const std::string sch = scene.get_string("ns.scheme");
    NsOptions o;
    o.nu = nu_;
    o.advection = sch == "upwind" ? Reconstruction::upwind : sch == "minmod" ? Reconstruction::minmod
                  : sch == "superbee" ? Reconstruction::superbee : sch == "central" ? Reconstruction::central
                                                                    : Reconstruction::van_leer;
    o.pressure.pcg = true;
    o.pressure.tol = scene.get_real("ns.pressure_tol");
    scene.throw_if_errors();
    store_.add("u", "m/s");
    store_.add("v", "m/s");
    if (grid_.dim == 3) store_.add("w", "m/s");
    ns_ = std::make_unique<NsStepper>(store_, bc_, o);
  }

  std::string name() const override { return "ns"; }
  FieldStore& fields() override { return store_; }
  std::vector<std::string> output_fields() const override {
    return grid_.dim == 3 ? std::vector<std::string>{"u", "v", "w", "phi"} : std::vector<std::string>{"u", "v", "phi"};
  }
  std::vector<std::string> state_fields() const override { return ns_->velocity(); }

  void initialise() override {
    const Grid g = grid_;
    const View u = store_["u"].view(), v = store_["v"].view();
    const double U0 = U0_, L0 = L0_, on = tg_ ? 1.0 : 0.0;
    const Box box = cell_box(g.n);
    parallel_for("ns_initial", box, [=](int i, int j, int k) {
      const double x = g.centre(0, i) / L0, y = g.centre(1, j) / L0;
      u(i, j, k) = -on * U0 * std::cos(x) * std::sin(y);
      v(i, j, k) = on * U0 * std::sin(x) * std::cos(y);
    });
    ns_->project_initial();
  }

  DtLimit stable_dt(double) override {
    if (dt_fixed_ > 0) return {dt_fixed_, "fixed dt"};
    const double dt = ns_->stable_dt(cfl_);
    char buf[80];
    std::snprintf(buf, sizeof buf, "advective CFL %.3g or viscous limit", cfl_);
    return {dt, buf};
  }
  void step(double, double dt) override {
    last_ = ns_->step(dt);
    if (!last_.converged) ++unconverged_;
  }
  std::vector<std::pair<std::string, std::string>> candidates() const override {
    std::vector<std::pair<std::string, std::string>> c;
    for (std::size_t d = 0; d < ns_->velocity().size(); ++d) c.push_back({ns_->velocity()[d], ns_->candidates()[d]});
    return c;
  }
  void commit() override { ns_->commit(); }
  double reference_scale(const std::string&) const override { return U0_; }

  std::vector<Result> results(double t) override {
    std::vector<Result> r;
    r.push_back({"unconverged_pressure_solves", double(unconverged_), "1"});
    const bool periodic_box = bc_.periodic(0) && bc_.periodic(1) &&
                              std::fabs(grid_.hi[0] - grid_.lo[0] - 2 * pi * L0_) < 1e-9 * L0_ &&
                              std::fabs(grid_.hi[1] - grid_.lo[1] - 2 * pi * L0_) < 1e-9 * L0_;
    if (!tg_ || !periodic_box || grid_.dim != 2) return r;
    const Grid g = grid_;
    const ConstView u = store_["u"].view(), v = store_["v"].view();
    const double decay = U0_ * std::exp(-2 * nu_ * t / (L0_ * L0_)), L0 = L0_;
    const Box box = cell_box(g.n);
    const double e = parallel_reduce(
        "ns_tg_error", box, 0.0, [](double a, double b) { return std::max(a, b); },
        [=](int i, int j, int k) {
          const double x = g.centre(0, i) / L0, y = g.centre(1, j) / L0;
          return std::max(std::fabs(u(i, j, k) + decay * std::cos(x) * std::sin(y)),
                          std::fabs(v(i, j, k) - decay * std::sin(x) * std::cos(y)));
        });
    r.push_back({"taylor_green_error_max", e, "m/s"});
    r.push_back({"taylor_green_amplitude_exact", decay, "m/s"});
    return r;
  }

 private:
  Grid grid_;
  FieldStore store_;
  BoundarySet bc_;
  double nu_ = 1e-3, U0_ = 1, L0_ = 1, cfl_ = 0.4, dt_fixed_ = 0;
  bool tg_ = true;
  long unconverged_ = 0;
  SolveStats last_;
  std::unique_ptr<NsStepper> ns_;
};

}  // namespace

std::unique_ptr<Model> make_ns(Scene& scene) { return std::make_unique<NsModel>(scene); }

}  // namespace slurry
