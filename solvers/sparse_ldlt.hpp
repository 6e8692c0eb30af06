#pragma once
// Sparse LDL^T factorisation of a symmetric positive definite matrix whose pattern is fixed while
// its values change: the multigrid's coarsest level, refactorised whenever the coefficients change
// (every step of a two-fluid run). The symbolic part (a fill-reducing AMD ordering, the
// elimination tree, the column counts of L) runs once per pattern and allocates; the numeric
// factorisation and the solves then allocate nothing.
//
// The numeric part is the up-looking algorithm of Davis (2005, ACM TOMS 31, 587, "Algorithm 849"):
// row k of L is found by a sparse triangular solve whose pattern is the reach of row k of A in the
// elimination tree, so the work is proportional to the flops of the factorisation.

#include <vector>

namespace slurry {

class SparseLdlt {
 public:
  // The pattern: the full symmetric matrix (both triangles) in compressed columns, n x n; row
  // indices need not be sorted, duplicates are summed.
  void analyse(int n, const std::vector<int>& col_start, const std::vector<int>& row_index);
  // Numeric factorisation for values Ax in the pattern's order; false if a pivot is not positive
  // (the matrix is not positive definite).
  bool factorise(const double* values);
  // Solves A x = b in place (b has n entries).
  void solve(double* b) const;
  int size() const { return n_; }
  bool analysed() const { return n_ > 0; }
  long factor_nonzeros() const { return long(Li_.size()); }

 private:
  int n_ = 0;
  std::vector<int> Ap_, Ai_, P_, Pinv_, parent_, Lp_, Li_;
  std::vector<double> Lx_, D_;
  // Work arrays of the numeric factorisation (Y, all zero between rows) and the solve (X).
  std::vector<double> Y_;
  mutable std::vector<double> X_;
  std::vector<int> flag_, pattern_, lnz_;
};

}  // namespace slurry
