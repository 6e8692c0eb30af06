#include "solvers/face_projection.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/parallel.hpp"
#include "kernels/divergence.hpp"

namespace slurry {


PoissonBc pressure_bc(const BoundarySet& velocity_bc, int dim) {
  PoissonBc p;
  for (int f = 0; f < 6; ++f) {
    const BcType t = velocity_bc.face[std::size_t(f)].type;
    p.face[std::size_t(f)] = f / 2 >= dim          ? PoissonBcType::periodic
                             : t == BcType::periodic ? PoissonBcType::periodic
                             : t == BcType::outflow  ? PoissonBcType::dirichlet
                                                     : PoissonBcType::neumann;
  }
  return p;
}

FaceProjection::FaceProjection(const Grid& grid, const BoundarySet& velocity_bc, MultigridOptions options)
    : grid_(Grid::make(grid.geometry, grid.n, grid.lo, grid.hi, 1)), pbc_(pressure_bc(velocity_bc, grid.dim)),
      mg_(std::make_unique<Multigrid>(grid_, pbc_, options)), work_(grid_) {
  for (const char* n : {"zero", "rhs", "mask", "bx", "by"}) work_.add(n, "");
  if (grid_.dim == 3) work_.add("bz", "");
}

void FaceProjection::set_coefficient(ConstView beta_x, ConstView beta_y, ConstView beta_z, ConstView mask) {
  const Grid g = grid_;
  const View m = work_["mask"].view();
  const bool has_mask = mask.p != nullptr;
  parallel_for("proj_mask", cell_box(g.n), [=](int i, int j, int k) { m(i, j, k) = has_mask ? (mask(i, j, k) > 0.5 ? 1.0 : 0.0) : 1.0; });
  for (int d = 0; d < g.dim; ++d) {
    const ConstView in = d == 0 ? beta_x : d == 1 ? beta_y : beta_z;
    const View out = work_[d == 0 ? "bx" : d == 1 ? "by" : "bz"].view();
    const Box faces = face_box(g.n, d);
    // On a periodic direction face n is face 0: both take face 0's value, as the solver does.
    const bool periodic = pbc_.face[std::size_t(2 * d)] == PoissonBcType::periodic;
    const int n = g.n[d];
    const unsigned char* shut_lo = closed_[std::size_t(2 * d)].empty() ? nullptr : closed_[std::size_t(2 * d)].data();
    const unsigned char* shut_hi = closed_[std::size_t(2 * d + 1)].empty() ? nullptr : closed_[std::size_t(2 * d + 1)].data();
    parallel_for("proj_beta", faces, [=](int i, int j, int k) {
      int src[3] = {i, j, k};
      const int f = src[d];
      if (periodic && f == n) src[d] = 0;
      const unsigned char* shut = f == 0 ? shut_lo : f == n ? shut_hi : nullptr;
      out(i, j, k) = shut && shut[g.across(d, i, j, k)] ? 0.0 : in(src[0], src[1], src[2]);
    });
  }
  mg_->set_coefficients(work_["zero"].view(), work_["bx"].view(), work_["by"].view(),
                        g.dim == 3 ? work_["bz"].cview() : ConstView{}, mask);
}

// Per-face data on boundary face `face` must sit on an outflow (Dirichlet) face, one entry per face
// of it; `what` and `size_error` name it in the errors.
void FaceProjection::check_outflow_layer(int face, std::size_t size, const char* what, const char* size_error) const {
  if (pbc_.face[std::size_t(face)] != PoissonBcType::dirichlet)
    throw std::invalid_argument(std::string(what) + " on " + face_name(face) + ", which is not an outflow face");
  if (size != grid_.cells() / std::size_t(grid_.n[face_dir(face)])) throw std::invalid_argument(size_error);
}

void FaceProjection::set_boundary_potential(int face, std::vector<double> values) {
  if (values.empty()) { boundary_phi_[std::size_t(face)].clear(); return; }
  check_outflow_layer(face, values.size(), "a boundary potential", "set_boundary_potential: one value per face");
  boundary_phi_[std::size_t(face)] = std::move(values);
}

void FaceProjection::set_closed_faces(int face, std::vector<unsigned char> closed) {
  if (closed.empty()) { closed_[std::size_t(face)].clear(); return; }
  check_outflow_layer(face, closed.size(), "closed faces", "set_closed_faces: one flag per face");
  closed_[std::size_t(face)] = std::move(closed);
}

SolveStats FaceProjection::project(View ux, View uy, View uz, View phi, ConstView source, double source_scale,
                                   double boundary_scale) {
  const Grid g = grid_;
  // phi = phi_b on a Dirichlet face: U -= beta 2 (phi_b - phi_c) / h on a high face is the
  // correction with phi_b = 0 after U -= beta 2 phi_b / h (+ on a low face), so the boundary
  // value shifts the faces first and the rest is the homogeneous problem.
  for (int f = 0; f < 2 * g.dim && boundary_scale != 0.0; ++f) {
    if (boundary_phi_[std::size_t(f)].empty()) continue;
    const int d = face_dir(f);
    const bool high = face_is_high(f);
    const double* pb = boundary_phi_[std::size_t(f)].data();
    const double sc = (high ? -2.0 : 2.0) * boundary_scale / g.h[d];
    const ConstView beta = work_[d == 0 ? "bx" : d == 1 ? "by" : "bz"].view(), m = work_["mask"].view();
    const View u = d == 0 ? ux : d == 1 ? uy : uz;
    Box faces = face_box(g.n, d);
    faces.lo[d] = high ? g.n[d] : 0;
    faces.hi[d] = faces.lo[d] + 1;
    parallel_for("proj_boundary_potential", faces, [=](int i, int j, int k) {
      int cell[3] = {i, j, k};
      if (high) cell[d] -= 1;
      u(i, j, k) += m(cell[0], cell[1], cell[2]) * beta(i, j, k) * sc * pb[g.across(d, i, j, k)];
    });
  }
  // f = S - D / V, so that the multigrid's V f is V S - D: the corrected net outflow is V S.
  const View rhs = work_["rhs"].view();
  const bool has_source = source.p != nullptr;
  parallel_for("proj_divergence", cell_box(g.n), [=](int i, int j, int k) {
    const double s = has_source ? source_scale * source(i, j, k) : 0.0;
    rhs(i, j, k) = s - net_outflow(g, ux, uy, uz, i, j, k) / g.cell_volume(i, j, k);
  });
  SolveStats st = mg_->solve(phi, work_["rhs"].view());
  ++counts_.solves;
  if (!st.converged && !mg_->options().pcg) {
    // Stationary V-cycles are the cheapest solve of a smooth operator but can stall or diverge
    // where the coefficient jumps or a mask cuts the domain; MG-PCG does not. Retry from a zero
    // guess (a diverged cycle leaves garbage in phi) and keep MG-PCG from now on.
    MultigridOptions o = mg_->options();
    o.pcg = true;
    mg_->set_options(o);
    ++counts_.fallbacks;
    parallel_for("proj_zero_guess", cell_box(g.n), [=](int i, int j, int k) { phi(i, j, k) = 0.0; });
    const std::string first = st.message;
    st = mg_->solve(phi, work_["rhs"].view());
    st.message = "V-cycles: " + first + "; then MG-PCG: " + st.message;
  }
  if (!st.converged) ++counts_.unconverged;

  // Correct every face the solver's operator couples: interior and periodic faces, and Dirichlet
  // (outflow) boundary faces where phi = 0 half a cell away. Ghosts of phi: periodic copies.
  for (int d = 0; d < g.dim; ++d) {
    const int n = g.n[d];
    const bool periodic = pbc_.face[std::size_t(2 * d)] == PoissonBcType::periodic;
    const bool dir_lo = pbc_.face[std::size_t(2 * d)] == PoissonBcType::dirichlet;
    const bool dir_hi = pbc_.face[std::size_t(2 * d + 1)] == PoissonBcType::dirichlet;
    const ConstView beta = work_[d == 0 ? "bx" : d == 1 ? "by" : "bz"].view();
    const View u = d == 0 ? ux : d == 1 ? uy : uz;
    const ConstView p = phi, m = work_["mask"].view();
    const Box faces = face_box(g.n, d);
    parallel_for("proj_correct", faces, [=](int i, int j, int k) {
      int lo[3] = {i, j, k}, hi[3] = {i, j, k};
      lo[d] -= 1;
      const int f = hi[d];
      double grad;  // faces touching a solid cell are walls: open = 0
      if (f > 0 && f < n) {
        grad = m(lo[0], lo[1], lo[2]) * m(hi[0], hi[1], hi[2]) * (p(hi[0], hi[1], hi[2]) - p(lo[0], lo[1], lo[2])) / g.h[d];
      } else if (periodic) {
        lo[d] = n - 1;
        hi[d] = 0;
        grad = m(lo[0], lo[1], lo[2]) * m(hi[0], hi[1], hi[2]) * (p(hi[0], hi[1], hi[2]) - p(lo[0], lo[1], lo[2])) / g.h[d];
      } else if (f == 0 && dir_lo) {
        grad = m(hi[0], hi[1], hi[2]) * 2.0 * (p(hi[0], hi[1], hi[2]) - 0.0) / g.h[d];
      } else if (f == n && dir_hi) {
        lo[d] = n - 1;
        grad = m(lo[0], lo[1], lo[2]) * 2.0 * (0.0 - p(lo[0], lo[1], lo[2])) / g.h[d];
      } else {
        return;  // prescribed normal velocity: not corrected
      }
      u(i, j, k) -= beta(i, j, k) * grad;
    });
  }
  return st;
}

double FaceProjection::max_divergence(ConstView ux, ConstView uy, ConstView uz) const {
  const Grid g = grid_;
  return parallel_reduce(
      "proj_max_div", cell_box(g.n), 0.0, [](double a, double b) { return std::max(a, b); },
      [=](int i, int j, int k) { return std::fabs(net_outflow(g, ux, uy, uz, i, j, k)) / g.cell_volume(i, j, k); });
}

}  // namespace slurry
