// The single-fluid projection stepper on the Taylor-Green vortex, whose exact solution decays as
// exp(-2 nu t): the velocity error must fall at second order in space (dt tied to h).
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>
#include <string>
#include <vector>

#include <filesystem>
#include <map>
#include <unistd.h>

#include "apps/driver.hpp"
#include "core/boundary.hpp"
#include "kernels/viscous_kernels.hpp"
#include "solvers/ns_stepper.hpp"

using namespace slurry;

namespace {

// The Taylor-Green velocity at t = 0 (U0 = L0 = 1) into new fields "u", "v".
void taylor_green_velocity(FieldStore& s) {
  const Grid& g = s.grid();
  View u = s.add("u", "m/s").view(), v = s.add("v", "m/s").view();
  for (int j = 0; j < g.n[1]; ++j)
    for (int i = 0; i < g.n[0]; ++i) {
      u(i, j) = -std::cos(g.centre(0, i)) * std::sin(g.centre(1, j));
      v(i, j) = std::sin(g.centre(0, i)) * std::cos(g.centre(1, j));
    }
}

struct TgResult {
  double error;   // max-norm velocity error at t_end
  bool converged;
};

TgResult taylor_green(int n, double nu, double t_end, double cfl, Reconstruction recon, bool bcg = false) {
  const double L = 2 * pi;
  const Grid g = Grid::make(Geometry::cartesian2, {n, n, 1}, {0, 0, 0}, {L, L, 0}, 2);
  FieldStore s(g);
  taylor_green_velocity(s);
  BoundarySet bc;  // periodic
  NsOptions o;
  o.mu = nu;
  o.advection = recon;
  o.bcg = bcg;
  if (bcg) o.viscous = ViscousScheme::crank_nicolson;
  o.pressure.pcg = true;
  o.pressure.tol = 1e-11;
  NsStepper ns(s, bc, o);
  ns.project_initial();
  // A fixed dt from the CFL number and the initial speed (|u| <= 1), landing on t_end.
  const double dt0 = std::min(cfl * g.h[0] / 2.0, ns.stable_dt(cfl).dt);
  const int steps = int(std::ceil(t_end / dt0));
  const double dt = t_end / steps;
  bool ok = true;
  for (int s_ = 0; s_ < steps; ++s_) {
    ok = ns.step(dt).converged && ok;
    ns.commit();
  }
  const double decay = std::exp(-2 * nu * t_end);
  const ConstView uu = s["u"].view(), vv = s["v"].view();
  double e = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      e = std::max(e, std::fabs(uu(i, j) + std::cos(g.centre(0, i)) * std::sin(g.centre(1, j)) * decay));
      e = std::max(e, std::fabs(vv(i, j) - std::sin(g.centre(0, i)) * std::cos(g.centre(1, j)) * decay));
    }
  return {e, ok};
}

}  // namespace

TEST_CASE("ns.taylor_green_second_order_in_space") {
  for (Reconstruction r : {Reconstruction::central, Reconstruction::van_leer}) {
    // Limited schemes converge from above 2 on these grids (their clipping of the extrema
    // vanishes with resolution); the unlimited central scheme shows the asymptotic order.
    const std::vector<int> grids = r == Reconstruction::central ? std::vector<int>{16, 32, 64, 128} : std::vector<int>{16, 32, 64};
    std::vector<double> e;
    for (int n : grids) {
      const TgResult res = taylor_green(n, 0.05, 0.5, 0.4, r);
      REQUIRE(res.converged);
      e.push_back(res.error);
    }
    const std::size_t m = e.size();
    const double o1 = std::log2(e[m - 3] / e[m - 2]), o2 = std::log2(e[m - 2] / e[m - 1]);
    MESSAGE(std::string(r == Reconstruction::central ? "central" : "van Leer") << ": max velocity error on the finest "
                                                                               << e[m - 1] << ", last orders " << o1 << " " << o2);
    CHECK(o2 > 1.8);
    CHECK(o2 < 3.2);
  }
}

TEST_CASE("ns.taylor_green_scene_and_cfl_blowup") {
  // The shipped scene through the driver; then the same scene with a fixed dt far past the
  // explicit limits: the blow-up must be detected and named, and the adaptive dt survives.
  const std::string scene = std::string(SLURRY_SOURCE_DIR) + "/scenes/taylor_green.toml";
  const auto dir = std::filesystem::temp_directory_path() / ("slurry_test_ns_scene_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  auto run = [&](const std::vector<std::string>& sets, const std::string& out) {
    LoadedScene l = load_scene_file(scene, sets);
    RunOptions opt;
    opt.out_dir = (dir / out).string();
    opt.quiet = true;
    const RunOutcome o = run_scene(l, opt);
    std::map<std::string, double> r;
    for (const auto& x : l.model->results(o.t)) r[x.name] = x.value;
    return std::make_pair(o, r);
  };
  const auto [ok, r] = run({"grid.n=[32,32]", "output.interval=0"}, "ok");
  REQUIRE(ok.code == exit_ok);
  CHECK(r.at("unconverged_pressure_solves") == 0.0);
  CHECK(r.at("taylor_green_error_max") < 0.03);  // 0.023 measured at 32^2; the order is tested above
  // The failing run breaks the advective CFL only: nu = 1e-3 m^2/s puts the explicit viscous
  // limit h^2 / (4 nu) at 9.6 s, and dt = 0.5 s is a twentieth of it but an advective CFL number
  // (|u| + |v|) dt / h of 2.5 (|u| + |v| = max(|sin(x + y)|, |sin(x - y)|) U0 <= U0). The adaptive
  // dt runs the same scene over the same 40 s.
  const double h = 2 * pi / 32, nu = 1e-3, dt = 0.5;
  REQUIRE(dt < 0.1 * h * h / (4 * nu));
  REQUIRE(dt / h > 2.0);
  const std::vector<std::string> low_nu = {"grid.n=[32,32]", "output.interval=0", "ns.mu=0.001", "time.t_end=40"};
  std::vector<std::string> fixed = low_nu;
  fixed.push_back("time.dt=0.5");
  const auto [bad, r2] = run(fixed, "bad");
  MESSAGE(bad.message);
  CHECK(bad.code == exit_blowup);
  CHECK((bad.message.find("field 'u'") != std::string::npos || bad.message.find("field 'v'") != std::string::npos));
  CHECK(std::filesystem::exists(dir / "bad" / "last_good.h5"));
  const auto [adaptive, r3] = run(low_nu, "adaptive");
  REQUIRE(adaptive.code == exit_ok);
  CHECK(adaptive.t == test::near(40.0));
  CHECK(r3.at("taylor_green_error_max") < 0.07);  // 0.056 m/s measured (amplitude 0.92 m/s at 40 s)
}

TEST_CASE("ns.taylor_green_second_order_in_time") {
  // Fixed 48^2 grid, dt halved three times: the differences between successive solutions fall
  // by 4 (second order), independent of the fixed spatial error.
  const int n = 48;
  const double L = 2 * pi, t_end = 0.5, nu = 0.05;
  std::vector<std::vector<double>> sol;
  for (int steps : {10, 20, 40, 80}) {
    const Grid g = Grid::make(Geometry::cartesian2, {n, n, 1}, {0, 0, 0}, {L, L, 0}, 2);
    FieldStore s(g);
    taylor_green_velocity(s);
    NsOptions o;
    o.mu = nu;
    o.advection = Reconstruction::central;
    o.pressure.pcg = true;
    o.pressure.tol = 1e-12;
    NsStepper ns(s, BoundarySet{}, o);
    ns.project_initial();
    for (int k = 0; k < steps; ++k) {
      REQUIRE(ns.step(t_end / steps).converged);
      ns.commit();
    }
    std::vector<double> x;
    const ConstView uu = s["u"].view();
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) x.push_back(uu(i, j));
    sol.push_back(x);
  }
  auto diff = [&](std::size_t a, std::size_t b) {
    double m = 0;
    for (std::size_t q = 0; q < sol[a].size(); ++q) m = std::max(m, std::fabs(sol[a][q] - sol[b][q]));
    return m;
  };
  const double d1 = diff(0, 1), d2 = diff(1, 2), d3 = diff(2, 3);
  MESSAGE("successive differences " << d1 << " " << d2 << " " << d3 << ", orders " << std::log2(d1 / d2) << " "
                                    << std::log2(d2 / d3));
  CHECK(std::log2(d2 / d3) > 1.8);
  CHECK(std::log2(d2 / d3) < 2.2);
}

TEST_CASE("ns.taylor_green_bcg_second_order") {
  // The Bell-Colella-Glaz step (one stage, Crank-Nicolson viscosity), dt tied to h (CFL 0.8),
  // with unlimited slopes and with van Leer's, 16^2 to 128^2. BCG's truncation error holds an
  // h dt term (Fromm's scheme in 1-D), so on a fixed grid the dt-differences fall at first order
  // (measured 1.04 at 48^2); refined together, space and time converge at second order.
  // Measured orders: unlimited 2.70, 1.69, 1.92 (pre-asymptotic on the coarse pairs; the finest
  // pair is asserted within 0.2 of 2); van Leer 2.59, 2.80, 2.86 (above 2: the limiter's
  // clipping, first order where it acts, acts on fewer cells as h falls; asserted 2.5 to 3.2,
  // and its finest error, 3.9e-5 on 128^2, below 5e-5).
  for (Reconstruction r : {Reconstruction::central, Reconstruction::van_leer}) {
    std::vector<double> e;
    for (int n : {16, 32, 64, 128}) {
      const TgResult res = taylor_green(n, 0.05, 0.5, 0.8, r, true);
      REQUIRE(res.converged);
      e.push_back(res.error);
    }
    const double o3 = std::log2(e[2] / e[3]);
    MESSAGE("BCG " << std::string(r == Reconstruction::central ? "unlimited" : "van Leer") << ": max velocity errors " << e[0] << " "
                   << e[1] << " " << e[2] << " " << e[3] << ", orders " << std::log2(e[0] / e[1]) << " "
                   << std::log2(e[1] / e[2]) << " " << o3);
    if (r == Reconstruction::central) {
      CHECK(o3 > 1.8);
      CHECK(o3 < 2.2);
    } else {
      CHECK(o3 > 2.5);
      CHECK(o3 < 3.2);
      CHECK(e[3] < 5e-5);
    }
  }
}

TEST_CASE("ns.viscous_kernels_exact_on_polynomials") {
  // The stress pieces of kernels/viscous_kernels.hpp, against their values on fields they must
  // reproduce exactly: div(mu grad q) = 2 mu for q = x^2 (mu constant); the transpose part
  // sum_e d_e(mu d_d u_e) = mu1 (a, b) for u = (a x + b y, c x - a y), mu = mu0 + mu1 x.
  const Grid g = Grid::make(Geometry::cartesian2, {8, 8, 1}, {0, 0, 0}, {1, 1, 0}, 2);
  FieldStore s(g);
  View q = s.add("q", "").view(), u = s.add("u", "").view(), v = s.add("v", "").view();
  View mx = s.add("mx", "").view(), my = s.add("my", "").view(), cx = s.add("cx", "").view(), cy = s.add("cy", "").view();
  const double a = 0.7, b = -0.3, c = 0.4, mu0 = 2.0, mu1 = 0.5;
  for (int j = -2; j < 10; ++j)
    for (int i = -2; i < 10; ++i) {
      const double x = g.centre(0, i), y = g.centre(1, j);
      q(i, j) = x * x;
      u(i, j) = a * x + b * y;
      v(i, j) = c * x - a * y;
      mx(i, j) = mu0 + mu1 * g.face(0, i);  // on the low x face
      my(i, j) = mu0 + mu1 * x;             // on the low y face
      cx(i, j) = 1.5;
      cy(i, j) = 1.5;
    }
  const viscous::FaceMu constant{cx, cy, ConstView{}}, varying{mx, my, ConstView{}};
  const ConstView comps[3] = {u, v, ConstView{}};
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 8; ++i) {
      CHECK(viscous::diffusion(g, constant, q, ConstView{}, ConstView{}, i, j, 0) == test::near(2 * 1.5).epsilon(1e-10));
      CHECK(viscous::transpose_part(g, varying, comps, 0, i, j, 0) == test::near(mu1 * a).epsilon(1e-10));
      CHECK(viscous::transpose_part(g, varying, comps, 1, i, j, 0) == test::near(mu1 * b).epsilon(1e-10));
    }
}
