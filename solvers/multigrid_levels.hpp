#pragma once
// Internal to the multigrid solver (solvers/multigrid*.cpp): the per-level storage, the coarsest
// level's direct solver, and two index helpers.

#include "solvers/sparse_ldlt.hpp"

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
  std::vector<int> index;            // coarsest cell -> unknown (-1: masked)
  std::vector<unsigned char> mask;   // the coarsest mask the pattern was analysed for
  std::vector<int> dest;             // the value slot of each emitted entry, in emission order
  std::vector<double> values, rhs;
  int pinned = -1;                   // singular problems: the unknown held at 0
  SparseLdlt ldlt;
};

}  // namespace slurry
