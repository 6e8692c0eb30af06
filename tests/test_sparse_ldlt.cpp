// The coarsest-level direct solver (solvers/sparse_ldlt.hpp) against Eigen's SimplicialLDLT on
// the matrices the multigrid builds: 2-D five-point operators with coefficient jumps of 1e6,
// periodic wrap-around (duplicate entries where a periodic direction has two cells), and a
// refactorisation with new values on the same pattern.
#include <doctest/doctest.h>

#include <Eigen/SparseCholesky>
#include <cmath>
#include <random>
#include <vector>

#include "solvers/sparse_ldlt.hpp"

using namespace slurry;

namespace {

struct Csc {
  int n;
  std::vector<int> start, index;
  std::vector<double> values;
};

// a + five-point -div(b grad) on nx x ny cells with random face coefficients in [1, contrast]
// (log-uniform), periodic in x (and in y if asked), Dirichlet-like diagonal shift a > 0.
Csc operator_2d(int nx, int ny, bool periodic_y, double contrast, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, std::log(contrast));
  const int n = nx * ny;
  std::vector<std::vector<std::pair<int, double>>> cols{std::size_t(n)};
  auto id = [&](int i, int j) { return ((i + nx) % nx) + nx * ((j + ny) % ny); };
  std::vector<double> diag(std::size_t(n), 1e-3);
  auto link = [&](int a, int b) {
    const double c = std::exp(u(rng));
    cols[std::size_t(a)].push_back({b, -c});
    cols[std::size_t(b)].push_back({a, -c});
    diag[std::size_t(a)] += c;
    diag[std::size_t(b)] += c;
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      link(id(i, j), id(i + 1, j));                       // periodic in x
      if (j + 1 < ny || periodic_y) link(id(i, j), id(i, j + 1));
    }
  Csc m{n, {0}, {}, {}};
  for (int c = 0; c < n; ++c) {
    m.index.push_back(c);
    m.values.push_back(diag[std::size_t(c)]);
    for (const auto& [r, v] : cols[std::size_t(c)]) {
      m.index.push_back(r);   // duplicates kept: the factorisation must sum them
      m.values.push_back(v);
    }
    m.start.push_back(int(m.index.size()));
  }
  return m;
}

Eigen::SparseMatrix<double> to_eigen(const Csc& m) {
  std::vector<Eigen::Triplet<double>> t;
  for (int c = 0; c < m.n; ++c)
    for (int p = m.start[std::size_t(c)]; p < m.start[std::size_t(c) + 1]; ++p)
      t.emplace_back(m.index[std::size_t(p)], c, m.values[std::size_t(p)]);
  Eigen::SparseMatrix<double> A(m.n, m.n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

}  // namespace

TEST_CASE("mg.sparse_ldlt_matches_eigen") {
  std::mt19937 rng(3);
  struct Shape { int nx, ny; bool py; double contrast; };
  const Shape shapes[] = {{40, 15, false, 1e6}, {2, 6, true, 10.0}, {16, 16, true, 1e3}, {1, 1, false, 1.0}, {125, 25, false, 1e6}};
  for (const Shape sh : shapes) {
    CAPTURE(sh.nx);
    CAPTURE(sh.ny);
    Csc m = operator_2d(sh.nx, sh.ny, sh.py, sh.contrast, rng);
    SparseLdlt f;
    f.analyse(m.n, m.start, m.index);
    for (int refactor = 0; refactor < 2; ++refactor) {
      if (refactor == 1) m = operator_2d(sh.nx, sh.ny, sh.py, sh.contrast, rng);  // new values, same pattern
      REQUIRE(f.factorise(m.values.data()));
      const Eigen::SparseMatrix<double> A = to_eigen(m);
      Eigen::VectorXd b = Eigen::VectorXd::Random(m.n);
      std::vector<double> x(b.data(), b.data() + m.n);
      f.solve(x.data());
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ref(A);
      const Eigen::VectorXd xe = ref.solve(b);
      const Eigen::Map<const Eigen::VectorXd> xm(x.data(), m.n);
      const double res = (A * xm - b).norm() / b.norm();
      const double res_eigen = (A * xe - b).norm() / b.norm();
      const double diff = (xm - xe).norm() / xe.norm();
      MESSAGE(sh.nx << " x " << sh.ny << ": residual " << res << " (Eigen's " << res_eigen << "), difference " << diff
                    << ", nnz(L) " << f.factor_nonzeros() << " (banded: " << long(m.n) * sh.nx << ")");
      // As accurate as Eigen's factorisation of the same matrix (both backward stable; the
      // conditioning, up to 1e6 contrast over a 1e-3 shift, sets the level).
      CHECK(res <= 10 * res_eigen + 1e-15);
      CHECK(diff < 1e-8);
      // The ordering reduces fill as well as Eigen's AMD does (L's nonzeros, the diagonal apart).
      CHECK(f.factor_nonzeros() <= long(1.5 * double(ref.matrixL().nestedExpression().nonZeros() - m.n)) + m.n);
    }
  }
  // An indefinite matrix is refused, and the next factorisation of a good one still works.
  Csc m = operator_2d(6, 4, false, 10.0, rng);
  SparseLdlt f;
  f.analyse(m.n, m.start, m.index);
  std::vector<double> bad = m.values;
  bad[0] = -100.0;
  CHECK_FALSE(f.factorise(bad.data()));
  CHECK(f.factorise(m.values.data()));
}
