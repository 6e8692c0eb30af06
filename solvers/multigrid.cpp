#include "solvers/multigrid.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/parallel.hpp"
#include "kernels/mg_transfer_kernels.hpp"
#include "kernels/poisson_kernels.hpp"

namespace slurry {

namespace {

// The two directions transverse to d, in order.
std::array<int, 2> transverse(int d) {
  if (d == 0) return {1, 2};
  if (d == 1) return {0, 2};
  return {0, 1};
}

Box interior(const Grid& g) {
  Box b;
  b.hi = g.n;
  return b;
}

}  // namespace

struct Multigrid::Level {
  Grid grid;
  FieldStore s;
  std::array<std::vector<double>, 6> data;  // boundary data on this level's faces
  explicit Level(const Grid& g) : grid(g), s(g) {}
  View v(const char* name) { return s[name].view(); }
  ConstView c(const char* name) const { return s[name].view(); }
};

struct Multigrid::Direct {
  std::vector<int> index;  // cell -> unknown
  Eigen::VectorXd rhs, sol;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  bool use_lu = false;
};

Multigrid::Multigrid(const Grid& grid, const PoissonBc& bc, MultigridOptions options)
    : grid_(Grid::make(grid.geometry, grid.n, grid.lo, grid.hi, 1)), bc_(bc), opt_(options) {
  for (int d = 0; d < grid_.dim; ++d) {
    const bool lo = bc_.face[2 * d] == PoissonBcType::periodic, hi = bc_.face[2 * d + 1] == PoissonBcType::periodic;
    if (lo != hi) throw std::invalid_argument("multigrid: periodic on one face of a direction needs it on the other");
  }
  for (int f = 0; f < 6; ++f) {
    const int d = f / 2;
    if (d >= grid_.dim) continue;
    const auto t = transverse(d);
    face_data_[std::size_t(f)].assign(std::size_t(grid_.n[t[0]]) * grid_.n[t[1]], 0.0);
  }
  build_levels();
  ensure_workspace();
}

Multigrid::~Multigrid() = default;

// Workspaces that only some options use, allocated once when the options first ask for them.
void Multigrid::ensure_workspace() {
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    FieldStore& s = levels_[l]->s;
    auto need = [&](const char* name) {
      if (!s.has(name)) s.add(name, "");
    };
    if (opt_.smoother == Smoother::jacobi) need("tmp");
    if (opt_.fmg) need("src");
    if (l == 0 && opt_.pcg)
      for (const char* name : {"x", "pr", "pz", "pp", "pq"}) need(name);
  }
}

void Multigrid::set_options(const MultigridOptions& o) {
  opt_ = o;
  ensure_workspace();
}

int Multigrid::levels() const { return int(levels_.size()); }
const Grid& Multigrid::level_grid(int l) const { return levels_[std::size_t(l)]->grid; }

void Multigrid::build_levels() {
  Grid g = grid_;
  while (true) {
    auto level = std::make_unique<Level>(g);
    for (const char* name : {"u", "rhs", "res", "Va", "diag", "dinv", "mask", "bterm", "bx", "by", "cx", "cy"})
      level->s.add(name, "");
    if (g.dim == 3) {
      level->s.add("bz", "");
      level->s.add("cz", "");
    }
    for (const char* name : {"wx", "wy"}) level->s.add(name, "");
    if (g.dim == 3) level->s.add("wz", "");
    for (int f = 0; f < 2 * g.dim; ++f) {
      const auto t = transverse(f / 2);
      level->data[std::size_t(f)].assign(std::size_t(g.n[t[0]]) * g.n[t[1]], 0.0);
    }
    levels_.push_back(std::move(level));
    bool can = long(g.cells()) > opt_.coarsest_cells;
    for (int d = 0; d < g.dim; ++d) can = can && g.n[d] % 2 == 0 && g.n[d] >= 4;
    if (!can) break;
    std::array<int, 3> n = g.n;
    for (int d = 0; d < g.dim; ++d) n[d] /= 2;
    g = Grid::make(g.geometry, n, g.lo, g.hi, 1);
  }
}

// ---- coefficients ------------------------------------------------------------------------------

void Multigrid::set_coefficients(ConstView a, ConstView bx, ConstView by, ConstView bz, ConstView mask) {
  Level& L = *levels_[0];
  const Grid g = L.grid;
  const View m = L.v("mask"), Va = L.v("Va");
  const bool has_mask = mask.p != nullptr;
  parallel_for("mg_mask", interior(g), [=](int i, int j, int k) {
    const double mk = has_mask ? (mask(i, j, k) > 0.5 ? 1.0 : 0.0) : 1.0;
    m(i, j, k) = mk;
    Va(i, j, k) = mk * a(i, j, k) * g.cell_volume(i, j, k);
  });
  for (int d = 0; d < g.dim; ++d) {
    const ConstView bin = d == 0 ? bx : d == 1 ? by : bz;
    const View b = L.v(d == 0 ? "bx" : d == 1 ? "by" : "bz");
    Box faces = interior(g);
    faces.hi[d] += 1;
    parallel_for("mg_b_fine", faces, [=](int i, int j, int k) { b(i, j, k) = bin(i, j, k); });
  }
  singular_ = true;
  for (int f = 0; f < 2 * g.dim; ++f)
    if (bc_.face[std::size_t(f)] == PoissonBcType::dirichlet) singular_ = false;
  if (singular_) {
    const ConstView Vac = L.c("Va");
    const double total = parallel_reduce("mg_va_sum", interior(g), 0.0, [](double x, double y) { return x + y; },
                                         [=](int i, int j, int k) { return Vac(i, j, k); });
    singular_ = total == 0.0;
  }
  finish_level(0);
  for (int l = 0; l + 1 < levels(); ++l) {
    transfer_weights(l);
    coarsen_coefficients(l);
    finish_level(l + 1);
  }
  coarsen_boundary_data();

  // Coarsest level: assemble and factorise once.
  direct_ = std::make_unique<Direct>();
  Level& C = *levels_.back();
  const Grid& cg = C.grid;
  direct_->index.assign(cg.cells(), -1);
  int unknowns = 0;
  const ConstView cm = C.c("mask");
  for (int k = 0; k < cg.n[2]; ++k)
    for (int j = 0; j < cg.n[1]; ++j)
      for (int i = 0; i < cg.n[0]; ++i)
        if (cm(i, j, k) > 0) direct_->index[std::size_t(i + cg.n[0] * (j + std::size_t(cg.n[1]) * k))] = unknowns++;
  std::vector<Eigen::Triplet<double>> trip;
  const poisson::Coefficients K{C.c("Va"), C.c("cx"), C.c("cy"), cg.dim == 3 ? C.c("cz") : ConstView{}, cg.dim};
  const ConstView diag = C.c("diag");
  auto id = [&](int i, int j, int k) {
    for (int d = 0; d < cg.dim; ++d) {
      int* c = d == 0 ? &i : d == 1 ? &j : &k;
      if (*c < 0) *c += cg.n[d];
      if (*c >= cg.n[d]) *c -= cg.n[d];
    }
    return direct_->index[std::size_t(i + cg.n[0] * (j + std::size_t(cg.n[1]) * k))];
  };
  int pinned = -1;
  for (int k = 0; k < cg.n[2]; ++k)
    for (int j = 0; j < cg.n[1]; ++j)
      for (int i = 0; i < cg.n[0]; ++i) {
        const int row = id(i, j, k);
        if (row < 0) continue;
        if (singular_ && pinned < 0) {
          pinned = row;
          trip.emplace_back(row, row, 1.0);
          continue;
        }
        trip.emplace_back(row, row, diag(i, j, k));
        auto off = [&](double c, int ii, int jj, int kk, bool inside) {
          if (c == 0.0 || !inside) return;
          const int col = id(ii, jj, kk);
          if (col >= 0 && col != pinned) trip.emplace_back(row, col, -c);
        };
        const bool px = bc_.face[0] == PoissonBcType::periodic, py = bc_.face[2] == PoissonBcType::periodic,
                   pz = bc_.face[4] == PoissonBcType::periodic;
        off(K.cx(i, j, k), i - 1, j, k, i > 0 || px);
        off(K.cx(i + 1, j, k), i + 1, j, k, i + 1 < cg.n[0] || px);
        off(K.cy(i, j, k), i, j - 1, k, j > 0 || py);
        off(K.cy(i, j + 1, k), i, j + 1, k, j + 1 < cg.n[1] || py);
        if (cg.dim == 3) {
          off(K.cz(i, j, k), i, j, k - 1, k > 0 || pz);
          off(K.cz(i, j, k + 1), i, j, k + 1, k + 1 < cg.n[2] || pz);
        }
      }
  Eigen::SparseMatrix<double> A(unknowns, unknowns);
  A.setFromTriplets(trip.begin(), trip.end());
  direct_->rhs.resize(unknowns);
  direct_->sol.resize(unknowns);
  direct_->use_lu = singular_;  // the pinned row breaks symmetry
  if (direct_->use_lu) {
    direct_->lu.compute(A);
    if (direct_->lu.info() != Eigen::Success) throw std::runtime_error("multigrid: coarsest-level LU failed");
  } else {
    direct_->ldlt.compute(A);
    if (direct_->ldlt.info() != Eigen::Success) throw std::runtime_error("multigrid: coarsest-level LDLT failed");
  }
  has_coefficients_ = true;
}

void Multigrid::coarsen_coefficients(int l) {
  Level& F = *levels_[std::size_t(l)];
  Level& C = *levels_[std::size_t(l + 1)];
  const Grid fg = F.grid, cg = C.grid;
  const int dim = cg.dim;
  const ConstView fm = F.c("mask"), fVa = F.c("Va");
  const View cm = C.v("mask"), cVa = C.v("Va");
  parallel_for("mg_coarsen_cells", interior(cg), [=](int I, int J, int K) {
    double m = 0, va = 0;
    for (int c = 0; c < (dim == 3 ? 8 : 4); ++c) {
      const int i = 2 * I + (c & 1), j = 2 * J + ((c >> 1) & 1), k = dim == 3 ? 2 * K + (c >> 2) : 0;
      m = std::max(m, fm(i, j, k));
      va += fVa(i, j, k);
    }
    cm(I, J, K) = m;
    cVa(I, J, K) = va;
  });
  const bool harmonic = opt_.coarse_b == CoarseAverage::harmonic;
  if (!harmonic && !fg.axisymmetric()) {
    // Equal subface areas: the plain mean of the 2 (4) fine faces under each coarse face.
    for (int d = 0; d < dim; ++d) {
      const char* bn = d == 0 ? "bx" : d == 1 ? "by" : "bz";
      const ConstView fb = F.c(bn);
      const View cb = C.v(bn);
      Box faces = interior(cg);
      faces.hi[d] += 1;
      const auto t = transverse(d);
      int o1[3] = {0, 0, 0}, o2[3] = {0, 0, 0};
      o1[t[0]] = 1;
      o2[t[1]] = 1;  // t[1] = z in 2-D: never used there
      const double scale = dim == 3 ? 0.25 : 0.5;
      parallel_for("mg_coarsen_faces_mean", faces, [=](int I, int J, int K) {
        const int i = 2 * I, j = 2 * J, k = dim == 3 ? 2 * K : 0;
        double s = fb(i, j, k) + fb(i + o1[0], j + o1[1], k + o1[2]);
        if (dim == 3)
          s += fb(i + o2[0], j + o2[1], k + o2[2]) + fb(i + o1[0] + o2[0], j + o1[1] + o2[1], k + o1[2] + o2[2]);
        cb(I, J, K) = scale * s;
      });
    }
    return;
  }
  for (int d = 0; d < dim; ++d) {
    const char* bn = d == 0 ? "bx" : d == 1 ? "by" : "bz";
    const ConstView fb = F.c(bn);
    const View cb = C.v(bn);
    const auto t = transverse(d);
    const int nf = fg.n[d];
    const bool periodic = bc_.face[std::size_t(2 * d)] == PoissonBcType::periodic;
    Box faces = interior(cg);
    faces.hi[d] += 1;
    parallel_for("mg_coarsen_faces", faces, [=](int I, int J, int K) {
      const int C3[3] = {I, J, K};
      double area = 0, sum = 0;
      for (int s2 = 0; s2 < (t[1] < dim ? 2 : 1); ++s2)
        for (int s1 = 0; s1 < 2; ++s1) {
          int f3[3];
          f3[d] = 2 * C3[d];
          f3[t[0]] = 2 * C3[t[0]] + s1;
          f3[t[1]] = t[1] < dim ? 2 * C3[t[1]] + s2 : 0;
          const double A = fg.face_area(d, f3[0], f3[1], f3[2]);
          double row;
          if (!harmonic) {
            row = fb(f3[0], f3[1], f3[2]);
          } else {
            // Series along the normal: the link between the two coarse centres is half of the
            // fine link 2F-1, all of 2F and half of 2F+1 (at a physical boundary: half of the
            // boundary link and half of the next).
            double resistance = 0, length = 0;
            bool blocked = false;
            for (int m = -1; m <= 1; ++m) {
              int fi = f3[d] + m;
              const bool boundary = !periodic && (f3[d] == 0 || f3[d] == nf);
              double w = m == 0 ? (boundary ? 0.5 : 1.0) : 0.5;
              if (periodic) fi = (fi % nf + nf) % nf;
              else if (fi < 0 || fi > nf) continue;
              int g3[3] = {f3[0], f3[1], f3[2]};
              g3[d] = fi;
              const double bf = fb(g3[0], g3[1], g3[2]);
              if (bf <= 0) blocked = true;
              else resistance += w / bf;
              length += w;
            }
            row = blocked || resistance <= 0 ? 0.0 : length / resistance;
          }
          area += A;
          sum += A * row;
        }
      cb(I, J, K) = area > 0 ? sum / area : 0.0;
    });
  }
}

// b closed at solid cells, conductances from b with the boundary rules, then the diagonal.
void Multigrid::finish_level(int l) {
  Level& L = *levels_[std::size_t(l)];
  const Grid g = L.grid;
  const ConstView m = L.c("mask");
  for (int d = 0; d < g.dim; ++d) {
    const View b = L.v(d == 0 ? "bx" : d == 1 ? "by" : "bz");
    const View c = L.v(d == 0 ? "cx" : d == 1 ? "cy" : "cz");
    const bool periodic = bc_.face[std::size_t(2 * d)] == PoissonBcType::periodic;
    const bool dir_lo = bc_.face[std::size_t(2 * d)] == PoissonBcType::dirichlet;
    const bool dir_hi = bc_.face[std::size_t(2 * d + 1)] == PoissonBcType::dirichlet;
    const int n = g.n[d];
    Box faces = interior(g);
    faces.hi[d] += 1;
    // Faces 0 .. n - 1 in parallel; on a periodic direction face n is face 0 again.
    Box lower = faces;
    lower.hi[d] = n;
    parallel_for("mg_close_solid", lower, [=](int i, int j, int k) {
      int lo[3] = {i, j, k}, hi[3] = {i, j, k};
      lo[d] -= 1;
      if (lo[d] < 0) lo[d] = periodic ? n - 1 : 0;
      b(i, j, k) *= m(lo[0], lo[1], lo[2]) * m(hi[0], hi[1], hi[2]);
    });
    Box top = faces;
    top.lo[d] = n;
    parallel_for("mg_close_solid_top", top, [=](int i, int j, int k) {
      int in[3] = {i, j, k}, zero[3] = {i, j, k};
      in[d] = n - 1;
      zero[d] = 0;
      b(i, j, k) = periodic ? b(zero[0], zero[1], zero[2]) : b(i, j, k) * m(in[0], in[1], in[2]);
    });
    parallel_for("mg_conductance", faces, [=](int i, int j, int k) {
      const int f = d == 0 ? i : d == 1 ? j : k;
      const double G = g.face_area(d, i, j, k) * b(i, j, k) / g.h[d];
      const bool boundary = !periodic && (f == 0 || f == n);
      const bool dirichlet = f == 0 ? dir_lo : dir_hi;
      c(i, j, k) = boundary ? (dirichlet ? 2.0 * G : 0.0) : G;
    });
  }
  const poisson::Coefficients K{L.c("Va"), L.c("cx"), L.c("cy"), g.dim == 3 ? L.c("cz") : ConstView{}, g.dim};
  const View diag = L.v("diag"), dinv = L.v("dinv"), mm = L.v("mask");
  parallel_for("mg_diag", interior(g), [=](int i, int j, int k) {
    double dg = poisson::diagonal(K, i, j, k);
    if (mm(i, j, k) == 0.0 || dg <= 0.0) {  // solid, or a cell with no coupling at all
      mm(i, j, k) = 0.0;
      dg = 1.0;
    }
    diag(i, j, k) = dg;
    dinv(i, j, k) = 1.0 / dg;
  });
}

// Boundary data onto every level (area-weighted means of the fine faces), and the right-hand
// side terms they make; full multigrid solves each level's own problem with them.
void Multigrid::coarsen_boundary_data() {
  levels_[0]->data = face_data_;
  for (int l = 0; l < levels(); ++l) {
    if (l > 0) {
      const Grid& fg = levels_[std::size_t(l - 1)]->grid;
      const Grid& cg = levels_[std::size_t(l)]->grid;
      for (int f = 0; f < 2 * cg.dim; ++f) {
        const int d = f / 2;
        const auto t = transverse(d);
        auto& out = levels_[std::size_t(l)]->data[std::size_t(f)];
        const auto& in = levels_[std::size_t(l - 1)]->data[std::size_t(f)];
        const int fi = (f % 2) ? fg.n[d] : 0;
        for (int c2 = 0; c2 < cg.n[t[1]]; ++c2)
          for (int c1 = 0; c1 < cg.n[t[0]]; ++c1) {
            double sum = 0, area = 0;
            const int k2max = t[1] < cg.dim ? 2 : 1;
            for (int b2 = 0; b2 < k2max; ++b2)
              for (int b1 = 0; b1 < 2; ++b1) {
                std::array<int, 3> idx{0, 0, 0};
                idx[d] = fi;
                idx[t[0]] = 2 * c1 + b1;
                idx[t[1]] = t[1] < cg.dim ? 2 * c2 + b2 : 0;
                const double A = fg.face_area(d, idx[0], idx[1], idx[2]);
                sum += A * in[std::size_t(idx[t[0]] + fg.n[t[0]] * idx[t[1]])];
                area += A;
              }
            out[std::size_t(c1 + cg.n[t[0]] * c2)] =
                area > 0 ? sum / area : in[std::size_t(2 * c1 + fg.n[t[0]] * (t[1] < cg.dim ? 2 * c2 : 0))];
          }
      }
    }
    boundary_terms(l);
  }

}

void Multigrid::set_boundary_data(int face, const std::function<double(double, double, double)>& gfun) {
  const int d = face / 2;
  if (d >= grid_.dim || bc_.face[std::size_t(face)] == PoissonBcType::periodic)
    throw std::invalid_argument("multigrid: boundary data on a face that has none");
  const auto t = transverse(d);
  auto& data = face_data_[std::size_t(face)];
  for (int c2 = 0; c2 < grid_.n[t[1]]; ++c2)
    for (int c1 = 0; c1 < grid_.n[t[0]]; ++c1) {
      double x[3] = {0, 0, 0};
      x[d] = face % 2 ? grid_.hi[d] : grid_.lo[d];
      x[t[0]] = grid_.centre(t[0], c1);
      x[t[1]] = t[1] < grid_.dim ? grid_.centre(t[1], c2) : 0.0;
      data[std::size_t(c1 + grid_.n[t[0]] * c2)] = gfun(x[0], x[1], x[2]);
    }
  if (has_coefficients_) coarsen_boundary_data();
}

// Right-hand side contribution of the boundary data: C_f g (Dirichlet) or A_f b_f q (Neumann).
void Multigrid::boundary_terms(int l) {
  Level& L = *levels_[std::size_t(l)];
  const Grid& g = L.grid;
  const View bt = L.v("bterm");
  const ConstView m = L.c("mask");
  parallel_for("mg_bterm_zero", interior(g), [=](int i, int j, int k) { bt(i, j, k) = 0.0; });
  for (int f = 0; f < 2 * g.dim; ++f) {
    const PoissonBcType type = bc_.face[std::size_t(f)];
    if (type == PoissonBcType::periodic) continue;
    const int d = f / 2;
    const auto t = transverse(d);
    const ConstView c = L.c(d == 0 ? "cx" : d == 1 ? "cy" : "cz");
    const ConstView b = L.c(d == 0 ? "bx" : d == 1 ? "by" : "bz");
    const auto& data = L.data[std::size_t(f)];
    for (int c2 = 0; c2 < g.n[t[1]]; ++c2)
      for (int c1 = 0; c1 < g.n[t[0]]; ++c1) {
        int face_idx[3], cell[3];
        face_idx[d] = f % 2 ? g.n[d] : 0;
        cell[d] = f % 2 ? g.n[d] - 1 : 0;
        face_idx[t[0]] = cell[t[0]] = c1;
        face_idx[t[1]] = cell[t[1]] = t[1] < g.dim ? c2 : 0;
        const double value = data[std::size_t(c1 + g.n[t[0]] * c2)];
        const double contribution =
            type == PoissonBcType::dirichlet
                ? c(face_idx[0], face_idx[1], face_idx[2]) * value
                : g.face_area(d, face_idx[0], face_idx[1], face_idx[2]) * b(face_idx[0], face_idx[1], face_idx[2]) * value;
        bt(cell[0], cell[1], cell[2]) += m(cell[0], cell[1], cell[2]) * contribution;
      }
  }
}

// ---- cycle pieces ------------------------------------------------------------------------------

void Multigrid::refresh_periodic(int l, const std::string& field) {
  Level& L = *levels_[std::size_t(l)];
  const Grid& g = L.grid;
  const View u = L.s[field].view();
  Box span = interior(g);
  for (int d = 0; d < g.dim; ++d) {
    if (bc_.face[std::size_t(2 * d)] == PoissonBcType::periodic) {
      const int n = g.n[d];
      Box b = span;
      b.lo[d] = 0;
      b.hi[d] = 1;
      parallel_for("mg_periodic", b, [=](int i, int j, int k) {
        int lo[3] = {i, j, k}, src_lo[3] = {i, j, k}, hi[3] = {i, j, k}, src_hi[3] = {i, j, k};
        lo[d] = -1;
        src_lo[d] = n - 1;
        hi[d] = n;
        src_hi[d] = 0;
        u(lo[0], lo[1], lo[2]) = u(src_lo[0], src_lo[1], src_lo[2]);
        u(hi[0], hi[1], hi[2]) = u(src_hi[0], src_hi[1], src_hi[2]);
      });
    }
    span.lo[d] = -1;
    span.hi[d] = g.n[d] + 1;
  }
}

void Multigrid::smooth(int l, int sweeps, bool reverse) {
  Level& L = *levels_[std::size_t(l)];
  const Grid g = L.grid;
  const poisson::Coefficients K{L.c("Va"), L.c("cx"), L.c("cy"), g.dim == 3 ? L.c("cz") : ConstView{}, g.dim};
  const ConstView dinv = L.c("dinv"), r = L.c("rhs");
  const View u = L.v("u");
  if (opt_.smoother == Smoother::rbgs) {
    for (int s = 0; s < sweeps; ++s) rbgs_sweep(l, reverse ? 1 : 0);
    return;
  }
  const double w = opt_.jacobi_weight > 0 ? opt_.jacobi_weight : (g.dim == 3 ? 6.0 / 7.0 : 4.0 / 5.0);
  for (int s = 0; s < sweeps; ++s) {
    refresh_periodic(l, "u");
    const View tmp = L.v("tmp");
    const ConstView uc = u;
    parallel_for("mg_jacobi", interior(g), [=](int i, int j, int k) {
      tmp(i, j, k) = (1.0 - w) * uc(i, j, k) + w * poisson::relaxed(K, dinv, r, uc, i, j, k);
    });
    L.s.swap("u", "tmp");
  }
}

// One red-black Gauss-Seidel sweep (first_colour, then the other) in a single pass over memory.
// Lines are the rows (2-D) or planes (3-D) along the slowest direction. Within a chunk of lines
// the second colour trails the first by one line: the second colour of line p reads the first
// colour of lines p - 1, p, p + 1, all updated, and the first colour of line p + 1 still reads
// the old second colour of line p. The result is exactly that of two full colour passes, with
// half the memory traffic. The first and last line of each chunk get their second colour after
// every chunk has finished its first colour.
void Multigrid::rbgs_sweep(int l, int first_colour) {
  Level& L = *levels_[std::size_t(l)];
  const Grid g = L.grid;
  const poisson::Coefficients K{L.c("Va"), L.c("cx"), L.c("cy"), g.dim == 3 ? L.c("cz") : ConstView{}, g.dim};
  const ConstView dinv = L.c("dinv"), r = L.c("rhs");
  const View u = L.v("u");
  const double omega = fmg_pass_ ? 1.0 : opt_.rbgs_weight > 0 ? opt_.rbgs_weight : (g.dim == 3 ? 1.3 : 1.2);
  const int slow = g.dim - 1, nl = g.n[slow], nx = g.n[0], ny = g.n[1];
  const int c1 = first_colour, c2 = 1 - first_colour;
  // Periodic directions other than the slowest have their ghosts inside a line.
  const bool wrap_x = bc_.face[0] == PoissonBcType::periodic;
  const bool wrap_y = g.dim == 3 && bc_.face[2] == PoissonBcType::periodic;
  auto update = [=](int line, int colour) {
    const int k = g.dim == 3 ? line : 0;
    const int j0 = g.dim == 3 ? 0 : line, j1 = g.dim == 3 ? ny : line + 1;
    for (int j = j0; j < j1; ++j)
      for (int i = (j + k + colour) & 1; i < nx; i += 2)
        u(i, j, k) += omega * (poisson::relaxed(K, dinv, r, u, i, j, k) - u(i, j, k));
  };
  auto wrap = [=](int line) {
    const int k = g.dim == 3 ? line : 0;
    const int j0 = g.dim == 3 ? 0 : line, j1 = g.dim == 3 ? ny : line + 1;
    if (wrap_x)
      for (int j = j0; j < j1; ++j) {
        u(-1, j, k) = u(nx - 1, j, k);
        u(nx, j, k) = u(0, j, k);
      }
    if (wrap_y)
      for (int i = -1; i <= nx; ++i) {
        u(i, -1, k) = u(i, ny - 1, k);
        u(i, ny, k) = u(i, 0, k);
      }
  };
  refresh_periodic(l, "u");
  const bool small = g.cells() < std::size_t(serial_threshold);
  const int chunks = small ? 1 : std::max(1, std::min(nl / 3, 2 * max_threads()));
  auto first_pass = [=](std::ptrdiff_t c) {
    const int a = int((long long)nl * c / chunks), b = int((long long)nl * (c + 1) / chunks);
    for (int p = a; p < b; ++p) {
      update(p, c1);
      wrap(p);
      if (p - 1 > a) update(p - 1, c2);
    }
  };
  auto edge_pass = [=](std::ptrdiff_t c) {
    const int a = int((long long)nl * c / chunks), b = int((long long)nl * (c + 1) / chunks);
    update(a, c2);
    if (b - 1 > a) update(b - 1, c2);
  };
  if (chunks == 1) {
    first_pass(0);
    refresh_periodic(l, "u");
    edge_pass(0);
    return;
  }
  std::for_each(std::execution::par, CountingIterator(0), CountingIterator(chunks), first_pass);
  refresh_periodic(l, "u");
  std::for_each(std::execution::par, CountingIterator(0), CountingIterator(chunks), edge_pass);
}

void Multigrid::residual(int l) {
  Level& L = *levels_[std::size_t(l)];
  const Grid g = L.grid;
  refresh_periodic(l, "u");
  const poisson::Coefficients K{L.c("Va"), L.c("cx"), L.c("cy"), g.dim == 3 ? L.c("cz") : ConstView{}, g.dim};
  const ConstView diag = L.c("diag"), r = L.c("rhs"), u = L.c("u");
  const View res = L.v("res");
  parallel_for("mg_residual", interior(g), [=](int i, int j, int k) {
    res(i, j, k) = r(i, j, k) - poisson::apply(K, diag, u, i, j, k);
  });
}


// Directional interpolation weights of level l's cells towards level l + 1 (see
// kernels/mg_transfer_kernels.hpp), from the link conductances A b / h of level l.
void Multigrid::transfer_weights(int l) {
  Level& L = *levels_[std::size_t(l)];
  const Grid g = L.grid;
  for (int d = 0; d < g.dim; ++d) {
    // The conductances are the full links inside and, on a boundary face, already the half link
    // of a Dirichlet face (2 A b / h) or 0 across a Neumann face: the far conductance there.
    const ConstView c = L.c(d == 0 ? "cx" : d == 1 ? "cy" : "cz");
    const View w = L.v(d == 0 ? "wx" : d == 1 ? "wy" : "wz");
    const bool periodic = bc_.face[std::size_t(2 * d)] == PoissonBcType::periodic;
    const int n = g.n[d], nx = g.n[0], ny = g.n[1];
    const std::ptrdiff_t rows = std::ptrdiff_t(ny) * g.n[2];
    auto wrapf = [=](int f) { return f < 0 ? f + n : f > n ? f - n : f; };
    // Rows of cells along x; for d = 0 the weights vary along the row, otherwise per row.
    parallel_for("mg_weights", rows, [=](std::ptrdiff_t r) {
      const int j = int(r % ny), k = int(r / ny);
      if (d == 0) {
        for (int i = 0; i < nx; ++i) {
          if ((i & 1) == 0)
            w(i, j, k) = (i == 0 && !periodic) ? mg::weight(2.0 * c(1, j, k), c(0, j, k))
                                               : mg::interior_weight(c(i + 1, j, k), c(i, j, k), c(wrapf(i - 1), j, k));
          else
            w(i, j, k) = (i == nx - 1 && !periodic) ? mg::weight(2.0 * c(i, j, k), c(nx, j, k))
                                                    : mg::interior_weight(c(i, j, k), c(i + 1, j, k), c(wrapf(i + 2), j, k));
        }
        return;
      }
      const int x = d == 1 ? j : k;
      int f_near, f1, f2;
      bool edge;
      if ((x & 1) == 0) {
        f_near = x + 1;
        f1 = x;
        f2 = wrapf(x - 1);
        edge = x == 0 && !periodic;
      } else {
        f_near = x;
        f1 = x + 1;
        f2 = wrapf(x + 2);
        edge = x == n - 1 && !periodic;
      }
      auto at = [=](int f, int i) { return d == 1 ? c(i, f, k) : c(i, j, f); };
      for (int i = 0; i < nx; ++i)
        w(i, j, k) = edge ? mg::weight(2.0 * at(f_near, i), at(f1, i)) : mg::interior_weight(at(f_near, i), at(f1, i), at(f2, i));
    });
    refresh_periodic(l, d == 0 ? "wx" : d == 1 ? "wy" : "wz");
  }
}

namespace {
// Coarse ghosts for interpolation: the periodic copies come from refresh_periodic; across a
// Dirichlet face the far node is the face, of value g (0 for corrections).
void set_far_nodes(View e, const Grid& g, const PoissonBc& bc, const std::array<std::vector<double>, 6>* data) {
  // Edges and corners (transverse index -1 or n) take the data of the nearest face cell.
  for (int f = 0; f < 2 * g.dim; ++f) {
    if (bc.face[std::size_t(f)] != PoissonBcType::dirichlet) continue;
    const int d = f / 2;
    const auto t = transverse(d);
    const int n1 = g.n[t[0]], n2 = g.n[t[1]];
    const int lo2 = t[1] < g.dim ? -1 : 0, hi2 = t[1] < g.dim ? n2 : 0;
    for (int c2 = lo2; c2 <= hi2; ++c2)
      for (int c1 = -1; c1 <= n1; ++c1) {
        int gh[3];
        gh[d] = f % 2 ? g.n[d] : -1;
        gh[t[0]] = c1;
        gh[t[1]] = c2;
        const int k1 = std::clamp(c1, 0, n1 - 1), k2 = std::clamp(c2, 0, n2 - 1);
        e(gh[0], gh[1], gh[2]) = data ? (*data)[std::size_t(f)][std::size_t(k1 + n1 * k2)] : 0.0;
      }
  }
}

void zero_physical_ghosts(View e, const Grid& g, const PoissonBc& bc) {
  // Restores the operator's convention: 0 in the ghosts of non-periodic faces.
  Box span = interior(g);
  for (int d = 0; d < g.dim; ++d) {
    span.lo[d] = -1;
    span.hi[d] = g.n[d] + 1;
  }
  for (int d = 0; d < g.dim; ++d) {
    if (bc.face[std::size_t(2 * d)] == PoissonBcType::periodic) continue;
    Box b = span;
    b.lo[d] = 0;
    b.hi[d] = 1;
    const int n = g.n[d];
    parallel_for("mg_zero_ghosts", b, [=](int i, int j, int k) {
      int lo[3] = {i, j, k}, hi[3] = {i, j, k};
      lo[d] = -1;
      hi[d] = n;
      e(lo[0], lo[1], lo[2]) = 0.0;
      e(hi[0], hi[1], hi[2]) = 0.0;
    });
  }
}
}  // namespace

mg::Weights Multigrid::weights(int l) const {
  const Level& L = *levels_[std::size_t(l)];
  return {{L.c("wx"), L.c("wy"), L.grid.dim == 3 ? L.c("wz") : ConstView{}}, L.grid.dim};
}

// Stationary cycles may restrict by plain summation over the children (fastest for smooth
// coefficients); MG-PCG always uses the transpose of the interpolation, which keeps the cycle a
// symmetric preconditioner.
void Multigrid::restrict_residual(int l) {
  Level& F = *levels_[std::size_t(l)];
  Level& C = *levels_[std::size_t(l + 1)];
  const int dim = C.grid.dim;
  const ConstView res = F.c("res"), cm = C.c("mask");
  const View rhs = C.v("rhs"), u = C.v("u");
  if (!opt_.pcg && opt_.stationary_restriction == Restriction::sum) {
    parallel_for("mg_restrict_sum", interior(C.grid), [=](int I, int J, int K) {
      double s = 0;
      for (int c = 0; c < (dim == 3 ? 8 : 4); ++c)
        s += res(2 * I + (c & 1), 2 * J + ((c >> 1) & 1), dim == 3 ? 2 * K + (c >> 2) : 0);
      rhs(I, J, K) = s;
      u(I, J, K) = 0.0;
    });
    return;
  }
  refresh_periodic(l, "res");
  const mg::Weights W = weights(l);
  parallel_for("mg_restrict", interior(C.grid), [=](int I, int J, int K) {
    rhs(I, J, K) = cm(I, J, K) * mg::restrict_transpose(W, res, I, J, K);
    u(I, J, K) = 0.0;
  });
}

void Multigrid::prolong_correct(int l) {
  Level& F = *levels_[std::size_t(l)];
  refresh_periodic(l + 1, "u");  // Dirichlet ghosts are 0: the far node of a correction
  const ConstView e = levels_[std::size_t(l + 1)]->c("u"), fm = F.c("mask");
  const View u = F.v("u");
  const mg::Weights W = weights(l);
  parallel_for("mg_prolong", interior(F.grid), [=](int i, int j, int k) {
    u(i, j, k) += fm(i, j, k) * mg::prolong(W, e, i, j, k);
  });
}

void Multigrid::interpolate_solution(int l) {
  Level& F = *levels_[std::size_t(l)];
  Level& C = *levels_[std::size_t(l + 1)];
  refresh_periodic(l + 1, "u");
  set_far_nodes(C.v("u"), C.grid, bc_, &C.data);
  const ConstView e = C.c("u"), fm = F.c("mask");
  const View u = F.v("u");
  const mg::Weights W = weights(l);
  parallel_for("mg_interpolate", interior(F.grid), [=](int i, int j, int k) {
    u(i, j, k) = fm(i, j, k) * mg::prolong(W, e, i, j, k);
  });
  zero_physical_ghosts(C.v("u"), C.grid, bc_);
}

void Multigrid::solve_coarsest() {
  Level& C = *levels_.back();
  const Grid& g = C.grid;
  const ConstView r = C.c("rhs");
  const View u = C.v("u");
  Direct& D = *direct_;
  bool pinned = false;
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const int id = D.index[std::size_t(i + g.n[0] * (j + std::size_t(g.n[1]) * k))];
        if (id < 0) continue;
        D.rhs[id] = (singular_ && !pinned) ? 0.0 : r(i, j, k);
        pinned = true;
      }
  if (D.use_lu)
    D.sol = D.lu.solve(D.rhs);
  else
    D.sol = D.ldlt.solve(D.rhs);
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const int id = D.index[std::size_t(i + g.n[0] * (j + std::size_t(g.n[1]) * k))];
        u(i, j, k) = id < 0 ? 0.0 : D.sol[id];
      }
}

void Multigrid::cycle(int l, Cycle type) {
  if (l == levels() - 1) {
    solve_coarsest();
    return;
  }
  smooth(l, opt_.pre, false);
  residual(l);
  restrict_residual(l);
  if (type == Cycle::V) {
    cycle(l + 1, Cycle::V);
  } else if (type == Cycle::W) {
    cycle(l + 1, Cycle::W);
    cycle(l + 1, Cycle::W);
  } else {
    cycle(l + 1, Cycle::F);
    cycle(l + 1, Cycle::V);
  }
  prolong_correct(l);
  // Post-smoothing in the pre-smoothing's colour order converges faster (V(2,2): 0.08 against
  // 0.17 per cycle); a preconditioner for CG must be symmetric, so there the order is reversed.
  smooth(l, opt_.post, opt_.pcg);
}

// ---- norms -------------------------------------------------------------------------------------

double Multigrid::norm(int l, const std::string& field) const {
  const Level& L = *levels_[std::size_t(l)];
  const Grid g = L.grid;
  const ConstView x = L.s[field].view(), m = L.c("mask");
  const double s = parallel_reduce("mg_norm", interior(g), 0.0, [](double a, double b) { return a + b; },
                                   [=](int i, int j, int k) {
                                     const double v = x(i, j, k);
                                     return m(i, j, k) * v * v / g.cell_volume(i, j, k);
                                   });
  return std::sqrt(s);
}

double Multigrid::dot(int l, const std::string& a, const std::string& b) const {
  const Level& L = *levels_[std::size_t(l)];
  const ConstView x = L.s[a].view(), y = L.s[b].view();
  return parallel_reduce("mg_dot", interior(L.grid), 0.0, [](double p, double q) { return p + q; },
                         [=](int i, int j, int k) { return x(i, j, k) * y(i, j, k); });
}

double Multigrid::volume_sum(int l, const std::string& field) const {
  const Level& L = *levels_[std::size_t(l)];
  const ConstView x = L.s[field].view(), m = L.c("mask");
  return parallel_reduce("mg_sum", interior(L.grid), 0.0, [](double p, double q) { return p + q; },
                         [=](int i, int j, int k) { return m(i, j, k) * x(i, j, k); });
}

// Shift a cell field (a value per cell, not integrated) to zero volume-weighted mean.
void Multigrid::fix_constant(int l, const std::string& field) {
  Level& L = *levels_[std::size_t(l)];
  const Grid g = L.grid;
  const ConstView m = L.c("mask");
  const View x = L.s[field].view();
  struct Acc { double xv, v; };
  const Acc acc = parallel_reduce(
      "mg_mean", interior(g), Acc{0, 0}, [](Acc a, Acc b) { return Acc{a.xv + b.xv, a.v + b.v}; },
      [=](int i, int j, int k) {
        const double V = m(i, j, k) * g.cell_volume(i, j, k);
        return Acc{V * x(i, j, k), V};
      });
  const double mean = acc.v > 0 ? acc.xv / acc.v : 0.0;
  parallel_for("mg_shift", interior(g), [=](int i, int j, int k) { x(i, j, k) = m(i, j, k) * (x(i, j, k) - mean); });
}

void Multigrid::fine_rhs(ConstView f) {
  Level& L = *levels_[0];
  const Grid g = L.grid;
  const ConstView m = L.c("mask"), bt = L.c("bterm");
  const View rhs = L.v("rhs");
  const bool keep = opt_.fmg;
  const View src = keep ? L.v("src") : View{};
  parallel_for("mg_fine_rhs", interior(g), [=](int i, int j, int k) {
    const double s = m(i, j, k) * g.cell_volume(i, j, k) * f(i, j, k);
    if (keep) src(i, j, k) = s;
    rhs(i, j, k) = s + bt(i, j, k);
  });
}

// ---- solve -------------------------------------------------------------------------------------

SolveStats Multigrid::solve(View uout, ConstView f) {
  if (!has_coefficients_) throw std::logic_error("multigrid: set_coefficients before solve");
  SolveStats st;
  st.history.reserve(std::size_t(std::max(0, opt_.max_iterations)) + 1);
  Level& L = *levels_[0];
  const Grid g = L.grid;
  const ConstView m = L.c("mask");
  fine_rhs(f);

  if (singular_) {
    // Compatibility: sum of the integrated right-hand side must vanish.
    const double total = volume_sum(0, "rhs");
    double vol = 0;
    for (int k = 0; k < g.n[2]; ++k)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i) vol += m(i, j, k) * g.cell_volume(i, j, k);
    const double per_volume = total / vol;
    const double bn = norm(0, "rhs");
    st.incompatibility = bn > 0 ? std::fabs(per_volume) * std::sqrt(vol) / bn : 0.0;
    if (!opt_.project_incompatible && st.incompatibility > 1e-10) {
      st.message = "singular problem with an incompatible right-hand side (relative size " +
                   std::to_string(st.incompatibility) + "); not solved";
      return st;
    }
    const View rhs = L.v("rhs");
    parallel_for("mg_project", interior(g), [=](int i, int j, int k) {
      rhs(i, j, k) -= m(i, j, k) * per_volume * g.cell_volume(i, j, k);
    });
  }

  const double bnorm = norm(0, "rhs");
  const View u = L.v("u");
  const ConstView uin = uout;
  parallel_for("mg_copy_in", interior(g), [=](int i, int j, int k) { u(i, j, k) = m(i, j, k) * uin(i, j, k); });
  auto finish = [&]() {
    if (singular_) fix_constant(0, "u");
    const ConstView uc = L.c("u");
    parallel_for("mg_copy_out", interior(g), [=](int i, int j, int k) { uout(i, j, k) = uc(i, j, k); });
  };
  if (bnorm == 0.0) {
    parallel_for("mg_zero", interior(g), [=](int i, int j, int k) { u(i, j, k) = 0.0; });  // no cycle ran
    st.converged = true;
    st.message = "zero right-hand side";
    finish();
    return st;
  }

  if (opt_.fmg) {
    // Right-hand sides of every level: restricted sources plus each level's own boundary terms.
    for (int l = 0; l + 1 < levels(); ++l) {
      Level& F = *levels_[std::size_t(l)];
      Level& C = *levels_[std::size_t(l + 1)];
      const int dim = C.grid.dim;
      const ConstView fs = F.c("src"), cbt = C.c("bterm");
      const View cs = C.v("src"), crhs = C.v("rhs");
      parallel_for("mg_fmg_restrict", interior(C.grid), [=](int I, int J, int K) {
        double s = 0;
        for (int c = 0; c < (dim == 3 ? 8 : 4); ++c)
          s += fs(2 * I + (c & 1), 2 * J + ((c >> 1) & 1), dim == 3 ? 2 * K + (c >> 2) : 0);
        cs(I, J, K) = s;
        crhs(I, J, K) = s + cbt(I, J, K);
      });
      if (singular_) {
        // keep every level's problem compatible
        const double total = volume_sum(l + 1, "rhs");
        double vol = 0;
        const Grid& cg = C.grid;
        const ConstView cm = C.c("mask");
        for (int k = 0; k < cg.n[2]; ++k)
          for (int j = 0; j < cg.n[1]; ++j)
            for (int i = 0; i < cg.n[0]; ++i) vol += cm(i, j, k) * cg.cell_volume(i, j, k);
        const double pv = total / vol;
        const Grid cgc = cg;
        parallel_for("mg_fmg_project", interior(cg), [=](int i, int j, int k) {
          crhs(i, j, k) -= cm(i, j, k) * pv * cgc.cell_volume(i, j, k);
        });
      }
    }
    // Plain Gauss-Seidel in the full-multigrid pass: over-relaxation speeds up the cycles that
    // follow but leaves the pass itself at 1.8x instead of 1.3x the discretisation error.
    fmg_pass_ = true;
    solve_coarsest();
    for (int l = levels() - 2; l >= 0; --l) {
      interpolate_solution(l);
      cycle(l, Cycle::V);
    }
    fmg_pass_ = false;
  }

  residual(0);
  st.relres_initial = norm(0, "res") / bnorm;
  st.relres = st.relres_initial;
  const auto diverged = [&](double r) { return !std::isfinite(r) || r > 1e8 * std::max(1.0, st.relres_initial); };

  if (!opt_.pcg) {
    while (st.relres > opt_.tol && st.iterations < opt_.max_iterations) {
      cycle(0, opt_.cycle);
      if (singular_) fix_constant(0, "u");
      residual(0);
      st.relres = norm(0, "res") / bnorm;
      st.history.push_back(st.relres);
      ++st.iterations;
      if (diverged(st.relres)) break;
    }
  } else {
    // x = u, r = res; z = M r by one cycle from zero; p = z.
    const poisson::Coefficients K{L.c("Va"), L.c("cx"), L.c("cy"), g.dim == 3 ? L.c("cz") : ConstView{}, g.dim};
    const ConstView diag = L.c("diag");
    const View x = L.v("x"), pr = L.v("pr"), pz = L.v("pz"), pp = L.v("pp"), pq = L.v("pq"), rhs = L.v("rhs");
    const ConstView res = L.c("res");
    const ConstView ucur = L.c("u");
    parallel_for("pcg_init", interior(g), [=](int i, int j, int k) {
      x(i, j, k) = ucur(i, j, k);
      pr(i, j, k) = res(i, j, k);
    });
    auto precondition = [&]() {
      // z = M r: one cycle on A z = r from z = 0; the level's rhs is borrowed. The Jacobi
      // smoother swaps u's storage, so its view is taken afresh on each side of the cycle.
      const View u0 = L.v("u");
      parallel_for("pcg_prec_in", interior(g), [=](int i, int j, int k) {
        rhs(i, j, k) = pr(i, j, k);
        u0(i, j, k) = 0.0;
      });
      cycle(0, opt_.cycle);
      const ConstView u1 = L.c("u");
      parallel_for("pcg_prec_out", interior(g), [=](int i, int j, int k) { pz(i, j, k) = u1(i, j, k); });
    };
    auto project = [&](const char* field) {
      if (!singular_) return;
      const double total = volume_sum(0, field);
      double vol = 0;
      for (int k = 0; k < g.n[2]; ++k)
        for (int j = 0; j < g.n[1]; ++j)
          for (int i = 0; i < g.n[0]; ++i) vol += m(i, j, k) * g.cell_volume(i, j, k);
      const double pv = total / vol;
      const View v = L.v(field);
      parallel_for("pcg_project", interior(g), [=](int i, int j, int k) { v(i, j, k) -= m(i, j, k) * pv * g.cell_volume(i, j, k); });
    };
    // The recursively updated residual drifts from the true one by round-off (visible at
    // 2048^2 and at 1e6 contrasts): when it meets the tolerance, the true residual is checked
    // and CG restarted from it, at most twice.
    bool breakdown = false;
    for (int restart = 0;; ++restart) {
      precondition();
      parallel_for("pcg_p0", interior(g), [=](int i, int j, int k) { pp(i, j, k) = pz(i, j, k); });
      double rz = dot(0, "pr", "pz");
      while (st.relres > opt_.tol && st.iterations < opt_.max_iterations) {
        refresh_periodic(0, "pp");
        const ConstView ppc = pp;
        parallel_for("pcg_apply", interior(g), [=](int i, int j, int k) { pq(i, j, k) = poisson::apply(K, diag, ppc, i, j, k); });
        const double pAp = dot(0, "pp", "pq");
        if (!(pAp > 0)) {
          st.message = "MG-PCG breakdown: p.Ap = " + std::to_string(pAp);
          breakdown = true;
          break;
        }
        const double alpha = rz / pAp;
        parallel_for("pcg_update", interior(g), [=](int i, int j, int k) {
          x(i, j, k) += alpha * pp(i, j, k);
          pr(i, j, k) -= alpha * pq(i, j, k);
        });
        project("pr");
        st.relres = norm(0, "pr") / bnorm;
        st.history.push_back(st.relres);
        ++st.iterations;
        if (st.relres <= opt_.tol || diverged(st.relres)) break;
        precondition();
        const double rz_new = dot(0, "pr", "pz");
        const double beta = rz_new / rz;
        rz = rz_new;
        parallel_for("pcg_direction", interior(g), [=](int i, int j, int k) { pp(i, j, k) = pz(i, j, k) + beta * pp(i, j, k); });
      }

      // Back to the true problem: u = x, rhs restored, true residual.
      fine_rhs(f);
      if (singular_) project("rhs");
      const View uf = L.v("u");
      parallel_for("pcg_out", interior(g), [=](int i, int j, int k) { uf(i, j, k) = x(i, j, k); });
      residual(0);
      st.relres = norm(0, "res") / bnorm;
      if (st.relres <= opt_.tol || breakdown || restart == 2 || st.iterations >= opt_.max_iterations ||
          diverged(st.relres))
        break;
      parallel_for("pcg_restart", interior(g), [=](int i, int j, int k) { pr(i, j, k) = res(i, j, k); });
    }
  }

  st.converged = st.relres <= opt_.tol;
  if (st.message.empty()) {
    if (st.converged)
      st.message = "converged";
    else if (diverged(st.relres))
      st.message = "diverged: relative residual " + std::to_string(st.relres);
    else
      st.message = "not converged: relative residual " + std::to_string(st.relres) + " after " +
                   std::to_string(st.iterations) + " iterations (tolerance " + std::to_string(opt_.tol) + ")";
  }
  finish();
  return st;
}

void Multigrid::precondition(ConstView r, View z) {
  Level& L = *levels_[0];
  const View rhs = L.v("rhs"), u0 = L.v("u");
  const ConstView m = L.c("mask");
  parallel_for("mg_prec_in", interior(L.grid), [=](int i, int j, int k) {
    rhs(i, j, k) = m(i, j, k) * r(i, j, k);
    u0(i, j, k) = 0.0;
  });
  cycle(0, opt_.cycle);
  const ConstView u1 = L.c("u");
  parallel_for("mg_prec_out", interior(L.grid), [=](int i, int j, int k) { z(i, j, k) = u1(i, j, k); });
}

// ---- peers' view of the system -----------------------------------------------------------------

void Multigrid::assemble(std::vector<int>& rows, std::vector<int>& cols, std::vector<double>& vals) const {
  const Level& L = *levels_[0];
  const Grid& g = L.grid;
  const poisson::Coefficients K{L.c("Va"), L.c("cx"), L.c("cy"), g.dim == 3 ? L.c("cz") : ConstView{}, g.dim};
  const ConstView diag = L.c("diag");
  rows.clear();
  cols.clear();
  vals.clear();
  auto lin = [&](int i, int j, int k) {
    if (i < 0) i += g.n[0];
    if (i >= g.n[0]) i -= g.n[0];
    if (j < 0) j += g.n[1];
    if (j >= g.n[1]) j -= g.n[1];
    if (k < 0) k += g.n[2];
    if (k >= g.n[2]) k -= g.n[2];
    return i + g.n[0] * (j + g.n[1] * k);
  };
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const int row = lin(i, j, k);
        rows.push_back(row);
        cols.push_back(row);
        vals.push_back(diag(i, j, k));
        auto off = [&](double c, int ii, int jj, int kk) {
          if (c == 0.0) return;
          const int col = lin(ii, jj, kk);
          rows.push_back(row);
          cols.push_back(col);
          vals.push_back(-c);
        };
        const bool bx_lo = i > 0 || bc_.face[0] == PoissonBcType::periodic;
        const bool bx_hi = i + 1 < g.n[0] || bc_.face[1] == PoissonBcType::periodic;
        const bool by_lo = j > 0 || bc_.face[2] == PoissonBcType::periodic;
        const bool by_hi = j + 1 < g.n[1] || bc_.face[3] == PoissonBcType::periodic;
        if (bx_lo) off(K.cx(i, j, k), i - 1, j, k);
        if (bx_hi) off(K.cx(i + 1, j, k), i + 1, j, k);
        if (by_lo) off(K.cy(i, j, k), i, j - 1, k);
        if (by_hi) off(K.cy(i, j + 1, k), i, j + 1, k);
        if (g.dim == 3) {
          if (k > 0 || bc_.face[4] == PoissonBcType::periodic) off(K.cz(i, j, k), i, j, k - 1);
          if (k + 1 < g.n[2] || bc_.face[5] == PoissonBcType::periodic) off(K.cz(i, j, k + 1), i, j, k + 1);
        }
      }
}

void Multigrid::assemble_rhs(ConstView f, std::vector<double>& b) const {
  const Level& L = *levels_[0];
  const Grid& g = L.grid;
  const ConstView m = L.c("mask"), bt = L.c("bterm");
  b.assign(g.cells(), 0.0);
  std::size_t idx = 0;
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i)
        b[idx++] = m(i, j, k) * g.cell_volume(i, j, k) * f(i, j, k) + bt(i, j, k);
}

void Multigrid::stencil_row(int i, int j, int k, double out[7]) const {
  const Level& L = *levels_[0];
  const Grid& g = L.grid;
  const ConstView diag = L.c("diag"), cx = L.c("cx"), cy = L.c("cy");
  const int c[3] = {i, j, k};
  out[0] = diag(i, j, k);
  for (int d = 0; d < 3; ++d) {
    out[1 + 2 * d] = out[2 + 2 * d] = 0.0;
    if (d >= g.dim) continue;
    const ConstView cd = d == 0 ? cx : d == 1 ? cy : L.c("cz");
    const bool periodic = bc_.face[std::size_t(2 * d)] == PoissonBcType::periodic;
    int hi[3] = {i, j, k};
    hi[d] += 1;
    if (c[d] > 0 || periodic) out[1 + 2 * d] = -cd(i, j, k);
    if (c[d] + 1 < g.n[d] || periodic) out[2 + 2 * d] = -cd(hi[0], hi[1], hi[2]);
  }
}

double Multigrid::fine_bytes_per_cycle() const {
  // Per fine cell, in doubles: a (fused) red-black sweep streams u (read + write), rhs, dinv and
  // the dim face-conductance arrays once; the residual reads u, rhs, diag, conductances and
  // writes res; restriction reads res; prolongation reads and writes u.
  const int dim = grid_.dim;
  const double sweep = opt_.smoother == Smoother::rbgs ? (2 + 2 + dim) : (2 + 2 + dim + 1);
  const double per_cell = (opt_.pre + opt_.post) * sweep + (4 + dim) + 1 + 2;
  return per_cell * 8.0 * double(grid_.cells());
}

}  // namespace slurry
