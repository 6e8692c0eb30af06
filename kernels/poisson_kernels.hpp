#pragma once
// Per-cell pieces of the cell-centred finite-volume operator for  a u - div(b grad u) = f.
//
// Integrated over cell c (volume V_c) with the flux through face f (area A_f) taken as
// b_f (u_nb - u_c) / h_d, the equation reads
//   (A u)_c = V_c a_c u_c + sum_f C_f (u_c - u_nb) = V_c f_c,     C_f = A_f b_f / h_d,
// a symmetric, positive (semi-)definite system. Conductances C live on faces: cx(i, j, k) is the
// face between cells i - 1 and i. Boundary conditions are folded into the faces on the boundary
// so that a kernel never branches on them:
//   Dirichlet: C_f = 2 A_f b_f / h (the face is half a cell away) with a ghost value of 0; the
//              data g enters the right-hand side as C_f g.
//   Neumann:   C_f = 0; the flux data A_f b_f q enters the right-hand side.
//   periodic:  C_f as inside; the ghost is a copy of the opposite cell.
// A masked (solid) cell has every conductance 0, Va = 0 and a diagonal of 1, so its value stays 0
// and the fluid next to it sees a zero-flux wall.

#include "core/field.hpp"

namespace slurry::poisson {

struct Coefficients {
  ConstView Va;          // V a per cell
  ConstView cx, cy, cz;  // face conductances (cz unused in 2-D)
  int dim;
};

inline double off_diagonal_sum(const Coefficients& k, ConstView u, int i, int j, int kk) noexcept {
  double s = k.cx(i, j, kk) * u(i - 1, j, kk) + k.cx(i + 1, j, kk) * u(i + 1, j, kk) +
             k.cy(i, j, kk) * u(i, j - 1, kk) + k.cy(i, j + 1, kk) * u(i, j + 1, kk);
  if (k.dim == 3) s += k.cz(i, j, kk) * u(i, j, kk - 1) + k.cz(i, j, kk + 1) * u(i, j, kk + 1);
  return s;
}

inline double diagonal(const Coefficients& k, int i, int j, int kk) noexcept {
  double d = k.Va(i, j, kk) + k.cx(i, j, kk) + k.cx(i + 1, j, kk) + k.cy(i, j, kk) + k.cy(i, j + 1, kk);
  if (k.dim == 3) d += k.cz(i, j, kk) + k.cz(i, j, kk + 1);
  return d;
}

// (A u)_c; `diag` is the precomputed diagonal (1 in masked cells, where the row is u_c).
inline double apply(const Coefficients& k, ConstView diag, ConstView u, int i, int j, int kk) noexcept {
  return diag(i, j, kk) * u(i, j, kk) - off_diagonal_sum(k, u, i, j, kk);
}

// Gauss-Seidel / Jacobi value of cell c for right-hand side r: the row solved for u_c.
inline double relaxed(const Coefficients& k, ConstView diag_inv, ConstView r, ConstView u, int i, int j,
                      int kk) noexcept {
  return (r(i, j, kk) + off_diagonal_sum(k, u, i, j, kk)) * diag_inv(i, j, kk);
}

}  // namespace slurry::poisson
