#include "solvers/residence_time.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <deque>

#include "core/parallel.hpp"
#include "solvers/multigrid.hpp"

namespace slurry {

namespace {

// The flux entering cell (i, j, k) through each of its faces, with the cell across it:
// side 0 the low face (entering when F > 0), side 1 the high one (entering when F < 0).
struct Faces {
  ConstView f[3];
  int dim;
  std::array<int, 3> n;
  double entering(int d, int side, int i, int j, int k) const {
    const double F = side ? f[d](i + (d == 0), j + (d == 1), k + (d == 2)) : f[d](i, j, k);
    return side ? std::max(0.0, -F) : std::max(0.0, F);
  }
  double leaving(int d, int side, int i, int j, int k) const {
    const double F = side ? f[d](i + (d == 0), j + (d == 1), k + (d == 2)) : f[d](i, j, k);
    return side ? std::max(0.0, F) : std::max(0.0, -F);
  }
};

// The least change (in the metric of a Poisson problem with unit coefficient) that makes the
// flux divergence-free in every taking cell: F' = F - C grad psi with (A psi)_i = -div_i, psi = 0
// on the outlets (the boundary faces other than the feed that carry flux), Neumann elsewhere (the
// feed keeps its flux). Cells not connected to an outlet take no part.
void project_divergence_free(const Grid& g, FieldStore& work, std::vector<unsigned char>& part, const std::array<bool, 6>& feed,
                             ResidenceTime& out) {
  const char* names[3] = {"Fx", "Fy", "Fz"};
  auto flux = [&](int d, int i, int j, int k) -> double& { return work[names[d]].view()(i, j, k); };
  PoissonBc bc;
  std::array<bool, 6> outlet{};
  for (int f = 0; f < 6; ++f) bc.face[std::size_t(f)] = f / 2 >= g.dim ? PoissonBcType::periodic : PoissonBcType::neumann;
  // Outlets: the non-feed boundary faces with flux; connectivity from their cells.
  std::deque<std::array<int, 3>> queue;
  std::vector<unsigned char> reached(part.size(), 0);
  for (int d = 0; d < g.dim; ++d)
    for (int side = 0; side < 2; ++side) {
      const int f = 2 * d + side;
      if (feed[std::size_t(f)]) continue;
      Box b = cell_box(g.n);
      b.lo[d] = side ? g.n[d] - 1 : 0;
      b.hi[d] = b.lo[d] + 1;
      for (int k = b.lo[2]; k < b.hi[2]; ++k)
        for (int j = b.lo[1]; j < b.hi[1]; ++j)
          for (int i = b.lo[0]; i < b.hi[0]; ++i) {
            const std::size_t q = g.cell_index(i, j, k);
            if (!part[q] || flux(d, i + (d == 0) * side, j + (d == 1) * side, k + (d == 2) * side) == 0.0) continue;
            outlet[std::size_t(f)] = true;
            if (!reached[q]) queue.push_back({i, j, k});
            reached[q] = 1;
          }
      if (outlet[std::size_t(f)]) bc.face[std::size_t(f)] = PoissonBcType::dirichlet;
    }
  while (!queue.empty()) {
    const auto [i, j, k] = queue.front();
    queue.pop_front();
    for (int d = 0; d < g.dim; ++d)
      for (int s = -1; s <= 1; s += 2) {
        const int ni = i + (d == 0) * s, nj = j + (d == 1) * s, nk = k + (d == 2) * s;
        if (ni < 0 || nj < 0 || nk < 0 || ni >= g.n[0] || nj >= g.n[1] || nk >= g.n[2]) continue;
        const std::size_t q = g.cell_index(ni, nj, nk);
        if (part[q] && !reached[q]) {
          reached[q] = 1;
          queue.push_back({ni, nj, nk});
        }
      }
  }
  long dropped = 0;
  for (std::size_t q = 0; q < part.size(); ++q)
    if (part[q] && !reached[q]) part[q] = 0, ++dropped;
  out.cells_dropped = dropped;
  bool any_outlet = false;
  for (bool o : outlet) any_outlet = any_outlet || o;
  if (!any_outlet) return;
  for (const char* n : {"a", "f", "psi", "mask", "bx", "by", "bz"}) work.add(n, "");
  const View mask = work["mask"].view(), f = work["f"].view(), psi = work["psi"].view();
  for (const char* b : {"bx", "by", "bz"})
    for (double& v : work[b].storage()) v = 1.0;
  // An outlet's face that no flux crossed over the window is a wall for the correction: the wall
  // ring's part of the grid's face, and a one-way outlet's faces that stayed closed (a psi-driven
  // flux through them would be backflow that the window never had).
  const char* bnames[3] = {"bx", "by", "bz"};
  auto shut = [&](int d, int side, int i, int j, int k) {
    return bc.face[std::size_t(2 * d + side)] == PoissonBcType::dirichlet &&
           flux(d, i + (d == 0) * side, j + (d == 1) * side, k + (d == 2) * side) == 0.0;
  };
  for (int d = 0; d < g.dim; ++d)
    for (int side = 0; side < 2; ++side) {
      Box b = cell_box(g.n);
      b.lo[d] = side ? g.n[d] - 1 : 0;
      b.hi[d] = b.lo[d] + 1;
      const View bf = work[bnames[d]].view();
      for (int k = b.lo[2]; k < b.hi[2]; ++k)
        for (int j = b.lo[1]; j < b.hi[1]; ++j)
          for (int i = b.lo[0]; i < b.hi[0]; ++i)
            if (shut(d, side, i, j, k)) bf(i + (d == 0) * side, j + (d == 1) * side, k + (d == 2) * side) = 0.0;
    }
  double before = 0.0, total = 0.0;
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const bool p = part[g.cell_index(i, j, k)];
        mask(i, j, k) = p ? 1.0 : 0.0;
        double div = 0.0;
        for (int d = 0; d < g.dim; ++d) {
          const int id = d == 0 ? i : d == 1 ? j : k;
          div += flux(d, i + (d == 0), j + (d == 1), k + (d == 2)) - flux(d, i, j, k);
          total += std::fabs(flux(d, i, j, k)) + (id == g.n[d] - 1 ? std::fabs(flux(d, i + (d == 0), j + (d == 1), k + (d == 2))) : 0.0);
        }
        f(i, j, k) = p ? -div / g.cell_volume(i, j, k) : 0.0;
        before += p ? std::fabs(div) : 0.0;
      }
  MultigridOptions o;
  o.pcg = true;
  o.tol = 1e-13;
  o.max_iterations = 500;
  Multigrid mg(g, bc, o);
  mg.set_coefficients(work["a"].view(), work["bx"].view(), work["by"].view(), work["bz"].view(), work["mask"].view());
  const SolveStats st = mg.solve(psi, f);
  double change = 0.0;
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        if (!part[g.cell_index(i, j, k)]) continue;
        double row[7];
        mg.stencil_row(i, j, k, row);
        // The conductance of this cell's Dirichlet faces (the diagonal less its neighbours'), shared
        // equally where it has two (a corner; equal there for a square cell).
        double boundary = row[0];
        for (int m = 1; m < 7; ++m) boundary += row[m];
        int n_dirichlet = 0;
        bool open_lo[3] = {false, false, false}, open_hi[3] = {false, false, false};
        for (int d = 0; d < g.dim; ++d) {
          const int id = d == 0 ? i : d == 1 ? j : k;
          open_lo[d] = id == 0 && bc.face[std::size_t(2 * d)] == PoissonBcType::dirichlet && !shut(d, 0, i, j, k);
          open_hi[d] = id == g.n[d] - 1 && bc.face[std::size_t(2 * d + 1)] == PoissonBcType::dirichlet && !shut(d, 1, i, j, k);
          n_dirichlet += open_lo[d] + open_hi[d];
        }
        const double each = n_dirichlet ? boundary / n_dirichlet : 0.0;
        for (int d = 0; d < g.dim; ++d) {
          const int id = d == 0 ? i : d == 1 ? j : k;
          const int ui = i + (d == 0), uj = j + (d == 1), uk = k + (d == 2);
          double dF = 0.0;
          if (id < g.n[d] - 1) {
            dF = -row[2 + 2 * d] * (psi(i, j, k) - psi(ui, uj, uk));  // to the neighbour above (0 if it takes no part)
            flux(d, ui, uj, uk) += dF;
          } else if (open_hi[d]) {
            dF = each * psi(i, j, k);  // out through an outlet at psi = 0
            flux(d, ui, uj, uk) += dF;
          }
          change += std::fabs(dF);
          if (open_lo[d]) {
            flux(d, i, j, k) -= each * psi(i, j, k);
            change += std::fabs(each * psi(i, j, k));
          }
        }
      }
  double after = 0.0;
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        if (!part[g.cell_index(i, j, k)]) continue;
        double div = 0.0;
        for (int d = 0; d < g.dim; ++d) div += flux(d, i + (d == 0), j + (d == 1), k + (d == 2)) - flux(d, i, j, k);
        after += std::fabs(div);
      }
  out.divergence_after = total > 0 ? after / total : 0.0;
  out.projected = true;
  out.divergence_before = total > 0 ? before / total : 0.0;
  out.correction = total > 0 ? change / total : 0.0;
  out.projection_converged = st.converged;
}

}  // namespace

ResidenceTime residence_time(const Grid& g, const ResidenceTimeInput& in) {
  ResidenceTime out;
  const std::size_t N = g.cells();
  std::vector<unsigned char> part(N, 0);
  std::vector<double> c(N, 0.0), cn(N, 0.0);
  const std::array<bool, 6> feed = in.feed;
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const double V = in.volume(i, j, k), Vc = in.cell_volume(i, j, k);
        part[g.cell_index(i, j, k)] = Vc > 0.0 && V > in.min_fraction * Vc;
      }
  // The flux the tracer rides: the given one between taking cells and through their boundary
  // faces (none into a cell that takes no part), made divergence-free when asked.
  FieldStore work(g);
  const char* names[3] = {"Fx", "Fy", "Fz"};
  for (int d = 0; d < g.dim; ++d) {
    work.add(names[d], "m^3/s");
    const View F = work[names[d]].view();
    const ConstView F0 = in.flux[d];
    const unsigned char* pp = part.data();
    const Grid gg = g;
    parallel_for("rtd_flux", face_box(g.n, d), [=](int i, int j, int k) {
      const int f = d == 0 ? i : d == 1 ? j : k;
      const bool lo = f > 0 && pp[gg.cell_index(i - (d == 0), j - (d == 1), k - (d == 2))];
      const bool hi = f < gg.n[d] && pp[gg.cell_index(i, j, k)];
      F(i, j, k) = (f == 0 ? hi : f == gg.n[d] ? lo : lo && hi) ? F0(i, j, k) : 0.0;
    });
  }
  if (in.project) project_divergence_free(g, work, part, feed, out);
  const Faces fc{{work["Fx"].view(), work["Fy"].view(), g.dim == 3 ? work["Fz"].view() : ConstView{}}, g.dim, g.n};
  // Face (d, side) of cell (i, j, k): 0 interior, 1 a feed face, 2 another boundary face.
  const Grid gg = g;
  auto kind = [gg, feed](int d, int side, int i, int j, int k) {
    const int id = d == 0 ? i : d == 1 ? j : k;
    const bool boundary = side ? id == gg.n[d] - 1 : id == 0;
    return !boundary ? 0 : feed[std::size_t(2 * d + side)] ? 1 : 2;
  };
  double V_total = 0.0, q_in = 0.0, rate = 0.0;
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        if (!part[g.cell_index(i, j, k)]) continue;
        V_total += in.volume(i, j, k);
        double enter = 0.0;
        for (int d = 0; d < g.dim; ++d)
          for (int side = 0; side < 2; ++side) {
            const int kd = kind(d, side, i, j, k);
            const double e = fc.entering(d, side, i, j, k);
            enter += e;
            if (kd == 1) q_in += e;
          }
        rate = std::max(rate, enter / in.volume(i, j, k));
      }
  out.q_in = q_in;
  // The volume downstream of the feed along the flux (what a pulse can reach: for a divergence-free
  // flux the mean time is exactly that over Q), and the flux coming back in through the outlets.
  {
    std::vector<unsigned char> seen(N, 0);
    std::deque<std::array<int, 3>> queue;
    double backflow = 0.0;
    for (int k = 0; k < g.n[2]; ++k)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i) {
          const std::size_t q = g.cell_index(i, j, k);
          if (!part[q]) continue;
          for (int d = 0; d < g.dim; ++d)
            for (int side = 0; side < 2; ++side) {
              const int kd = kind(d, side, i, j, k);
              const double e = fc.entering(d, side, i, j, k);
              if (kd == 2) backflow += e;
              if (kd == 1 && e > 0.0 && !seen[q]) {
                seen[q] = 1;
                queue.push_back({i, j, k});
              }
            }
        }
    double reached = 0.0;
    bool outside_reached = false;  // the outlets' mix, which the backflow brings back
    auto back_in = [&]() {
      for (int k = 0; k < g.n[2]; ++k)
        for (int j = 0; j < g.n[1]; ++j)
          for (int i = 0; i < g.n[0]; ++i) {
            const std::size_t q = g.cell_index(i, j, k);
            if (!part[q] || seen[q]) continue;
            for (int d = 0; d < g.dim; ++d)
              for (int side = 0; side < 2; ++side)
                if (kind(d, side, i, j, k) == 2 && fc.entering(d, side, i, j, k) > 0.0 && !seen[q]) {
                  seen[q] = 1;
                  queue.push_back({i, j, k});
                }
          }
    };
    while (!queue.empty()) {
      const auto [i, j, k] = queue.front();
      queue.pop_front();
      reached += in.volume(i, j, k);
      for (int d = 0; d < g.dim; ++d)
        for (int side = 0; side < 2; ++side) {
          const int kd = kind(d, side, i, j, k);
          if (fc.leaving(d, side, i, j, k) <= 0.0 || kd == 1) continue;
          if (kd == 2) {
            if (!outside_reached) {
              outside_reached = true;
              back_in();
            }
            continue;
          }
          const int s = side ? 1 : -1;
          const int ni = i + (d == 0) * s, nj = j + (d == 1) * s, nk = k + (d == 2) * s;
          const std::size_t q = g.cell_index(ni, nj, nk);
          if (part[q] && !seen[q]) {
            seen[q] = 1;
            queue.push_back({ni, nj, nk});
          }
        }
    }
    out.reached_volume = reached;
    out.backflow = backflow;
  }
  if (!(q_in > 0.0) || !(rate > 0.0)) {
    out.message = "no liquid enters through the feed: no residence time";
    return out;
  }
  out.nominal = V_total / q_in;
  const double dt = in.cfl / rate;
  out.dt = dt;
  const double t_max = in.t_max_factor * out.nominal;
  const double bin = out.nominal / 100.0;  // E sampled on bins (the steps may be many more)
  std::vector<double> bins;
  const double M0 = q_in * dt;  // the pulse: c = 1 at the feed for one step
  double out_flux = 0.0;        // the liquid leaving through the outlets [m^3/s]
  const double back_flux = out.backflow;
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i)
        if (part[g.cell_index(i, j, k)])
          for (int d = 0; d < g.dim; ++d)
            for (int side = 0; side < 2; ++side)
              if (kind(d, side, i, j, k) == 2) out_flux += fc.leaving(d, side, i, j, k);
  double left = 0.0, m1 = 0.0, m2 = 0.0, inside_before = 0.0, t_before = 0.0;
  const unsigned char* pp = part.data();
  const ConstView vol = in.volume;
  const long every = std::max(1L, std::min(256L, long(0.05 * out.nominal / dt)));  // checks: at least 20 per nominal time
  auto content = [&]() {
    const double* cq = c.data();
    return parallel_reduce("rtd_inside", cell_box(g.n), 0.0, [](double a, double b) { return a + b; }, [=](int i, int j, int k) {
      const std::size_t q = gg.cell_index(i, j, k);
      return pp[q] ? cq[q] * vol(i, j, k) : 0.0;
    });
  };
  for (long n = 0; n < in.max_steps; ++n) {
    const double t = n * dt;
    const double c_in = n == 0 ? 1.0 : 0.0;
    const double* cp = c.data();
    double* cnp = cn.data();
    // The tracer leaving through the outlets (upwind: the cells' values at t), their mix c_mix
    // (what the backflow brings back in), and the net out.
    const double leaving = parallel_reduce("rtd_outflow", cell_box(g.n), 0.0, [](double a, double b) { return a + b; },
                                           [=](int i, int j, int k) {
                                             const std::size_t q = gg.cell_index(i, j, k);
                                             if (!pp[q]) return 0.0;
                                             double s = 0.0;
                                             for (int d = 0; d < gg.dim; ++d)
                                               for (int side = 0; side < 2; ++side)
                                                 if (kind(d, side, i, j, k) == 2) s += fc.leaving(d, side, i, j, k) * cp[q];
                                             return s;
                                           });
    const double c_mix = out_flux > 0 ? leaving / out_flux : 0.0;
    const double out_rate = leaving - back_flux * c_mix;
    parallel_for("rtd_step", cell_box(g.n), [=](int i, int j, int k) {
      const std::size_t q = gg.cell_index(i, j, k);
      if (!pp[q]) {
        cnp[q] = 0.0;
        return;
      }
      double acc = 0.0;
      for (int d = 0; d < gg.dim; ++d)
        for (int side = 0; side < 2; ++side) {
          const double e = fc.entering(d, side, i, j, k);
          if (e == 0.0) continue;
          const int kd = kind(d, side, i, j, k);
          const int s = side ? 1 : -1;
          const int ni = i + (d == 0) * s, nj = j + (d == 1) * s, nk = k + (d == 2) * s;
          const double up = kd == 1 ? c_in : kd == 2 ? c_mix : pp[gg.cell_index(ni, nj, nk)] ? cp[gg.cell_index(ni, nj, nk)] : 0.0;
          acc += e * (up - cp[q]);
        }
      cnp[q] = cp[q] + dt * acc / vol(i, j, k);
    });
    c.swap(cn);
    const double m = out_rate * dt / M0;  // the pulse's share leaving in [t, t + dt]
    left += m;
    m1 += m * t;
    m2 += m * t * t;
    const std::size_t b = std::size_t(t / bin);
    if (b >= bins.size()) bins.resize(b + 1, 0.0);
    bins[b] += m / bin;
    out.steps = n + 1;
    if (n > 0 && n % every == 0) {
      const double inside = content() / M0, t_now = (n + 1) * dt;
      const bool done = inside < in.tail, late = t_now > t_max;
      if (done || late) {
        // What is left leaves with the content's decay time over the last checks.
        const double tau = inside_before > inside && inside > 0 ? (t_now - t_before) / std::log(inside_before / inside) : 0.0;
        out.tail_left = inside;
        out.tail_time = tau;
        if (tau > 0) {
          left += inside;
          m1 += inside * (t_now + tau);
          m2 += inside * ((t_now + tau) * (t_now + tau) + tau * tau);
        }
        out.message = done ? "the pulse has left (the tail booked)"
                           : "stopped at t_max_factor nominal times with " + std::to_string(inside) + " of the pulse inside (booked as a tail)";
        break;
      }
      inside_before = inside;
      t_before = t_now;
    }
  }
  if (out.message.empty()) out.message = "stopped at max_steps";
  out.recovered = left;
  out.mean = left > 0 ? m1 / left : 0.0;
  out.variance = left > 0 ? std::max(0.0, m2 / left - out.mean * out.mean) : 0.0;
  for (std::size_t b = 0; b < bins.size(); ++b) {
    out.t.push_back((b + 0.5) * bin);
    out.E.push_back(bins[b]);
  }
  return out;
}

}  // namespace slurry
