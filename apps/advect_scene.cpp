#include "apps/advect_scene.hpp"

#include <cmath>

#include "apps/common_keys.hpp"
#include "core/boundary.hpp"
#include "core/parallel.hpp"
#include "solvers/scalar_advection.hpp"

namespace slurry {

Schema advect_schema() {
  Schema s;
  s.choice("advect.velocity", "translate", {"translate", "vortex"},
           "prescribed velocity: uniform translation, or LeVeque's reversing vortex (2-D, 3-D in x-y)");
  s.real_array("advect.u", "[1.0, 1.0]", "m/s", "translation velocity (velocity = translate)").length(2, 3);
  s.real("advect.vortex_speed", 1.0, "m/s", "peak speed U0 of the vortex").positive();
  s.real("advect.period", 1.0, "s", "vortex period T: the flow reverses at T/2 and the blob returns at T").positive();
  s.choice("advect.scheme", "van_leer", {"upwind", "minmod", "van_leer", "superbee", "central"},
           "face reconstruction: upwind (1st order, Euler); TVD MUSCL limiters or unlimited central (2nd order, SSP-RK2)");
  s.real_array("advect.blob.center", "[0.35, 0.35]", "m", "centre of the Gaussian blob").length(2, 3);
  s.real("advect.blob.sigma", 0.08, "m", "width of the blob: c = A exp(-|x - x0|^2 / sigma^2)").positive();
  s.real("advect.blob.amplitude", 1.0, "1", "peak value A of the blob (0: no blob)").non_negative();
  s.real_array("advect.square.center", "[0.65, 0.65]", "m", "centre of the square (a cube in 3-D)").length(2, 3);
  s.real("advect.square.half_width", 0.1, "m", "half the side of the square (0: no square)").non_negative();
  s.real("advect.square.value", 1.0, "1", "value inside the square").non_negative();
  return s;
}

namespace {

struct Shape {
  std::array<double, 3> blob_c{0, 0, 0}, square_c{0, 0, 0};
  double sigma = 1, amplitude = 0, half = 0, value = 0;
};

class AdvectModel final : public Model {
 public:
  explicit AdvectModel(Scene& scene)
      : recon_(reconstruction(scene.get_string("advect.scheme"))),
        grid_(read_grid(scene, 2)),  // the advection stencil reads two cells upwind
        store_(grid_) {
    if (scene.has_errors()) scene.throw_if_errors();
    bc_ = read_boundaries(scene, grid_);
    vortex_ = scene.get_string("advect.velocity") == "vortex";
    const auto u = scene.get_real_array("advect.u");
    for (std::size_t d = 0; d < u.size(); ++d) u_[d] = u[d];
    U0_ = scene.get_real("advect.vortex_speed");
    T_ = scene.get_real("advect.period");
    cfl_ = scene.get_real("time.cfl");
    dt_fixed_ = scene.get_real("time.dt");
    const auto bc = scene.get_real_array("advect.blob.center");
    const auto sc = scene.get_real_array("advect.square.center");
    for (std::size_t d = 0; d < 3; ++d) {
      if (d < bc.size()) shape_.blob_c[d] = bc[d];
      if (d < sc.size()) shape_.square_c[d] = sc[d];
    }
    shape_.sigma = scene.get_real("advect.blob.sigma");
    shape_.amplitude = scene.get_real("advect.blob.amplitude");
    shape_.half = scene.get_real("advect.square.half_width");
    shape_.value = scene.get_real("advect.square.value");

    const std::size_t dim = std::size_t(grid_.dim);
    {
      if (u.size() != dim) scene.error("advect.u", "needs " + std::to_string(dim) + " entries");
      if (bc.size() != dim) scene.error("advect.blob.center", "needs " + std::to_string(dim) + " entries");
      if (sc.size() != dim) scene.error("advect.square.center", "needs " + std::to_string(dim) + " entries");
      if (grid_.axisymmetric() && vortex_)
        scene.error("advect.velocity", "the vortex is defined on Cartesian grids only");
      if (grid_.axisymmetric() && !vortex_ && u[0] != 0.0)
        scene.error("advect.u", "a uniform radial velocity is not divergence-free: u_r must be 0 on an axisymmetric grid");
    }
    scene.throw_if_errors();

    store_.add("c", "1");
    store_.add("u_face_x", "m/s");
    store_.add("u_face_y", "m/s");
    if (grid_.dim == 3) store_.add("u_face_z", "m/s");
    solver_ = std::make_unique<ScalarAdvection>(store_, "c", recon_, bc_, [this](double t) { set_velocity(t); });
  }

  std::string name() const override { return "advect"; }
  FieldStore& fields() override { return store_; }
  std::vector<std::string> output_fields() const override { return {"c"}; }
  std::vector<std::string> state_fields() const override { return {"c"}; }

  void initialise() override {
    const Grid g = grid_;
    const View c = store_["c"].view();
    const Shape s = shape_;
    const auto len = lengths();
    const Box box = cell_box(g.n);
    parallel_for("advect_initial", box, [=](int i, int j, int k) {
      c(i, j, k) = initial_value(g, s, len, {g.centre(0, i), g.centre(1, j), g.centre(2, k)});
    });
  }

  DtLimit stable_dt(double t) override {
    const double dt = solver_->stable_dt(t, cfl_);
    if (dt_fixed_ > 0) return {dt_fixed_, "fixed dt"};
    char buf[64];
    std::snprintf(buf, sizeof buf, "advective CFL %.3g", cfl_);
    return {dt, buf};
  }

  void step(double t, double dt) override { solver_->step(t, dt); }
  std::vector<std::pair<std::string, std::string>> candidates() const override {
    return {{"c", solver_->candidate()}};
  }
  void commit() override { solver_->commit(); }
  double reference_scale(const std::string&) const override {
    return std::max({shape_.amplitude, shape_.value, 1e-300});
  }

  std::vector<std::string> warnings() const override {
    std::vector<std::string> w;
    if (dt_fixed_ == 0 && cfl_ > solver_->cfl_limit())
      w.push_back("time.cfl = " + std::to_string(cfl_) + " exceeds this scheme's stability limit " +
                  std::to_string(solver_->cfl_limit()) + ": expect a blow-up");
    if (recon_ == Reconstruction::central)
      w.push_back("advect.scheme = central is unlimited: it does not keep c within its initial bounds");
    return w;
  }

  std::vector<Result> results(double t) override {
    std::vector<Result> r;
    const Grid g = grid_;
    const ConstView c = store_["c"].view();
    const Box box = cell_box(g.n);
    struct MinMax { double lo, hi, mass; };
    const MinMax mm = parallel_reduce(
        "advect_bounds", box, MinMax{INFINITY, -INFINITY, 0.0},
        [](MinMax a, MinMax b) { return MinMax{std::min(a.lo, b.lo), std::max(a.hi, b.hi), a.mass + b.mass}; },
        [=](int i, int j, int k) { const double v = c(i, j, k); return MinMax{v, v, v * g.cell_volume(i, j, k)}; });
    r.push_back({"c_min", mm.lo, "1"});
    r.push_back({"c_max", mm.hi, "1"});
    r.push_back({"mass", mm.mass, "m^3"});  // integral of c dV (per metre of depth in 2-D)

    // The exact solution is known for a translation on a periodic box at any time, and for the
    // vortex at whole periods.
    std::array<double, 3> shift{0, 0, 0};
    bool known = false;
    if (!vortex_) {
      known = true;
      for (int d = 0; d < g.dim; ++d) {
        if (u_[d] != 0.0 && !bc_.periodic(d)) known = false;
        shift[d] = u_[d] * t;
      }
    } else {
      const double periods = t / T_;
      known = std::fabs(periods - std::round(periods)) < 1e-12 * std::max(1.0, periods);
    }
    if (!known) return r;
    const Shape s = shape_;
    const auto len = lengths();
    struct Err { double l1, l2, linf, vol; };
    const Err e = parallel_reduce(
        "advect_error", box, Err{0, 0, 0, 0},
        [](Err a, Err b) { return Err{a.l1 + b.l1, a.l2 + b.l2, std::max(a.linf, b.linf), a.vol + b.vol}; },
        [=](int i, int j, int k) {
          const double x = g.centre(0, i) - shift[0], y = g.centre(1, j) - shift[1], z = g.centre(2, k) - shift[2];
          const double exact = initial_value(g, s, len, {x, y, z});
          const double diff = std::fabs(c(i, j, k) - exact), V = g.cell_volume(i, j, k);
          return Err{diff * V, diff * diff * V, diff, V};
        });
    r.push_back({"error_l1", e.l1 / e.vol, "1"});
    r.push_back({"error_l2", std::sqrt(e.l2 / e.vol), "1"});
    r.push_back({"error_linf", e.linf, "1"});
    return r;
  }

 private:
  static Reconstruction reconstruction(const std::string& s) {
    if (s == "upwind") return Reconstruction::upwind;
    if (s == "minmod") return Reconstruction::minmod;
    if (s == "superbee") return Reconstruction::superbee;
    if (s == "central") return Reconstruction::central;
    return Reconstruction::van_leer;
  }

  // Period lengths for the minimum-image distance (0 where the direction is not periodic).
  std::array<double, 3> lengths() const {
    std::array<double, 3> len{0, 0, 0};
    for (int d = 0; d < grid_.dim; ++d)
      if (bc_.periodic(d)) len[d] = grid_.hi[d] - grid_.lo[d];
    return len;
  }

  static double initial_value(const Grid& g, const Shape& s, const std::array<double, 3>& len,
                              std::array<double, 3> x) {
    double r2 = 0, linf = 0;
    for (int d = 0; d < g.dim; ++d) {
      if (len[d] > 0) x[d] = g.lo[d] + std::fmod(std::fmod(x[d] - g.lo[d], len[d]) + len[d], len[d]);
      double db = x[d] - s.blob_c[d], ds = x[d] - s.square_c[d];
      if (len[d] > 0) {
        db -= len[d] * std::round(db / len[d]);
        ds -= len[d] * std::round(ds / len[d]);
      }
      r2 += db * db;
      linf = std::max(linf, std::fabs(ds));
    }
    const double blob = s.amplitude * std::exp(-r2 / (s.sigma * s.sigma));
    const double square = linf < s.half ? s.value : 0.0;
    return std::max(blob, square);
  }

  void set_velocity(double t) {
    const Grid g = grid_;
    const View ux = store_["u_face_x"].view(), uy = store_["u_face_y"].view();
    const View uz = g.dim == 3 ? store_["u_face_z"].view() : View{};
    Box faces;
    faces.lo = {0, 0, 0};
    faces.hi = {g.n[0] + 1, g.n[1] + 1, g.dim == 3 ? g.n[2] + 1 : 1};
    if (!vortex_) {
      const auto u = u_;
      parallel_for("advect_translate", faces, [=](int i, int j, int k) {
        ux(i, j, k) = u[0];
        uy(i, j, k) = u[1];
        if (g.dim == 3) uz(i, j, k) = u[2];
      });
      return;
    }
    const double Lx = g.hi[0] - g.lo[0], Ly = g.hi[1] - g.lo[1];
    const double amp = U0_ * (Ly / pi) * std::cos(pi * t / T_);
    auto psi = [=](double x, double y) {
      const double sx = std::sin(pi * (x - g.lo[0]) / Lx), sy = std::sin(pi * (y - g.lo[1]) / Ly);
      return amp * sx * sx * sy * sy;
    };
    parallel_for("advect_vortex", faces, [=](int i, int j, int k) {
      const double xm = g.face(0, i), xp = g.face(0, i + 1), ym = g.face(1, j), yp = g.face(1, j + 1);
      ux(i, j, k) = (psi(xm, yp) - psi(xm, ym)) / g.h[1];
      uy(i, j, k) = -(psi(xp, ym) - psi(xm, ym)) / g.h[0];
      if (g.dim == 3) uz(i, j, k) = 0.0;
    });
  }

  Reconstruction recon_;
  Grid grid_;
  FieldStore store_;
  BoundarySet bc_;
  bool vortex_ = false;
  std::array<double, 3> u_{0, 0, 0};
  double U0_ = 1, T_ = 1, cfl_ = 0.4, dt_fixed_ = 0;
  Shape shape_;
  std::unique_ptr<ScalarAdvection> solver_;
};

}  // namespace

std::unique_ptr<Model> make_advect(Scene& scene) { return std::make_unique<AdvectModel>(scene); }

}  // namespace slurry
