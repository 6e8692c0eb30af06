#pragma once
// Grid transfer of the cell-centred multigrid: operator-dependent (flux-continuous) linear
// interpolation and its transpose.
//
// In each direction a fine cell lies between its parent coarse centre (half a fine cell away)
// and the next coarse centre beyond it (one and a half fine cells away), or the boundary. Its
// correction is interpolated linearly in *resistance* rather than distance:
//   e_f = w e_near + (1 - w) e_far,   w = G_near / (G_near + G_far),
// with G the series conductance (sum of h / (A b) over the fine links on the path)^-1. For
// uniform b this is the plain cell-centred linear interpolation (w = 3/4), and at a jump in b
// it keeps the interpolated correction's flux continuous, which is what makes the coarse-grid
// correction work across coefficient contrasts of 1e6. Beyond a Dirichlet face the far node is
// the face itself (value 0 for a correction, the data for full multigrid); across a Neumann
// face or a solid wall G_far = 0 and the parent's value is taken. Multi-dimensional weights are
// tensor products of the directional ones.
//
// Restriction of residuals is the exact transpose, so that the V-cycle is symmetric.

#include "core/field.hpp"

namespace slurry::mg {

inline double weight(double g_near, double g_far) noexcept {
  const double s = g_near + g_far;
  return s > 0 ? g_near / s : 1.0;
}

// The weight of a cell between links of conductance g_near_link (to its parent, half of it),
// g1 (the next full link) and g2 (half of the one after): 3/4 when all three are equal, which
// spares the divisions in regions of uniform b.
inline double interior_weight(double g_near_link, double g1, double g2) noexcept;

// Series conductance of links with resistances r1 + r2 (a zero conductance link blocks).
inline double series(double g1, double w1, double g2, double w2) noexcept {
  if (g1 <= 0 || g2 <= 0) return 0.0;
  return 1.0 / (w1 / g1 + w2 / g2);
}

inline double interior_weight(double g_near_link, double g1, double g2) noexcept {
  if (g_near_link == g1 && g1 == g2 && g1 > 0) return 0.75;
  return weight(2.0 * g_near_link, series(g1, 1.0, g2, 0.5));
}

struct Weights {
  ConstView w[3];  // weight of the parent per direction, on the fine level
  int dim;
};

// Interpolated correction at fine cell (i, j, k) from the coarse field e (whose ghosts hold the
// periodic copies or the far-node values).
inline double prolong(const Weights& W, ConstView e, int i, int j, int k) noexcept {
  const int I = i >> 1, J = j >> 1, K = k >> 1;
  const int si = (i & 1) ? 1 : -1, sj = (j & 1) ? 1 : -1, sk = (k & 1) ? 1 : -1;
  const double wx = W.w[0](i, j, k), wy = W.w[1](i, j, k);
  const double wz = W.dim == 3 ? W.w[2](i, j, k) : 1.0;
  double v = wx * wy * e(I, J, K) + (1 - wx) * wy * e(I + si, J, K) + wx * (1 - wy) * e(I, J + sj, K) +
             (1 - wx) * (1 - wy) * e(I + si, J + sj, K);
  if (W.dim == 3) {
    const int K2 = K + sk;
    v = wz * v + (1 - wz) * (wx * wy * e(I, J, K2) + (1 - wx) * wy * e(I + si, J, K2) +
                             wx * (1 - wy) * e(I, J + sj, K2) + (1 - wx) * (1 - wy) * e(I + si, J + sj, K2));
  }
  return v;
}

// Directional weight with which fine index f (of weight w, parent f >> 1) feeds coarse index C,
// for f in 2C - 1 .. 2C + 2: its parent's weight if C is the parent, else the far weight.
inline double transpose_factor(int f, int C, double w) noexcept { return (f >> 1) == C ? w : 1.0 - w; }

// Transposed interpolation at coarse cell (I, J, K) of the fine field r (ghosts: periodic copies,
// else 0).
inline double restrict_transpose(const Weights& W, ConstView r, int I, int J, int K) noexcept {
  double s = 0;
  const int kl = W.dim == 3 ? 2 * K - 1 : 0, kh = W.dim == 3 ? 2 * K + 2 : 0;
  for (int k = kl; k <= kh; ++k)
    for (int j = 2 * J - 1; j <= 2 * J + 2; ++j)
      for (int i = 2 * I - 1; i <= 2 * I + 2; ++i) {
        // A ghost fine cell (periodic copy) carries the weights of the cell it copies.
        double f = transpose_factor(i, I, W.w[0](i, j, k)) * transpose_factor(j, J, W.w[1](i, j, k));
        if (W.dim == 3) f *= transpose_factor(k, K, W.w[2](i, j, k));
        s += f * r(i, j, k);
      }
  return s;
}

}  // namespace slurry::mg
