#include "solvers/sparse_ldlt.hpp"

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>

namespace slurry {

void SparseLdlt::analyse(int n, const std::vector<int>& col_start, const std::vector<int>& row_index) {
  n_ = n;
  Ap_ = col_start;
  Ai_ = row_index;
  // AMD on the pattern (Eigen's implementation; values do not matter for it).
  {
    Eigen::SparseMatrix<double> A(n, n);
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(Ai_.size());
    for (int j = 0; j < n; ++j)
      for (int p = Ap_[std::size_t(j)]; p < Ap_[std::size_t(j) + 1]; ++p) t.emplace_back(Ai_[std::size_t(p)], j, 1.0);
    A.setFromTriplets(t.begin(), t.end());
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> perm;
    Eigen::AMDOrdering<int> amd;
    amd(A, perm);
    // AMD's indices list the original index of each position in the new order (as Eigen's
    // SimplicialLDLT reads them): P_ is new -> old, Pinv_ old -> new.
    P_.assign(std::size_t(n), 0);
    Pinv_.assign(std::size_t(n), 0);
    for (int k = 0; k < n; ++k) {
      P_[std::size_t(k)] = perm.indices()[k];
      Pinv_[std::size_t(perm.indices()[k])] = k;
    }
  }
  // Elimination tree and column counts of L (the symbolic half of the up-looking algorithm).
  parent_.assign(std::size_t(n), -1);
  flag_.assign(std::size_t(n), -1);
  lnz_.assign(std::size_t(n), 0);
  for (int k = 0; k < n; ++k) {
    flag_[std::size_t(k)] = k;
    const int kk = P_[std::size_t(k)];
    for (int p = Ap_[std::size_t(kk)]; p < Ap_[std::size_t(kk) + 1]; ++p) {
      int i = Pinv_[std::size_t(Ai_[std::size_t(p)])];
      if (i >= k) continue;
      for (; flag_[std::size_t(i)] != k; i = parent_[std::size_t(i)]) {
        if (parent_[std::size_t(i)] == -1) parent_[std::size_t(i)] = k;
        ++lnz_[std::size_t(i)];
        flag_[std::size_t(i)] = k;
      }
    }
  }
  Lp_.assign(std::size_t(n) + 1, 0);
  for (int k = 0; k < n; ++k) Lp_[std::size_t(k) + 1] = Lp_[std::size_t(k)] + lnz_[std::size_t(k)];
  Li_.assign(std::size_t(Lp_[std::size_t(n)]), 0);
  Lx_.assign(std::size_t(Lp_[std::size_t(n)]), 0.0);
  D_.assign(std::size_t(n), 0.0);
  Y_.assign(std::size_t(n), 0.0);
  X_.assign(std::size_t(n), 0.0);
  pattern_.assign(std::size_t(n), 0);
}

bool SparseLdlt::factorise(const double* Ax) {
  const int n = n_;
  int* flag = flag_.data();
  int* pattern = pattern_.data();
  int* lnz = lnz_.data();
  double* Y = Y_.data();
  for (int k = 0; k < n; ++k) {
    // Row k of L: scatter column P[k] of A (its upper part in the new order) into Y and find the
    // nonzero pattern as the reach in the elimination tree, topologically ordered.
    Y[k] = 0.0;
    int top = n;
    flag[k] = k;
    lnz[k] = 0;
    const int kk = P_[std::size_t(k)];
    for (int p = Ap_[std::size_t(kk)]; p < Ap_[std::size_t(kk) + 1]; ++p) {
      int i = Pinv_[std::size_t(Ai_[std::size_t(p)])];
      if (i > k) continue;
      Y[i] += Ax[p];
      int len = 0;
      for (; flag[i] != k; i = parent_[std::size_t(i)]) {
        pattern[len++] = i;
        flag[i] = k;
      }
      while (len > 0) pattern[--top] = pattern[--len];
    }
    // The sparse triangular solve and the pivot.
    double d = Y[k];
    Y[k] = 0.0;
    for (; top < n; ++top) {
      const int i = pattern[top];
      const double yi = Y[i];
      Y[i] = 0.0;
      const int p2 = Lp_[std::size_t(i)] + lnz[i];
      for (int p = Lp_[std::size_t(i)]; p < p2; ++p) Y[Li_[std::size_t(p)]] -= Lx_[std::size_t(p)] * yi;
      const double l_ki = yi / D_[std::size_t(i)];
      d -= l_ki * yi;
      Li_[std::size_t(p2)] = k;
      Lx_[std::size_t(p2)] = l_ki;
      ++lnz[i];
    }
    if (!(d > 0.0)) {
      for (int i = 0; i < n; ++i) Y[i] = 0.0;  // the next factorisation starts from zero
      return false;
    }
    D_[std::size_t(k)] = d;
  }
  return true;
}

void SparseLdlt::solve(double* b) const {
  const int n = n_;
  double* x = X_.data();
  for (int k = 0; k < n; ++k) x[k] = b[P_[std::size_t(k)]];
  for (int j = 0; j < n; ++j)  // L y = x
    for (int p = Lp_[std::size_t(j)]; p < Lp_[std::size_t(j) + 1]; ++p) x[Li_[std::size_t(p)]] -= Lx_[std::size_t(p)] * x[j];
  for (int j = 0; j < n; ++j) x[j] /= D_[std::size_t(j)];
  for (int j = n - 1; j >= 0; --j)  // L^T x = y
    for (int p = Lp_[std::size_t(j)]; p < Lp_[std::size_t(j) + 1]; ++p) x[j] -= Lx_[std::size_t(p)] * x[Li_[std::size_t(p)]];
  for (int k = 0; k < n; ++k) b[P_[std::size_t(k)]] = x[k];
}

}  // namespace slurry
