#pragma once
// Field health for blow-up detection (DESIGN §7): one fused pass finds the first non-finite cell
// and the largest magnitude with its cell.

#include <array>
#include <string>

#include "core/field.hpp"
#include "core/grid.hpp"

namespace slurry {

struct FieldHealth {
  bool finite = true;
  std::array<int, 3> bad_cell{-1, -1, -1};   // first non-finite cell in row order
  double max_abs = 0.0;
  std::array<int, 3> max_cell{0, 0, 0};
};

FieldHealth field_health(ConstView f, const Grid& grid);

// The integral of f over the interior, sum f V [field unit times m^3; per metre of depth in 2-D,
// the full annulus on axisymmetric grids]: mass and volume budgets.
double volume_integral(ConstView f, const Grid& grid);

// "cell (i, j) at (x, y) = (..., ...) m" (r, z on axisymmetric grids; three of each in 3-D): where
// a message points.
std::string cell_text(const Grid& g, const std::array<int, 3>& c);

}  // namespace slurry
