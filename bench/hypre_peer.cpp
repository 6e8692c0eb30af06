#include "bench/hypre_peer.hpp"

#include <chrono>
#include <stdexcept>

#ifdef SLURRY_HAVE_HYPRE
#include <mpi.h>
#include <HYPRE.h>
#include <HYPRE_IJ_mv.h>
#include <HYPRE_parcsr_ls.h>
#include <HYPRE_struct_ls.h>
#endif

namespace slurry::bench {

#ifndef SLURRY_HAVE_HYPRE
bool hypre_available() { return false; }
PeerResult hypre_solve(const std::string&, const Multigrid&, const Grid&, const std::vector<double>&, double) {
  throw std::runtime_error("bench_poisson was built without hypre (install libhypre-dev and reconfigure)");
}
#else
bool hypre_available() { return true; }

namespace {
double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
}  // namespace

PeerResult hypre_solve(const std::string& solver, const Multigrid& mg, const Grid& g, const std::vector<double>& rhs,
                       double tol) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const int dim = g.dim, slow = dim - 1;
  const int nslow = g.n[slow];
  const int first = int((long long)nslow * rank / size), last = int((long long)nslow * (rank + 1) / size);  // [first, last)
  const long long plane = (long long)g.n[0] * (dim == 3 ? g.n[1] : 1);
  const long long row0 = plane * first, rows = plane * (last - first);
  const int entries = 1 + 2 * dim;
  // Local stencil values, cell order x fastest; hypre's stencil order below matches.
  std::vector<double> values(static_cast<std::size_t>(rows * entries)), b(static_cast<std::size_t>(rows)), x0(static_cast<std::size_t>(rows), 0.0);
  {
    std::size_t c = 0;
    for (int k = dim == 3 ? first : 0; k < (dim == 3 ? last : 1); ++k)
      for (int j = dim == 3 ? 0 : first; j < (dim == 3 ? g.n[1] : last); ++j)
        for (int i = 0; i < g.n[0]; ++i, ++c) {
          double st[7];
          mg.stencil_row(i, j, k, st);
          for (int e = 0; e < entries; ++e) values[c * entries + std::size_t(e)] = st[e];
          b[c] = rhs[std::size_t(row0) + c];
        }
  }
  PeerResult out;
  std::vector<double> xlocal(static_cast<std::size_t>(rows));
  MPI_Barrier(MPI_COMM_WORLD);
  const double t0 = now();
  double t1 = 0, t2 = 0;

  if (solver == "pfmg" || solver == "pfmg-pcg") {
    HYPRE_StructGrid grid;
    HYPRE_StructGridCreate(MPI_COMM_WORLD, dim, &grid);
    HYPRE_Int lo[3] = {0, 0, 0}, hi[3] = {g.n[0] - 1, g.n[1] - 1, g.n[2] - 1};
    lo[slow] = first;
    hi[slow] = last - 1;
    HYPRE_StructGridSetExtents(grid, lo, hi);
    HYPRE_StructGridAssemble(grid);
    HYPRE_StructStencil stencil;
    HYPRE_StructStencilCreate(dim, entries, &stencil);
    HYPRE_Int offsets[7][3] = {{0, 0, 0}, {-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    for (int e = 0; e < entries; ++e) HYPRE_StructStencilSetElement(stencil, e, offsets[e]);
    HYPRE_StructMatrix A;
    HYPRE_StructMatrixCreate(MPI_COMM_WORLD, grid, stencil, &A);
    HYPRE_StructMatrixInitialize(A);
    HYPRE_Int idx[7] = {0, 1, 2, 3, 4, 5, 6};
    HYPRE_StructMatrixSetBoxValues(A, lo, hi, entries, idx, values.data());
    HYPRE_StructMatrixAssemble(A);
    HYPRE_StructVector vb, vx;
    HYPRE_StructVectorCreate(MPI_COMM_WORLD, grid, &vb);
    HYPRE_StructVectorCreate(MPI_COMM_WORLD, grid, &vx);
    HYPRE_StructVectorInitialize(vb);
    HYPRE_StructVectorInitialize(vx);
    HYPRE_StructVectorSetBoxValues(vb, lo, hi, b.data());
    HYPRE_StructVectorSetBoxValues(vx, lo, hi, x0.data());
    HYPRE_StructVectorAssemble(vb);
    HYPRE_StructVectorAssemble(vx);
    HYPRE_StructSolver pfmg, pcg = nullptr;
    HYPRE_StructPFMGCreate(MPI_COMM_WORLD, &pfmg);
    HYPRE_StructPFMGSetRelaxType(pfmg, 2);  // red-black Gauss-Seidel, symmetric
    HYPRE_StructPFMGSetRAPType(pfmg, 0);    // Galerkin
    HYPRE_StructPFMGSetNumPreRelax(pfmg, 1);
    HYPRE_StructPFMGSetNumPostRelax(pfmg, 1);
    HYPRE_Int iters = 0;
    HYPRE_Real rel = 0;
    if (solver == "pfmg") {
      HYPRE_StructPFMGSetTol(pfmg, tol);
      HYPRE_StructPFMGSetMaxIter(pfmg, 500);
      HYPRE_StructPFMGSetLogging(pfmg, 1);
      HYPRE_StructPFMGSetup(pfmg, A, vb, vx);
      t1 = now();
      HYPRE_StructPFMGSolve(pfmg, A, vb, vx);
      t2 = now();
      HYPRE_StructPFMGGetNumIterations(pfmg, &iters);
      HYPRE_StructPFMGGetFinalRelativeResidualNorm(pfmg, &rel);
    } else {
      HYPRE_StructPFMGSetTol(pfmg, 0.0);
      HYPRE_StructPFMGSetMaxIter(pfmg, 1);
      HYPRE_StructPFMGSetZeroGuess(pfmg);
      HYPRE_StructPCGCreate(MPI_COMM_WORLD, &pcg);
      HYPRE_StructPCGSetTol(pcg, tol);
      HYPRE_StructPCGSetMaxIter(pcg, 500);
      HYPRE_StructPCGSetTwoNorm(pcg, 1);
      HYPRE_StructPCGSetLogging(pcg, 1);
      HYPRE_StructPCGSetPrecond(pcg, HYPRE_StructPFMGSolve, HYPRE_StructPFMGSetup, pfmg);
      HYPRE_StructPCGSetup(pcg, A, vb, vx);
      t1 = now();
      HYPRE_StructPCGSolve(pcg, A, vb, vx);
      t2 = now();
      HYPRE_StructPCGGetNumIterations(pcg, &iters);
      HYPRE_StructPCGGetFinalRelativeResidualNorm(pcg, &rel);
    }
    HYPRE_StructVectorGetBoxValues(vx, lo, hi, xlocal.data());
    out.iters = iters;
    out.relres = rel;
    if (pcg) HYPRE_StructPCGDestroy(pcg);
    HYPRE_StructPFMGDestroy(pfmg);
    HYPRE_StructVectorDestroy(vb);
    HYPRE_StructVectorDestroy(vx);
    HYPRE_StructMatrixDestroy(A);
    HYPRE_StructStencilDestroy(stencil);
    HYPRE_StructGridDestroy(grid);
  } else if (solver == "boomeramg" || solver == "boomeramg-pcg") {
    const HYPRE_BigInt ilo = row0, ihi = row0 + rows - 1;
    HYPRE_IJMatrix ij;
    HYPRE_IJMatrixCreate(MPI_COMM_WORLD, ilo, ihi, ilo, ihi, &ij);
    HYPRE_IJMatrixSetObjectType(ij, HYPRE_PARCSR);
    std::vector<HYPRE_Int> sizes(static_cast<std::size_t>(rows), entries);
    HYPRE_IJMatrixSetRowSizes(ij, sizes.data());
    HYPRE_IJMatrixInitialize(ij);
    const long long nx = g.n[0], ny = g.n[1];
    const long long strides[3] = {1, nx, nx * ny};
    std::vector<HYPRE_BigInt> cols(static_cast<std::size_t>(entries));
    std::vector<double> vals(static_cast<std::size_t>(entries));
    for (long long c = 0; c < rows; ++c) {
      const long long row = row0 + c;
      const long long ijk[3] = {row % nx, (row / nx) % ny, row / (nx * ny)};
      HYPRE_Int ncols = 0;
      for (int e = 0; e < entries; ++e) {
        const double v = values[std::size_t(c * entries + e)];
        if (e > 0 && v == 0.0) continue;
        long long col = row;
        if (e > 0) {
          const int d = (e - 1) / 2;
          const int s = (e - 1) % 2 ? 1 : -1;
          long long q = ijk[d] + s;  // periodic wrap (not used by these problems)
          if (q < 0) q += g.n[d];
          if (q >= g.n[d]) q -= g.n[d];
          col = row + (q - ijk[d]) * strides[d];
        }
        cols[std::size_t(ncols)] = col;
        vals[std::size_t(ncols)] = v;
        ++ncols;
      }
      HYPRE_BigInt r = row;
      HYPRE_IJMatrixSetValues(ij, 1, &ncols, &r, cols.data(), vals.data());
    }
    HYPRE_IJMatrixAssemble(ij);
    HYPRE_ParCSRMatrix A;
    HYPRE_IJMatrixGetObject(ij, (void**)&A);
    std::vector<HYPRE_BigInt> ids(static_cast<std::size_t>(rows));
    for (long long c = 0; c < rows; ++c) ids[std::size_t(c)] = row0 + c;
    HYPRE_IJVector ib, ix;
    HYPRE_IJVectorCreate(MPI_COMM_WORLD, ilo, ihi, &ib);
    HYPRE_IJVectorCreate(MPI_COMM_WORLD, ilo, ihi, &ix);
    HYPRE_IJVectorSetObjectType(ib, HYPRE_PARCSR);
    HYPRE_IJVectorSetObjectType(ix, HYPRE_PARCSR);
    HYPRE_IJVectorInitialize(ib);
    HYPRE_IJVectorInitialize(ix);
    HYPRE_IJVectorSetValues(ib, HYPRE_Int(rows), ids.data(), b.data());
    HYPRE_IJVectorSetValues(ix, HYPRE_Int(rows), ids.data(), x0.data());
    HYPRE_IJVectorAssemble(ib);
    HYPRE_IJVectorAssemble(ix);
    HYPRE_ParVector pb, px;
    HYPRE_IJVectorGetObject(ib, (void**)&pb);
    HYPRE_IJVectorGetObject(ix, (void**)&px);
    HYPRE_Solver amg, pcg = nullptr;
    HYPRE_BoomerAMGCreate(&amg);
    HYPRE_BoomerAMGSetCoarsenType(amg, 10);     // HMIS
    HYPRE_BoomerAMGSetInterpType(amg, 6);       // extended+i
    HYPRE_BoomerAMGSetPMaxElmts(amg, 4);
    HYPRE_BoomerAMGSetRelaxType(amg, 6);        // hybrid symmetric Gauss-Seidel
    HYPRE_BoomerAMGSetNumSweeps(amg, 1);
    HYPRE_BoomerAMGSetStrongThreshold(amg, dim == 3 ? 0.5 : 0.25);
    HYPRE_BoomerAMGSetAggNumLevels(amg, dim == 3 ? 1 : 0);
    HYPRE_BoomerAMGSetPrintLevel(amg, 0);
    HYPRE_Int iters = 0;
    HYPRE_Real rel = 0;
    if (solver == "boomeramg") {
      HYPRE_BoomerAMGSetTol(amg, tol);
      HYPRE_BoomerAMGSetMaxIter(amg, 500);
      HYPRE_BoomerAMGSetup(amg, A, pb, px);
      t1 = now();
      HYPRE_BoomerAMGSolve(amg, A, pb, px);
      t2 = now();
      HYPRE_BoomerAMGGetNumIterations(amg, &iters);
      HYPRE_BoomerAMGGetFinalRelativeResidualNorm(amg, &rel);
    } else {
      HYPRE_BoomerAMGSetTol(amg, 0.0);
      HYPRE_BoomerAMGSetMaxIter(amg, 1);
      HYPRE_ParCSRPCGCreate(MPI_COMM_WORLD, &pcg);
      HYPRE_PCGSetTol(pcg, tol);
      HYPRE_PCGSetMaxIter(pcg, 500);
      HYPRE_PCGSetTwoNorm(pcg, 1);
      HYPRE_PCGSetLogging(pcg, 1);
      HYPRE_PCGSetPrecond(pcg, (HYPRE_PtrToSolverFcn)HYPRE_BoomerAMGSolve, (HYPRE_PtrToSolverFcn)HYPRE_BoomerAMGSetup, amg);
      HYPRE_ParCSRPCGSetup(pcg, A, pb, px);
      t1 = now();
      HYPRE_ParCSRPCGSolve(pcg, A, pb, px);
      t2 = now();
      HYPRE_PCGGetNumIterations(pcg, &iters);
      HYPRE_PCGGetFinalRelativeResidualNorm(pcg, &rel);
    }
    HYPRE_IJVectorGetValues(ix, HYPRE_Int(rows), ids.data(), xlocal.data());
    out.iters = iters;
    out.relres = rel;
    if (pcg) HYPRE_ParCSRPCGDestroy(pcg);
    HYPRE_BoomerAMGDestroy(amg);
    HYPRE_IJVectorDestroy(ib);
    HYPRE_IJVectorDestroy(ix);
    HYPRE_IJMatrixDestroy(ij);
  } else {
    throw std::invalid_argument("unknown hypre solver " + solver);
  }
  // Times of the slowest rank.
  double setup = t1 - t0, solve = t2 - t1;
  MPI_Allreduce(MPI_IN_PLACE, &setup, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &solve, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  out.setup_s = setup;
  out.solve_s = solve;
  // Gather the solution on rank 0.
  std::vector<int> counts(static_cast<std::size_t>(size)), displs(static_cast<std::size_t>(size));
  const int mine = int(rows);
  MPI_Gather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (rank == 0) {
    for (int r = 1; r < size; ++r) displs[std::size_t(r)] = displs[std::size_t(r - 1)] + counts[std::size_t(r - 1)];
    out.x.resize(g.cells());
  }
  MPI_Gatherv(xlocal.data(), mine, MPI_DOUBLE, rank == 0 ? out.x.data() : nullptr, counts.data(), displs.data(),
              MPI_DOUBLE, 0, MPI_COMM_WORLD);
  return out;
}
#endif

}  // namespace slurry::bench
