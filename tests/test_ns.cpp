// The single-fluid projection stepper on the Taylor-Green vortex, whose exact solution decays as
// exp(-2 nu t): the velocity error must fall at second order in space (dt tied to h).
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/boundary.hpp"
#include "solvers/ns_stepper.hpp"

using namespace slurry;

namespace {

struct TgResult {
  double error;   // max-norm velocity error at t_end
  bool converged;
};

TgResult taylor_green(int n, double nu, double t_end, double cfl, Reconstruction recon) {
  const double L = 2 * pi;
  const Grid g = Grid::make(Geometry::cartesian2, {n, n, 1}, {0, 0, 0}, {L, L, 0}, 2);
  FieldStore s(g);
  View u = s.add("u", "m/s").view(), v = s.add("v", "m/s").view();
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      u(i, j) = -std::cos(g.centre(0, i)) * std::sin(g.centre(1, j));
      v(i, j) = std::sin(g.centre(0, i)) * std::cos(g.centre(1, j));
    }
  BoundarySet bc;  // periodic
  NsOptions o;
  o.nu = nu;
  o.advection = recon;
  o.pressure.pcg = true;
  o.pressure.tol = 1e-11;
  NsStepper ns(s, bc, o);
  ns.project_initial();
  // A fixed dt from the CFL number and the initial speed (|u| <= 1), landing on t_end.
  const double dt0 = std::min(cfl * g.h[0] / 2.0, ns.stable_dt(cfl));
  const int steps = int(std::ceil(t_end / dt0));
  const double dt = t_end / steps;
  bool ok = true;
  for (int s_ = 0; s_ < steps; ++s_) ok = ns.step(dt).converged && ok;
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
