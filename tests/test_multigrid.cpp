// Verification of the multigrid solver: manufactured solutions with variable a and b on every
// geometry and boundary type (second order), grid-independent V-cycle rates, the 1e6 jump where
// plain cycles degrade and MG-PCG does not, the singular problem, masks, and no allocation.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <new>

#include "core/field.hpp"
#include "solvers/multigrid.hpp"

using namespace slurry;

namespace {

using Fn = std::function<double(double, double, double)>;

// u, its gradient and second derivatives, b and its gradient, a.
struct Manufactured {
  Fn u, ux, uy, uz, uxx, uyy, uzz, b, bx, by, bz, a;
};

// Smooth, non-trivial, non-periodic.
Manufactured smooth() {
  Manufactured m;
  m.u = [](double x, double y, double z) { return std::sin(2 * x + 0.5) * std::cos(1.5 * y + 0.3) * std::cos(z); };
  m.ux = [](double x, double y, double z) { return 2 * std::cos(2 * x + 0.5) * std::cos(1.5 * y + 0.3) * std::cos(z); };
  m.uy = [](double x, double y, double z) { return -1.5 * std::sin(2 * x + 0.5) * std::sin(1.5 * y + 0.3) * std::cos(z); };
  m.uz = [](double x, double y, double z) { return -std::sin(2 * x + 0.5) * std::cos(1.5 * y + 0.3) * std::sin(z); };
  m.uxx = [m](double x, double y, double z) { return -4 * m.u(x, y, z); };
  m.uyy = [m](double x, double y, double z) { return -2.25 * m.u(x, y, z); };
  m.uzz = [m](double x, double y, double z) { return -m.u(x, y, z); };
  m.b = [](double x, double y, double z) { return 1.0 + 0.5 * x * x + 0.25 * std::sin(3 * y) + 0.2 * z; };
  m.bx = [](double x, double, double) { return x; };
  m.by = [](double, double y, double) { return 0.75 * std::cos(3 * y); };
  m.bz = [](double, double, double) { return 0.2; };
  m.a = [](double x, double y, double) { return 1.0 + x * y; };
  return m;
}

// Periodic on the unit box.
Manufactured periodic(double a0) {
  const double k = 2 * pi;
  Manufactured m;
  m.u = [=](double x, double y, double z) { return std::sin(k * x) * std::cos(k * y) + 0.5 * std::sin(k * z); };
  m.ux = [=](double x, double y, double) { return k * std::cos(k * x) * std::cos(k * y); };
  m.uy = [=](double x, double y, double) { return -k * std::sin(k * x) * std::sin(k * y); };
  m.uz = [=](double, double, double z) { return 0.5 * k * std::cos(k * z); };
  m.uxx = [=](double x, double y, double) { return -k * k * std::sin(k * x) * std::cos(k * y); };
  m.uyy = [=](double x, double y, double) { return -k * k * std::sin(k * x) * std::cos(k * y); };
  m.uzz = [=](double, double, double z) { return -0.5 * k * k * std::sin(k * z); };
  m.b = [=](double x, double y, double) { return 1.0 + 0.5 * std::sin(k * x) * std::cos(k * y); };
  m.bx = [=](double x, double y, double) { return 0.5 * k * std::cos(k * x) * std::cos(k * y); };
  m.by = [=](double x, double y, double) { return -0.5 * k * std::sin(k * x) * std::sin(k * y); };
  m.bz = [](double, double, double) { return 0.0; };
  m.a = [=](double, double, double) { return a0; };
  return m;
}

// Axisymmetric (x = r), regular on the axis: du/dr = 0 at r = 0.
Manufactured axisymmetric() {
  Manufactured m;
  m.u = [](double r, double z, double) { return std::cos(r * r) * std::sin(z + 0.3); };
  m.ux = [](double r, double z, double) { return -2 * r * std::sin(r * r) * std::sin(z + 0.3); };
  m.uy = [](double r, double z, double) { return std::cos(r * r) * std::cos(z + 0.3); };
  m.uz = [](double, double, double) { return 0.0; };
  m.uxx = [](double r, double z, double) {
    return (-2 * std::sin(r * r) - 4 * r * r * std::cos(r * r)) * std::sin(z + 0.3);
  };
  m.uyy = [](double r, double z, double) { return -std::cos(r * r) * std::sin(z + 0.3); };
  m.uzz = [](double, double, double) { return 0.0; };
  m.b = [](double r, double z, double) { return 1.0 + r * r + 0.3 * z; };
  m.bx = [](double r, double, double) { return 2 * r; };
  m.by = [](double, double, double) { return 0.3; };
  m.bz = [](double, double, double) { return 0.0; };
  m.a = [](double r, double, double) { return 0.5 + r; };
  return m;
}

double source(const Manufactured& m, const Grid& g, double x, double y, double z) {
  double div = m.bx(x, y, z) * m.ux(x, y, z) + m.b(x, y, z) * m.uxx(x, y, z) + m.by(x, y, z) * m.uy(x, y, z) +
               m.b(x, y, z) * m.uyy(x, y, z);
  if (g.dim == 3) div += m.bz(x, y, z) * m.uz(x, y, z) + m.b(x, y, z) * m.uzz(x, y, z);
  if (g.axisymmetric()) div += m.b(x, y, z) * m.ux(x, y, z) / x;
  return m.a(x, y, z) * m.u(x, y, z) - div;
}

struct Problem {
  Grid grid;
  FieldStore s;
  explicit Problem(const Grid& g) : grid(g), s(g) {
    for (const char* n : {"u", "f", "a", "bx", "by", "bz", "mask"}) s.add(n, "");
  }
};

// Fills a, b, f from the manufactured solution and the boundary data into the solver.
void setup(Problem& p, Multigrid& mg, const Manufactured& m, const PoissonBc& bc, double a_scale = 1.0,
           const std::function<double(double, double, double)>& mask = nullptr) {
  const Grid& g = p.grid;
  View a = p.s["a"].view(), f = p.s["f"].view(), mk = p.s["mask"].view();
  View b[3] = {p.s["bx"].view(), p.s["by"].view(), p.s["bz"].view()};
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const double x = g.centre(0, i), y = g.centre(1, j), z = g.dim == 3 ? g.centre(2, k) : 0.0;
        a(i, j, k) = a_scale * m.a(x, y, z);
        f(i, j, k) = a_scale * m.a(x, y, z) * m.u(x, y, z) + (source(m, g, x, y, z) - m.a(x, y, z) * m.u(x, y, z));
        mk(i, j, k) = mask ? mask(x, y, z) : 1.0;
      }
  for (int d = 0; d < g.dim; ++d)
    for (int k = 0; k < g.n[2] + (d == 2); ++k)
      for (int j = 0; j < g.n[1] + (d == 1); ++j)
        for (int i = 0; i < g.n[0] + (d == 0); ++i) {
          double x = g.centre(0, i), y = g.centre(1, j), z = g.dim == 3 ? g.centre(2, k) : 0.0;
          if (d == 0) x = g.face(0, i);
          if (d == 1) y = g.face(1, j);
          if (d == 2) z = g.face(2, k);
          b[d](i, j, k) = m.b(x, y, z);
        }
  mg.set_coefficients(p.s["a"].view(), p.s["bx"].view(), p.s["by"].view(), p.s["bz"].view(),
                      mask ? ConstView(p.s["mask"].view()) : ConstView{});
  for (int face = 0; face < 2 * g.dim; ++face) {
    const int d = face / 2;
    const double sign = face % 2 ? 1.0 : -1.0;
    if (bc.face[std::size_t(face)] == PoissonBcType::dirichlet) mg.set_boundary_data(face, m.u);
    if (bc.face[std::size_t(face)] == PoissonBcType::neumann) {
      const Fn grad = d == 0 ? m.ux : d == 1 ? m.uy : m.uz;
      mg.set_boundary_data(face, [=](double x, double y, double z) { return sign * grad(x, y, z); });
    }
  }
}

// Max-norm error against the exact solution (shifted to equal means when the problem is singular).
double error(Problem& p, const Manufactured& m, bool singular, const std::function<double(double, double, double)>& mask = nullptr) {
  const Grid& g = p.grid;
  const ConstView u = p.s["u"].view();
  double shift = 0, vol = 0;
  if (singular) {
    for (int k = 0; k < g.n[2]; ++k)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i) {
          const double x = g.centre(0, i), y = g.centre(1, j), z = g.dim == 3 ? g.centre(2, k) : 0.0;
          shift += g.cell_volume(i, j, k) * (m.u(x, y, z) - u(i, j, k));
          vol += g.cell_volume(i, j, k);
        }
    shift /= vol;
  }
  double e = 0;
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const double x = g.centre(0, i), y = g.centre(1, j), z = g.dim == 3 ? g.centre(2, k) : 0.0;
        if (mask && mask(x, y, z) < 0.5) {
          CHECK(u(i, j, k) == 0.0);
          continue;
        }
        e = std::max(e, std::fabs(u(i, j, k) + shift - m.u(x, y, z)));
      }
  return e;
}

struct Case {
  const char* name;
  Geometry geo;
  std::array<double, 3> lo, hi;
  PoissonBc bc;
  Manufactured m;
  std::vector<int> grids;
  double a_scale = 1.0;
};

PoissonBc all(PoissonBcType t) {
  PoissonBc bc;
  bc.face.fill(t);
  return bc;
}

void convergence(const Case& c, const MultigridOptions& opt = {}) {
  std::vector<double> errs;
  for (int n : c.grids) {
    const std::array<int, 3> cells = c.geo == Geometry::cartesian3 ? std::array<int, 3>{n, n, n}
                                                                   : std::array<int, 3>{n, n, 1};
    Problem p(Grid::make(c.geo, cells, c.lo, c.hi, 1));
    MultigridOptions o = opt;
    o.tol = 1e-12;
    Multigrid mg(p.grid, c.bc, o);
    setup(p, mg, c.m, c.bc, c.a_scale);
    const SolveStats st = mg.solve(p.s["u"].view(), p.s["f"].view());
    INFO(std::string(c.name) << " n=" << n << ": " << st.message);
    REQUIRE(st.converged);
    errs.push_back(error(p, c.m, mg.singular()));
  }
  for (std::size_t i = 1; i < errs.size(); ++i) {
    const double order = std::log2(errs[i - 1] / errs[i]);
    MESSAGE(std::string(c.name) << ": error " << errs[i] << " at n=" << c.grids[i] << ", order " << order);
    CHECK(order > 1.8);
    CHECK(order < 2.3);
  }
}

}  // namespace

TEST_CASE("mg.manufactured_2d_every_boundary_type") {
  PoissonBc mixed = all(PoissonBcType::dirichlet);
  mixed.face[2] = mixed.face[3] = PoissonBcType::neumann;
  convergence({"2-D Dirichlet", Geometry::cartesian2, {0, 0, 0}, {1, 1, 0}, all(PoissonBcType::dirichlet), smooth(), {16, 32, 64}});
  convergence({"2-D Neumann (a > 0)", Geometry::cartesian2, {0, 0, 0}, {1, 1, 0}, all(PoissonBcType::neumann), smooth(), {16, 32, 64}});
  convergence({"2-D Dirichlet x / Neumann y", Geometry::cartesian2, {0.0, -0.5, 0}, {1.5, 1.0, 0}, mixed, smooth(), {16, 32, 64}});
  convergence({"2-D periodic", Geometry::cartesian2, {0, 0, 0}, {1, 1, 0}, all(PoissonBcType::periodic), periodic(1.0), {16, 32, 64}});
  // Non-powers of two: 24 = 3 * 8 and 40 = 5 * 8 coarsen to 3 x 3 and 5 x 5.
  convergence({"2-D Dirichlet, 24/48/96", Geometry::cartesian2, {0, 0, 0}, {1, 1, 0}, all(PoissonBcType::dirichlet), smooth(), {24, 48, 96}});
}

TEST_CASE("mg.manufactured_3d") {
  PoissonBc mixed = all(PoissonBcType::dirichlet);
  mixed.face[4] = mixed.face[5] = PoissonBcType::neumann;
  convergence({"3-D Dirichlet x,y / Neumann z", Geometry::cartesian3, {0, 0, 0}, {1, 1, 1}, mixed, smooth(), {8, 16, 32}});
  convergence({"3-D periodic", Geometry::cartesian3, {0, 0, 0}, {1, 1, 1}, all(PoissonBcType::periodic), periodic(2.0), {8, 16, 32}});
}

TEST_CASE("mg.manufactured_axisymmetric") {
  PoissonBc bc = all(PoissonBcType::neumann);  // r = 0 has zero face area: no flux, any type
  bc.face[1] = PoissonBcType::dirichlet;        // outer wall
  bc.face[2] = PoissonBcType::dirichlet;        // bottom
  convergence({"axisymmetric, axis + Dirichlet/Neumann", Geometry::axisymmetric, {0, 0, 0}, {1, 1.5, 0}, bc, axisymmetric(), {16, 32, 64}});
  convergence({"axisymmetric annulus, all Neumann", Geometry::axisymmetric, {0.2, 0, 0}, {1.2, 1, 0}, all(PoissonBcType::neumann), axisymmetric(), {16, 32, 64}});
}

TEST_CASE("mg.singular_neumann_and_periodic") {
  for (PoissonBcType t : {PoissonBcType::neumann, PoissonBcType::periodic}) {
    const Manufactured m = t == PoissonBcType::periodic ? periodic(0.0) : smooth();
    const Case c{"singular", Geometry::cartesian2, {0, 0, 0}, {1, 1, 0}, all(t), m, {16, 32, 64}, 0.0};
    convergence(c);  // a = 0: solution up to a constant, fixed by a zero mean

    // An incompatible right-hand side: projected and reported, or refused.
    Problem p(Grid::make(Geometry::cartesian2, {32, 32, 1}, {0, 0, 0}, {1, 1, 0}, 1));
    Multigrid mg(p.grid, c.bc);
    setup(p, mg, m, c.bc, 0.0);
    for (double& v : p.s["f"].storage()) v += 0.1;
    SolveStats st = mg.solve(p.s["u"].view(), p.s["f"].view());
    CHECK(mg.singular());
    CHECK(st.converged);
    CHECK(st.incompatibility > 1e-3);
    MultigridOptions strict;
    strict.project_incompatible = false;
    mg.set_options(strict);
    st = mg.solve(p.s["u"].view(), p.s["f"].view());
    CHECK_FALSE(st.converged);
    CHECK(st.message.find("incompatible") != std::string::npos);
  }
}

TEST_CASE("mg.masked_cells_are_walls") {
  // The top half is solid: the fluid half sees a zero-flux wall at y = 0.5, which this solution
  // satisfies (u_y = 0 there). Second order in the fluid, exactly 0 in the solid.
  Manufactured m;
  m.u = [](double x, double y, double) { return std::sin(pi * x) * std::cos(2 * pi * y); };
  m.ux = [](double x, double y, double) { return pi * std::cos(pi * x) * std::cos(2 * pi * y); };
  m.uy = [](double x, double y, double) { return -2 * pi * std::sin(pi * x) * std::sin(2 * pi * y); };
  m.uz = [](double, double, double) { return 0.0; };
  m.uxx = [](double x, double y, double) { return -pi * pi * std::sin(pi * x) * std::cos(2 * pi * y); };
  m.uyy = [](double x, double y, double) { return -4 * pi * pi * std::sin(pi * x) * std::cos(2 * pi * y); };
  m.uzz = m.uz;
  m.b = [](double, double, double) { return 1.0; };
  m.bx = m.by = m.bz = [](double, double, double) { return 0.0; };
  m.a = [](double, double, double) { return 0.0; };
  auto solid_top = [](double, double y, double) { return y < 0.5 ? 1.0 : 0.0; };
  PoissonBc bc = all(PoissonBcType::dirichlet);
  bc.face[2] = bc.face[3] = PoissonBcType::neumann;
  std::vector<double> errs;
  for (int n : {16, 32, 64}) {
    Problem p(Grid::make(Geometry::cartesian2, {n, n, 1}, {0, 0, 0}, {1, 1, 0}, 1));
    MultigridOptions o;
    o.tol = 1e-12;
    Multigrid mg(p.grid, bc, o);
    setup(p, mg, m, bc, 1.0, solid_top);
    const SolveStats st = mg.solve(p.s["u"].view(), p.s["f"].view());
    REQUIRE(st.converged);
    MESSAGE("masked n=" << n << ": " << st.iterations << " cycles");
    errs.push_back(error(p, m, false, solid_top));
  }
  CHECK(std::log2(errs[1] / errs[2]) > 1.8);
}

namespace {
// Constant-coefficient Poisson, homogeneous Dirichlet, f = 1: cycles to 1e-10 and mean reduction.
std::pair<int, double> poisson_cycles(int n, MultigridOptions o, int dim = 2) {
  const Grid g = dim == 3 ? Grid::make(Geometry::cartesian3, {n, n, n}, {0, 0, 0}, {1, 1, 1}, 1)
                          : Grid::make(Geometry::cartesian2, {n, n, 1}, {0, 0, 0}, {1, 1, 0}, 1);
  FieldStore s(g);
  for (const char* name : {"u", "f", "a", "b"}) s.add(name, "");
  for (double& v : s["b"].storage()) v = 1.0;
  for (double& v : s["f"].storage()) v = 1.0;
  Multigrid mg(g, all(PoissonBcType::dirichlet), o);
  mg.set_coefficients(s["a"].view(), s["b"].view(), s["b"].view(), dim == 3 ? ConstView(s["b"].view()) : ConstView{}, ConstView{});
  const SolveStats st = mg.solve(s["u"].view(), s["f"].view());
  REQUIRE(st.converged);
  const double rate = std::pow(st.relres / st.relres_initial, 1.0 / st.iterations);
  return {st.iterations, rate};
}
}  // namespace

TEST_CASE("mg.vcycle_rate_independent_of_grid") {
  // docs/multigrid.md quotes 0.025 per V(2,2) cycle with over-relaxed red-black Gauss-Seidel and
  // 7 cycles to 1e-10 from 64^2 to 512^2 (measured 0.024-0.026, 7 on each grid); asserted <= 0.03
  // and <= 8 cycles.
  MultigridOptions o;  // V(2,2), red-black Gauss-Seidel
  int lo = 1000, hi = 0;
  for (int n : {64, 128, 256, 512}) {
    const auto [cycles, rate] = poisson_cycles(n, o);
    MESSAGE("V(2,2) RBGS n=" << n << ": " << cycles << " cycles to 1e-10, mean reduction " << rate);
    CHECK(rate <= 0.03);
    lo = std::min(lo, cycles);
    hi = std::max(hi, cycles);
  }
  CHECK(hi <= 8);
  CHECK(hi - lo <= 1);
  // The other smoother and cycles converge too, also independently of the grid.
  for (Smoother sm : {Smoother::jacobi}) {
    o.smoother = sm;
    const auto a = poisson_cycles(64, o), b = poisson_cycles(256, o);
    MESSAGE("V(2,2) Jacobi: " << a.first << " / " << b.first << " cycles at 64 / 256, rates " << a.second << " " << b.second);
    CHECK(b.first - a.first <= 2);
    CHECK(b.second < 0.35);
  }
  o.smoother = Smoother::rbgs;
  for (Cycle c : {Cycle::W, Cycle::F}) {
    o.cycle = c;
    const auto a = poisson_cycles(64, o), b = poisson_cycles(256, o);
    CHECK(b.first - a.first <= 1);
    CHECK(b.second <= 0.1);
  }
}

TEST_CASE("mg.vcycle_rate_3d") {
  // 3-D, V(2,2) with red-black Gauss-Seidel over-relaxed by 1.3: measured 0.026 (32^3) and 0.027
  // (64^3) per cycle, 7 cycles to 1e-10; 0.097 without over-relaxation (docs/multigrid.md quoted
  // 0.018 and 0.074 before this test existed). Asserted <= 0.03, and plain Gauss-Seidel 0.07 to
  // 0.12: the over-relaxation is what gains it.
  MultigridOptions o;
  for (int n : {32, 64}) {
    const auto [cycles, rate] = poisson_cycles(n, o, 3);
    MESSAGE("3-D V(2,2) RBGS n=" << n << ": " << cycles << " cycles to 1e-10, mean reduction " << rate);
    CHECK(rate <= 0.03);
    CHECK(cycles <= 8);  // 7 measured
  }
  o.rbgs_weight = 1.0;
  const auto [cycles, rate] = poisson_cycles(32, o, 3);
  MESSAGE("3-D V(2,2) plain Gauss-Seidel n=32: " << cycles << " cycles, mean reduction " << rate);
  CHECK(rate > 0.07);
  CHECK(rate <= 0.12);
}

TEST_CASE("mg.singular_solution_has_zero_volume_mean") {
  // Only Neumann or periodic faces and a = 0: u is fixed up to a constant, and the solver returns
  // the one of zero volume-weighted mean (sum V u = 0), whatever the initial guess. The
  // axisymmetric annulus weighs cells by r: there the plain mean is far from zero, so the check
  // tells the two apart.
  struct Case {
    const char* name;
    Geometry geo;
    std::array<double, 3> lo, hi;
    PoissonBcType type;
  };
  const Case cases[] = {{"2-D Neumann", Geometry::cartesian2, {0, 0, 0}, {1, 1, 0}, PoissonBcType::neumann},
                        {"2-D periodic", Geometry::cartesian2, {0, 0, 0}, {1, 1, 0}, PoissonBcType::periodic},
                        {"3-D periodic", Geometry::cartesian3, {0, 0, 0}, {1, 1, 1}, PoissonBcType::periodic},
                        {"axisymmetric annulus, Neumann", Geometry::axisymmetric, {0.2, 0, 0}, {1.2, 1, 0}, PoissonBcType::neumann}};
  for (const Case& c : cases) {
    for (bool pcg : {false, true}) {
      const std::string name = c.name;
      CAPTURE(name);
      CAPTURE(pcg);
      const bool three = c.geo == Geometry::cartesian3;
      const int n = three ? 16 : 32;
      Problem p(Grid::make(c.geo, {n, n, three ? n : 1}, c.lo, c.hi, 1));
      MultigridOptions o;
      o.pcg = pcg;
      o.tol = 1e-12;
      Multigrid mg(p.grid, all(c.type), o);
      const Manufactured m = c.type == PoissonBcType::periodic ? periodic(0.0) : c.geo == Geometry::axisymmetric ? axisymmetric() : smooth();
      setup(p, mg, m, all(c.type), 0.0);
      for (double& v : p.s["u"].storage()) v = 3.0;  // an initial guess far from zero mean
      const SolveStats st = mg.solve(p.s["u"].view(), p.s["f"].view());
      REQUIRE(st.converged);
      const Grid& g = p.grid;
      const ConstView u = p.s["u"].view();
      double vu = 0, vol = 0, plain = 0, umax = 0;
      for (int k = 0; k < g.n[2]; ++k)
        for (int j = 0; j < g.n[1]; ++j)
          for (int i = 0; i < g.n[0]; ++i) {
            vu += g.cell_volume(i, j, k) * u(i, j, k);
            vol += g.cell_volume(i, j, k);
            plain += u(i, j, k);
            umax = std::max(umax, std::fabs(u(i, j, k)));
          }
      const double mean = vu / vol, plain_mean = plain / double(g.cells());
      MESSAGE(name << std::string(pcg ? ", MG-PCG" : ", V-cycles") << ": volume mean " << mean << ", plain mean " << plain_mean
                   << ", max |u| " << umax);
      CHECK(std::fabs(mean) <= 1e-12 * umax);
      if (c.geo == Geometry::axisymmetric) CHECK(std::fabs(plain_mean) > 1e-3 * umax);
    }
  }
}

TEST_CASE("mg.full_multigrid_reaches_discretisation_error") {
  const Case c{"fmg", Geometry::cartesian2, {0, 0, 0}, {1, 1, 0}, all(PoissonBcType::dirichlet), smooth(), {128}};
  Problem p(Grid::make(Geometry::cartesian2, {128, 128, 1}, {0, 0, 0}, {1, 1, 0}, 1));
  MultigridOptions o;
  o.tol = 1e-13;
  Multigrid mg(p.grid, c.bc, o);
  setup(p, mg, c.m, c.bc);
  REQUIRE(mg.solve(p.s["u"].view(), p.s["f"].view()).converged);
  const double discretisation = error(p, c.m, false);
  for (double& v : p.s["u"].storage()) v = 0.0;
  o.fmg = true;
  o.max_iterations = 0;  // the full-multigrid pass alone
  mg.set_options(o);
  const SolveStats st = mg.solve(p.s["u"].view(), p.s["f"].view());
  const double fmg = error(p, c.m, false);
  MESSAGE("discretisation error " << discretisation << ", after one FMG pass " << fmg << " (relres " << st.relres << ")");
  CHECK(fmg < 1.3 * discretisation);
}

namespace {
// b = 1 inside a circle of radius 0.3 and `ratio` outside (or the reverse): the 1e6 contrast
// of suspension and air.
SolveStats jump_solve(int n, double ratio, bool pcg, int max_iterations,
                      CoarseAverage avg = CoarseAverage::arithmetic) {
  const Grid g = Grid::make(Geometry::cartesian2, {n, n, 1}, {0, 0, 0}, {1, 1, 0}, 1);
  FieldStore s(g);
  for (const char* name : {"u", "f", "a", "bx", "by"}) s.add(name, "");
  auto coef = [&](double x, double y) {
    return (x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5) < 0.09 ? 1.0 : ratio;
  };
  View bx = s["bx"].view(), by = s["by"].view(), f = s["f"].view();
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      if (j < n) bx(i, j) = coef(g.face(0, i), g.centre(1, j));
      if (i < n) by(i, j) = coef(g.centre(0, i), g.face(1, j));
      if (i < n && j < n) f(i, j) = std::sin(3 * g.centre(0, i)) * std::cos(2 * g.centre(1, j));
    }
  MultigridOptions o;
  o.pcg = pcg;
  o.max_iterations = max_iterations;
  o.coarse_b = avg;
  Multigrid mg(g, all(PoissonBcType::dirichlet), o);
  mg.set_coefficients(s["a"].view(), s["bx"].view(), s["by"].view(), ConstView{});
  return mg.solve(s["u"].view(), s["f"].view());
}
}  // namespace

TEST_CASE("mg.jump_1e6_pcg_robust_vcycles_degrade") {
  int lo = 1000, hi = 0;
  for (int n : {64, 128, 256}) {
    const SolveStats pcg = jump_solve(n, 1e6, true, 100);
    const SolveStats v = jump_solve(n, 1e6, false, 100);
    const double v_rate = std::pow(v.relres / v.relres_initial, 1.0 / v.iterations);
    MESSAGE("jump 1e6, n=" << n << ": MG-PCG " << pcg.iterations << " iterations (" << pcg.message << "); V-cycles "
                           << v.iterations << ", mean reduction " << v_rate << " (" << v.message << ")");
    REQUIRE(pcg.converged);
    lo = std::min(lo, pcg.iterations);
    hi = std::max(hi, pcg.iterations);
    // The stationary V-cycle degrades: 0.06 per cycle at constant b, several times slower here.
    CHECK(v_rate > 0.2);
    CHECK(v.iterations > pcg.iterations);
  }
  // MG-PCG iterations do not grow with the grid: docs/multigrid.md quotes 11-12 (measured at
  // 64^2, 128^2 | 256^2); asserted 10 to 13.
  CHECK(hi - lo <= 2);
  CHECK(lo >= 10);
  CHECK(hi <= 13);
  // With series ("harmonic") coarse coefficients the plain V-cycle diverges on this problem: the
  // failure is detected and reported, not returned as a solution.
  const SolveStats bad = jump_solve(128, 1e6, false, 100, CoarseAverage::harmonic);
  MESSAGE("harmonic coarse b, V-cycles: " << bad.message);
  CHECK_FALSE(bad.converged);
  CHECK(bad.message.find("diverged") != std::string::npos);
  // and MG-PCG survives it, more slowly.
  const SolveStats slow = jump_solve(128, 1e6, true, 200, CoarseAverage::harmonic);
  MESSAGE("harmonic coarse b, MG-PCG: " << slow.iterations << " iterations");
  CHECK(slow.converged);
  CHECK(slow.iterations > 2 * hi);  // measured 46 (docs/multigrid.md): the mean rule is the right default
  CHECK(slow.iterations <= 60);
}

TEST_CASE("mg.preconditioner_is_symmetric") {
  // CG needs y.Bx = x.By; with 1e6 jumps, masks and periodic faces.
  for (int variant = 0; variant < 3; ++variant) {
    const int n = 48;
    const Grid g = Grid::make(Geometry::cartesian2, {n, n, 1}, {0, 0, 0}, {1, 1, 0}, 1);
    FieldStore s(g);
    for (const char* name : {"x", "y", "Bx", "By", "a", "bx", "by", "mask"}) s.add(name, "");
    View bx = s["bx"].view(), by = s["by"].view(), X = s["x"].view(), Y = s["y"].view(), m = s["mask"].view();
    auto coef = [](double x, double y) { return (x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5) < 0.09 ? 1.0 : 1e6; };
    unsigned seed = 12345;
    auto rnd = [&]() { seed = seed * 1664525u + 1013904223u; return double(seed >> 8) / double(1u << 24) - 0.5; };
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        if (j < n) bx(i, j) = coef(g.face(0, i), g.centre(1, j));
        if (i < n) by(i, j) = coef(g.centre(0, i), g.face(1, j));
        if (i < n && j < n) {
          X(i, j) = rnd();
          Y(i, j) = rnd();
          m(i, j) = (variant == 2 && i > 30 && j > 30) ? 0.0 : 1.0;
        }
      }
    MultigridOptions o;
    o.pcg = true;
    PoissonBc bc = all(variant == 1 ? PoissonBcType::periodic : PoissonBcType::dirichlet);
    if (variant == 2) bc.face[2] = bc.face[3] = PoissonBcType::neumann;
    for (double& v : s["a"].storage()) v = variant == 1 ? 1.0 : 0.0;
    Multigrid mg(g, bc, o);
    mg.set_coefficients(s["a"].view(), s["bx"].view(), s["by"].view(), ConstView{},
                        variant == 2 ? ConstView(s["mask"].view()) : ConstView{});
    mg.precondition(s["x"].view(), s["Bx"].view());
    mg.precondition(s["y"].view(), s["By"].view());
    const ConstView Bx = s["Bx"].view(), By = s["By"].view();
    double yBx = 0, xBy = 0, xBx = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double mk = m(i, j);
        yBx += mk * Y(i, j) * Bx(i, j);
        xBy += mk * X(i, j) * By(i, j);
        xBx += mk * X(i, j) * Bx(i, j);
      }
    INFO("variant " << variant);
    CHECK(yBx == test::near(xBy).epsilon(1e-12));
    CHECK(xBx > 0);  // positive
  }
}
