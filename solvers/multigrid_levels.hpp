#pragma once
// Internal to the multigrid solver (solvers/multigrid*.cpp): the per-level storage, the coarsest
// level's direct solver, and two index helpers.

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

#include <array>
#include <vector>

#include "core/field.hpp"
#include "core/parallel.hpp"
#include "solvers/multigrid.hpp"

namespace slurry {

namespace mg_detail {

// The two directions transverse to d, in order.
inline std::array<int, 2> transverse(int d) {
  if (d == 0) return {1, 2};
  if (d == 1) return {0, 2};
  return {0, 1};
}

inline Box interior(const Grid& g) { return cell_box(g.n); }

}  // namespace mg_detail

struct Multigrid::Level {
  Grid grid;
  FieldStore s;
  std::array<std::vector<double>, 6> data;  // boundary data on this level's faces
  double active_volume = 0;                 // total volume of the fluid (unmasked) cells
  explicit Level(const Grid& g) : grid(g), s(g) {}
  View v(const char* name) { return s[name].view(); }
  ConstView c(const char* name) const { return s[name].view(); }
};

struct Multigrid::Direct {
  std::vector<int> index;  // cell -> unknown
  Eigen::VectorXd rhs, sol;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  bool use_lu = false;
};

}  // namespace slurry
