// Error against cost for the pressure/viscous solve a u - div(b grad u) = f: slurry's multigrid
// (stationary V-cycles and MG-PCG) against Eigen's ICCG and hypre's PFMG and BoomerAMG, on the
// same matrices, to the same relative residual, in the same run; plus the machine's measured
// memory bandwidth and the traffic of slurry's V-cycle against it.
//
//   build/bin/bench_poisson [--dim 2|3] [--n N] [--coef constant|jump6] [--solver NAME] [--tol T]
//                           [--threads N] [--csv FILE]
//   solvers: mg mg-fmg mgpcg mgpcg-fmg eigen-iccg hypre-pfmg hypre-pfmg-pcg hypre-boomeramg
//            hypre-boomeramg-pcg   (-fmg: a full-multigrid initial guess, then cycles)
// With no --dim/--n/--coef/--solver it runs the whole matrix (2-D 256^2..2048^2, 3-D 64^3..192^3,
// both coefficients, every solver; Eigen ICCG only up to 1024^2 and 128^3, where it already takes
// minutes). Under `mpirun -np 2` only the hypre solvers run, distributed, and their rows say
// "-np2". Prints CSV (header once): solver,dim,n,coef,threads,setup_s,solve_s,iters,relres,maxerr
// and writes it to FILE (default results/bench/bench_poisson.csv, appended to when it exists)
// with FILE.json (bandwidth, V-cycle traffic) and the chart FILE.png.

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#ifdef SLURRY_HAVE_HYPRE
#include <mpi.h>
#include <HYPRE_utilities.h>
#endif

#include "bench/bench_common.hpp"
#include "bench/hypre_peer.hpp"
#include "bench/poisson_problem.hpp"
#include "core/parallel.hpp"
#include "solvers/multigrid.hpp"

using namespace slurry;
using namespace slurry::bench;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

struct Row {
  std::string solver;
  PoissonCase c;
  int threads = 1;
  double setup = 0, solve = 0;
  int iters = 0;
  double relres = 0, maxerr = 0;
  double bytes_per_cycle = 0;  // slurry mg only
};

std::string csv_row(const Row& r) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s,%d,%d,%s,%d,%.6g,%.6g,%d,%.3e,%.3e", r.solver.c_str(), r.c.dim, r.c.n,
                r.c.coef.c_str(), r.threads, r.setup, r.solve, r.iters, r.relres, r.maxerr);
  return buf;
}

// Measured copy bandwidth [GB/s]: a[i] = b[i] over 2 x 256 MiB with the run's thread count.
double copy_bandwidth() {
  const std::ptrdiff_t n = std::ptrdiff_t(1) << 25;
  std::vector<double> va(std::size_t(n), 0.0), vb(std::size_t(n), 1.0);
  double* a = va.data();
  const double* b = vb.data();
  const double t = best_time(5, [&] { parallel_for("bench_copy", n, [=](std::ptrdiff_t i) { a[i] = b[i]; }); });
  return 2.0 * 8.0 * double(n) / t / 1e9;
}

struct Problem {
  PoissonCase c;
  Grid grid;
  FieldStore s;
  explicit Problem(const PoissonCase& pc) : c(pc), grid(pc.grid()), s(grid) {
    for (const char* n : {"u", "f", "a", "bx", "by", "exact"}) s.add(n, "");
    if (c.dim == 3) s.add("bz", "");
    c.fill(s);
  }
  PoissonBc bc() const {
    PoissonBc b;
    b.face.fill(PoissonBcType::dirichlet);
    return b;
  }
  // Coefficients and the exact solution's Dirichlet data into a solver (set-up, timed by callers).
  void configure(Multigrid& mg) const {
    mg.set_coefficients(s["a"].view(), s["bx"].view(), s["by"].view(), c.dim == 3 ? ConstView(s["bz"].view()) : ConstView{});
    const PoissonLaw law = c.law();
    for (int f = 0; f < 2 * c.dim; ++f) mg.set_boundary_data(f, [law](double x, double y, double z) { return law.exact(x, y, z); });
  }
  double max_error(const double* x) const {  // x fastest, or the u field when x == nullptr
    const ConstView ex = s["exact"].view(), u = s["u"].view();
    double e = 0;
    std::size_t idx = 0;
    for (int k = 0; k < grid.n[2]; ++k)
      for (int j = 0; j < grid.n[1]; ++j)
        for (int i = 0; i < grid.n[0]; ++i, ++idx) e = std::max(e, std::fabs((x ? x[idx] : u(i, j, k)) - ex(i, j, k)));
    return e;
  }
};

// Relative residual ||b - A x|| / ||b|| of a solution vector, on slurry's assembled matrix.
double true_relres(const Multigrid& mg, const Grid& g, const std::vector<double>& b, const double* x) {
  double rr = 0, bb = 0;
  std::size_t idx = 0;
  const long long nx = g.n[0], ny = g.n[1];
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i, ++idx) {
        double st[7];
        mg.stencil_row(i, j, k, st);
        double ax = st[0] * x[idx];
        if (st[1] != 0) ax += st[1] * x[idx - 1];
        if (st[2] != 0) ax += st[2] * x[idx + 1];
        if (st[3] != 0) ax += st[3] * x[idx - std::size_t(nx)];
        if (st[4] != 0) ax += st[4] * x[idx + std::size_t(nx)];
        if (st[5] != 0) ax += st[5] * x[idx - std::size_t(nx * ny)];
        if (st[6] != 0) ax += st[6] * x[idx + std::size_t(nx * ny)];
        rr += (b[idx] - ax) * (b[idx] - ax);
        bb += b[idx] * b[idx];
      }
  return std::sqrt(rr / bb);
}

Row run_slurry(const PoissonCase& c, bool pcg, bool fmg, double tol, int threads) {
  Problem p(c);
  Row r{std::string(pcg ? "mgpcg" : "mg") + (fmg ? "-fmg" : ""), c, threads};
  MultigridOptions o;
  o.pcg = pcg;
  o.fmg = fmg;
  o.tol = tol;
  o.max_iterations = 500;
  const double t0 = now();
  Multigrid mg(p.grid, p.bc(), o);
  p.configure(mg);
  const double t1 = now();
  const SolveStats st = mg.solve(p.s["u"].view(), p.s["f"].view());
  const double t2 = now();
  r.setup = t1 - t0;
  r.solve = t2 - t1;
  r.iters = st.iterations;
  r.relres = st.relres;
  r.maxerr = p.max_error(nullptr);
  r.bytes_per_cycle = mg.fine_bytes_per_cycle();
  if (!st.converged) std::fprintf(stderr, "bench_poisson: %s %s\n", r.solver.c_str(), st.message.c_str());
  return r;
}

Row run_eigen(const PoissonCase& c, double tol) {
  Problem p(c);
  Row r{"eigen-iccg", c, 1};
  Multigrid mg(p.grid, p.bc(), {});
  p.configure(mg);
  std::vector<double> rhs;
  mg.assemble_rhs(p.s["f"].view(), rhs);
  const double t0 = now();
  std::vector<int> rows, cols;
  std::vector<double> vals;
  mg.assemble(rows, cols, vals);
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(vals.size());
  for (std::size_t k = 0; k < vals.size(); ++k) trip.emplace_back(rows[k], cols[k], vals[k]);
  const int N = int(p.grid.cells());
  Eigen::SparseMatrix<double> A(N, N);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper, Eigen::IncompleteCholesky<double>> cg;
  cg.setTolerance(tol);
  cg.setMaxIterations(20000);
  cg.compute(A);
  const double t1 = now();
  const Eigen::Map<const Eigen::VectorXd> b(rhs.data(), N);
  Eigen::VectorXd x = cg.solve(b);
  const double t2 = now();
  r.setup = t1 - t0;
  r.solve = t2 - t1;
  r.iters = int(cg.iterations());
  r.relres = true_relres(mg, p.grid, rhs, x.data());
  r.maxerr = p.max_error(x.data());
  return r;
}

Row run_hypre(const PoissonCase& c, const std::string& which, double tol, int ranks) {
  Problem p(c);
  Row r{"hypre-" + which + (ranks > 1 ? "-np" + std::to_string(ranks) : ""), c, 1};
  Multigrid mg(p.grid, p.bc(), {});
  p.configure(mg);
  std::vector<double> rhs;
  mg.assemble_rhs(p.s["f"].view(), rhs);
  const PeerResult h = hypre_solve(which, mg, p.grid, rhs, tol);
  r.setup = h.setup_s;
  r.solve = h.solve_s;
  r.iters = h.iters;
  if (!h.x.empty()) {
    r.relres = true_relres(mg, p.grid, rhs, h.x.data());
    r.maxerr = p.max_error(h.x.data());
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int rank = 0, ranks = 1;
#ifdef SLURRY_HAVE_HYPRE
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  HYPRE_Init();
#endif
  int dim = 0, n = 0, threads = 0;
  std::string coef, solver, csv = "results/bench/bench_poisson.csv";
  double tol = 1e-10;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto next = [&]() -> std::string {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "bench_poisson: %s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++a];
    };
    if (arg == "--dim") dim = std::atoi(next().c_str());
    else if (arg == "--n") n = std::atoi(next().c_str());
    else if (arg == "--coef") coef = next();
    else if (arg == "--solver") solver = next();
    else if (arg == "--tol") tol = std::atof(next().c_str());
    else if (arg == "--threads") threads = std::atoi(next().c_str());
    else if (arg == "--csv") csv = next();
    else {
      std::fprintf(stderr, "usage: bench_poisson [--dim 2|3] [--n N] [--coef constant|jump6] [--solver NAME] "
                           "[--tol T] [--threads N] [--csv FILE]\n");
      return 2;
    }
  }
  if ((dim && dim != 2 && dim != 3) || (!coef.empty() && coef != "constant" && coef != "jump6") || tol <= 0 ||
      (n && n < 8)) {
    std::fprintf(stderr, "bench_poisson: bad --dim, --n, --coef or --tol\n");
    return 2;
  }
  if (threads <= 0) threads = int(std::thread::hardware_concurrency());
  ThreadLimit limit(threads);

  std::vector<PoissonCase> cases;
  for (int d : {2, 3}) {
    if (dim && d != dim) continue;
    const std::vector<int> sizes = n ? std::vector<int>{n} : d == 2 ? std::vector<int>{256, 512, 1024, 2048} : std::vector<int>{64, 128, 192};
    for (int s : sizes)
      for (const char* cf : {"constant", "jump6"})
        if (coef.empty() || coef == cf) cases.push_back({d, s, cf});
  }
  std::vector<std::string> solvers = {"mg", "mg-fmg", "mgpcg", "mgpcg-fmg", "eigen-iccg", "hypre-pfmg", "hypre-pfmg-pcg", "hypre-boomeramg", "hypre-boomeramg-pcg"};
  if (!solver.empty()) solvers = {solver};
  if (ranks > 1) {  // distributed: hypre only
    std::vector<std::string> h;
    for (const auto& s : solvers)
      if (s.rfind("hypre-", 0) == 0) h.push_back(s);
    solvers = h;
  }
  const bool whole = solver.empty() && !dim && !n && coef.empty();

  const char* header = "solver,dim,n,coef,threads,setup_s,solve_s,iters,relres,maxerr";
  const bool append = std::filesystem::exists(csv);
  std::ofstream file;
  if (rank == 0) {
    std::printf("%s\n", header);
    std::fflush(stdout);
    if (!std::filesystem::path(csv).parent_path().empty()) std::filesystem::create_directories(std::filesystem::path(csv).parent_path());
    file.open(csv, std::ios::app);
    if (!append) file << header << "\n";
  }
  const double bandwidth = ranks == 1 ? copy_bandwidth() : 0.0;
  std::ostringstream json;
  json << "{\n  \"cpu\": \"" << cpu_model() << "\", \"compiler\": \"" << compiler() << "\", \"tbb\": \"" << tbb_version()
       << "\", \"threads\": " << threads << ", \"ranks\": " << ranks << ",\n  \"copy_bandwidth_GBs\": " << bandwidth
       << ",\n  \"mg_cycles\": [";
  bool first_json = true;

  for (const auto& c : cases)
    for (const auto& s : solvers) {
      if (whole && s == "eigen-iccg" && ((c.dim == 2 && c.n > 1024) || (c.dim == 3 && c.n > 128))) continue;
      if (s.rfind("hypre-", 0) == 0 && !hypre_available()) {
        if (rank == 0) std::fprintf(stderr, "bench_poisson: %s skipped: built without hypre\n", s.c_str());
        continue;
      }
      Row r;
      if (s == "mg" || s == "mgpcg" || s == "mg-fmg" || s == "mgpcg-fmg") {
        if (ranks > 1) continue;
        r = run_slurry(c, s.rfind("mgpcg", 0) == 0, s.find("-fmg") != std::string::npos, tol, threads);
        const double per_cycle = r.solve / std::max(1, r.iters);
        if (s == "mg") {
          json << (first_json ? "" : ",") << "\n    {\"dim\": " << c.dim << ", \"n\": " << c.n << ", \"coef\": \"" << c.coef
               << "\", \"cycle_s\": " << per_cycle << ", \"bytes_per_cycle\": " << r.bytes_per_cycle
               << ", \"achieved_GBs\": " << r.bytes_per_cycle / per_cycle / 1e9
               << ", \"fraction_of_bandwidth\": " << r.bytes_per_cycle / per_cycle / 1e9 / bandwidth << "}";
          first_json = false;
        }
      } else if (s == "eigen-iccg") {
        if (ranks > 1) continue;
        r = run_eigen(c, tol);
      } else if (s.rfind("hypre-", 0) == 0) {
        r = run_hypre(c, s.substr(6), tol, ranks);
      } else {
        if (rank == 0) std::fprintf(stderr, "bench_poisson: unknown solver %s\n", s.c_str());
        return 2;
      }
      if (rank == 0) {
        const std::string line = csv_row(r);
        std::printf("%s\n", line.c_str());
        std::fflush(stdout);
        file << line << "\n";
        file.flush();
      }
    }
  json << "\n  ]\n}\n";
  if (rank == 0) {
    if (ranks == 1) {
      std::ofstream(csv.substr(0, csv.size() - (csv.size() > 4 && csv.substr(csv.size() - 4) == ".csv" ? 4 : 0)) + ".json")
          << json.str();
      std::fprintf(stderr, "bench_poisson: copy bandwidth %.1f GB/s on %d threads; wrote %s\n", bandwidth, threads, csv.c_str());
    }
    file.close();
    draw_chart("plot_poisson.py", csv);
  }
#ifdef SLURRY_HAVE_HYPRE
  HYPRE_Finalize();
  MPI_Finalize();
#endif
  return 0;
}
