#pragma once
// What the chute scene measures of its bed while it runs (docs/chute.md, the paper's Figs. 2-9):
// the interface x3(x1) where phi_s crosses a level (0.35), its dominant wavelength, and
// streamwise means over x3. Pure functions of the fields; x is streamwise, y bed-normal.

#include <vector>

#include "core/field.hpp"
#include "core/grid.hpp"

namespace slurry::chute_diag {

// Per column i, the highest y [m] where phi crosses `level` going down from the top (linear
// between cell centres; the bottom wall y = lo when the whole column lies above the level,
// NaN-free). A bed that holds a pocket of water keeps its top surface.
std::vector<double> interface_height(const Grid& g, ConstView phi, double level);

// The wavelength [m] of the largest Fourier mode (k = 1..n/2) of the periodic samples y(x_i)
// over a period L [m], and that mode's amplitude [m]; (0, 0) for a flat line.
struct Mode {
  double wavelength, amplitude;
  int k;
};
Mode dominant_mode(const std::vector<double>& y, double L);

// The x-mean of a cell field per row j.
std::vector<double> row_mean(const Grid& g, ConstView q);

}  // namespace slurry::chute_diag
