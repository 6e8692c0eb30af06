// Multigrid set-up: levels, coefficients on every level, transfer weights, boundary data, the
// coarsest level's factorisation, and the assembled system for peers.
#include "solvers/multigrid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/profile.hpp"
#include "kernels/mg_transfer_kernels.hpp"
#include "kernels/poisson_kernels.hpp"
#include "solvers/multigrid_levels.hpp"

namespace slurry {

using mg_detail::interior;
using mg_detail::transverse;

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
  const profile::Scope scope("mg: set coefficients");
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
    const Box faces = face_box(g.n, d);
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

  factorise_coarsest();
  has_coefficients_ = true;
}

// The coarsest level's matrix, factorised directly (solvers/sparse_ldlt.hpp). Its pattern (the
// unmasked cells and their neighbours, a singular problem's pinned first unknown) is analysed
// when the mask changes; new coefficients only refill the values and refactorise, without
// allocating. Entries are emitted in one fixed order, so the k-th emitted value always lands in
// the same slot (neighbours are structural: emitted even where their coefficient is 0).
void Multigrid::factorise_coarsest() {
  const profile::Scope scope("mg: coarsest factorisation");
  Level& C = *levels_.back();
  const Grid& cg = C.grid;
  const ConstView cm = C.c("mask");
  if (!direct_) direct_ = std::make_unique<Direct>();
  Direct& D = *direct_;
  bool same_pattern = D.ldlt.analysed() && D.mask.size() == cg.cells() && (D.pinned >= 0) == singular_;
  std::size_t c = 0;
  for (int k = 0; k < cg.n[2]; ++k)
    for (int j = 0; j < cg.n[1]; ++j)
      for (int i = 0; i < cg.n[0]; ++i, ++c)
        if (same_pattern && D.mask[c] != (cm(i, j, k) > 0)) same_pattern = false;

  const poisson::Coefficients K{C.c("Va"), C.c("cx"), C.c("cy"), cg.dim == 3 ? C.c("cz") : ConstView{}, cg.dim};
  const ConstView diag = C.c("diag");
  const bool px = bc_.face[0] == PoissonBcType::periodic, py = bc_.face[2] == PoissonBcType::periodic,
             pz = bc_.face[4] == PoissonBcType::periodic;
  auto id = [&](int i, int j, int k) {
    for (int d = 0; d < cg.dim; ++d) {
      int* q = d == 0 ? &i : d == 1 ? &j : &k;
      if (*q < 0) *q += cg.n[d];
      if (*q >= cg.n[d]) *q -= cg.n[d];
    }
    return D.index[std::size_t(i + cg.n[0] * (j + std::size_t(cg.n[1]) * k))];
  };
  // Visits every entry (column = the cell's unknown, row = its own or a neighbour's) in one order.
  auto emit_all = [&](auto&& emit) {
    bool first = true;
    for (int k = 0; k < cg.n[2]; ++k)
      for (int j = 0; j < cg.n[1]; ++j)
        for (int i = 0; i < cg.n[0]; ++i) {
          const int col = id(i, j, k);
          if (col < 0) continue;
          if (singular_ && first) {  // pinned to 0: identity row and column
            first = false;
            emit(col, col, 1.0);
            continue;
          }
          emit(col, col, diag(i, j, k));
          auto off = [&](double cf, int ii, int jj, int kk, bool inside) {
            if (!inside) return;
            const int row = id(ii, jj, kk);
            if (row >= 0 && row != D.pinned) emit(col, row, -cf);
          };
          off(K.cx(i, j, k), i - 1, j, k, i > 0 || px);
          off(K.cx(i + 1, j, k), i + 1, j, k, i + 1 < cg.n[0] || px);
          off(K.cy(i, j, k), i, j - 1, k, j > 0 || py);
          off(K.cy(i, j + 1, k), i, j + 1, k, j + 1 < cg.n[1] || py);
          if (cg.dim == 3) {
            off(K.cz(i, j, k), i, j, k - 1, k > 0 || pz);
            off(K.cz(i, j, k + 1), i, j, k + 1, k + 1 < cg.n[2] || pz);
          }
        }
  };

  if (!same_pattern) {
    D.index.assign(cg.cells(), -1);
    D.mask.assign(cg.cells(), 0);
    int unknowns = 0;
    c = 0;
    for (int k = 0; k < cg.n[2]; ++k)
      for (int j = 0; j < cg.n[1]; ++j)
        for (int i = 0; i < cg.n[0]; ++i, ++c)
          if (cm(i, j, k) > 0) {
            D.mask[c] = 1;
            D.index[c] = unknowns++;
          }
    D.pinned = singular_ && unknowns > 0 ? 0 : -1;  // the first unknown in cell order
    // Column lists with duplicates merged (periodic directions of two cells meet twice).
    std::vector<std::vector<int>> rows(std::size_t(unknowns) + 0);
    std::vector<std::pair<int, int>> entries;
    emit_all([&](int col, int row, double) { entries.push_back({col, row}); });
    for (const auto& [col, row] : entries) {
      auto& r = rows[std::size_t(col)];
      if (std::find(r.begin(), r.end(), row) == r.end()) r.push_back(row);
    }
    std::vector<int> start(std::size_t(unknowns) + 1, 0), index;
    for (int col = 0; col < unknowns; ++col) {
      start[std::size_t(col) + 1] = start[std::size_t(col)] + int(rows[std::size_t(col)].size());
      index.insert(index.end(), rows[std::size_t(col)].begin(), rows[std::size_t(col)].end());
    }
    D.dest.clear();
    for (const auto& [col, row] : entries) {
      const auto& r = rows[std::size_t(col)];
      D.dest.push_back(start[std::size_t(col)] + int(std::find(r.begin(), r.end(), row) - r.begin()));
    }
    D.values.assign(index.size(), 0.0);
    D.rhs.assign(std::size_t(unknowns), 0.0);
    D.ldlt.analyse(unknowns, start, index);
  }
  std::fill(D.values.begin(), D.values.end(), 0.0);
  std::size_t e = 0;
  double* values = D.values.data();
  const int* dest = D.dest.data();
  emit_all([&](int, int, double v) { values[dest[e++]] += v; });
  if (!D.ldlt.factorise(values)) throw std::runtime_error("multigrid: the coarsest level's matrix is not positive definite");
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
      const Box faces = face_box(cg.n, d);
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
    const Box faces = face_box(cg.n, d);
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
    const Box faces = face_box(g.n, d);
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
  // The fluid volume, once per level: the singular problem's projections divide by it.
  const ConstView mf = mm;
  L.active_volume = parallel_reduce("mg_active_volume", interior(g), 0.0, [](double a, double b) { return a + b; },
                                    [=](int i, int j, int k) { return mf(i, j, k) * g.cell_volume(i, j, k); });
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
