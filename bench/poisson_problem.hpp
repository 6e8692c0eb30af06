#pragma once
// The benchmark problems of bench_poisson, with exact solutions, on the unit square/cube with
// Dirichlet data:
//   constant  b = 1, u = prod sin(pi x_d), f = d pi^2 u.
//   jump6     b = 1 inside the disc/ball |x - c| < 0.3 and 1e6 outside, f = 1. The exact solution
//             is radial: u = -r^2 / (2 d b) inside, u = -r^2 / (2 d b_out) + R^2 (1/b_out - 1/b_in)
//             / (2 d) outside (u and the flux b du/dr continuous at r = R; the ln r / 1/r part
//             vanishes), and its values on the box are the Dirichlet data.

#include <cmath>
#include <string>

#include "core/field.hpp"
#include "core/grid.hpp"
#include "core/parallel.hpp"
#include "solvers/multigrid.hpp"

namespace slurry::bench {

// The coefficients and exact solution, trivially copyable for kernels.
struct PoissonLaw {
  int dim = 2;
  bool jump = false;

  double b(double x, double y, double z) const {
    if (!jump) return 1.0;
    return r2(x, y, z) < R * R ? 1.0 : b_out;
  }
  double exact(double x, double y, double z) const {
    if (!jump) return std::sin(pi * x) * std::sin(pi * y) * (dim == 3 ? std::sin(pi * z) : 1.0);
    const double rr = r2(x, y, z), k = 2.0 * dim;
    return rr < R * R ? -rr / (k * 1.0) : -rr / (k * b_out) + R * R * (1.0 / b_out - 1.0) / k;
  }
  double f(double x, double y, double z) const {
    if (!jump) return dim * pi * pi * exact(x, y, z);
    return 1.0;
  }

  static constexpr double R = 0.3, b_out = 1e6;
  double r2(double x, double y, double z) const {
    return (x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5) + (dim == 3 ? (z - 0.5) * (z - 0.5) : 0.0);
  }
};

struct PoissonCase {
  int dim = 2;
  int n = 256;
  std::string coef = "constant";  // constant | jump6

  PoissonLaw law() const { return {dim, coef == "jump6"}; }

  Grid grid() const {
    const std::array<int, 3> cells = dim == 3 ? std::array<int, 3>{n, n, n} : std::array<int, 3>{n, n, 1};
    return Grid::make(dim == 3 ? Geometry::cartesian3 : Geometry::cartesian2, cells, {0, 0, 0}, {1, 1, 1}, 1);
  }

  // Fills a (0), b on faces, f and the exact solution at cell centres.
  void fill(FieldStore& s) const {
    const Grid& g = s.grid();
    View bx = s["bx"].view(), by = s["by"].view(), bz = dim == 3 ? s["bz"].view() : View{};
    View fv = s["f"].view(), ex = s["exact"].view();
    const PoissonLaw c = law();
    const Grid gg = g;
    const bool three = dim == 3;
    Box faces;
    faces.hi = {g.n[0] + 1, g.n[1] + 1, three ? g.n[2] + 1 : 1};
    parallel_for("bench_fill", faces, [=](int i, int j, int k) {
      const Grid& G = gg;
      const double x = G.centre(0, i), y = G.centre(1, j), z = three ? G.centre(2, k) : 0.0;
      if (j < G.n[1] && k < G.n[2]) bx(i, j, k) = c.b(G.face(0, i), y, z);
      if (i < G.n[0] && k < G.n[2]) by(i, j, k) = c.b(x, G.face(1, j), z);
      if (three && i < G.n[0] && j < G.n[1]) bz(i, j, k) = c.b(x, y, G.face(2, k));
      if (i < G.n[0] && j < G.n[1] && k < G.n[2]) {
        fv(i, j, k) = c.f(x, y, z);
        ex(i, j, k) = c.exact(x, y, z);
      }
    });
  }
};

}  // namespace slurry::bench
