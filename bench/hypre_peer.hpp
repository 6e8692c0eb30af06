#pragma once
// hypre as a peer of the multigrid benchmark: PFMG through the Struct interface and BoomerAMG
// through IJ/ParCSR, each on exactly the matrix and right-hand side slurry solves (taken from
// Multigrid::stencil_row and assemble_rhs). Under MPI the grid is cut into slabs along its
// slowest direction, one per rank.

#include <string>
#include <vector>

#include "solvers/multigrid.hpp"

namespace slurry::bench {

struct PeerResult {
  double setup_s = 0, solve_s = 0, relres = 0;
  int iters = 0;
  std::vector<double> x;  // the full solution (on rank 0), x fastest
};

bool hypre_available();
// solver: "pfmg" | "pfmg-pcg" | "boomeramg" | "boomeramg-pcg". Collective over all ranks.
PeerResult hypre_solve(const std::string& solver, const Multigrid& mg, const Grid& grid,
                       const std::vector<double>& rhs, double tol);

}  // namespace slurry::bench
