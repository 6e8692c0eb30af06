#include "solvers/vof_advection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.hpp"
#include "kernels/vof_kernels.hpp"

namespace slurry {

VofAdvection::VofAdvection(FieldStore& store, const std::string& alpha, const BoundarySet& bc, VofOptions options)
    : s_(store), alpha_(alpha), work_(alpha + "__sweep"), bc_(bc), opt_(options) {
  if (!s_.has(work_)) s_.add(work_, "1");
  const Grid& g = s_.grid();
  for (int f = 0; f < 2 * g.dim; ++f) face_q_[std::size_t(f)].assign(g.cells() / std::size_t(g.n[std::size_t(f / 2)]), 0.0);
}

namespace {

// The carried velocity on the face between cells m and p = m + 1 (mm = m - 1, pp = p + 1) for a
// mass m through it (> 0 towards p) that is the fraction cm of the donor's mass: the donor value
// plus (1 - cm) times half its limited slope; central is the unlimited mean.
template <Reconstruction R>
inline double carried_face_value(double qmm, double qm, double qp, double qpp, double m, double cm) noexcept {
  if constexpr (R == Reconstruction::central) {
    (void)qmm; (void)qpp; (void)m; (void)cm;
    return 0.5 * (qm + qp);
  } else {
    const double upwind = face_value<Reconstruction::upwind>(qmm, qm, qp, qpp, m);
    const double muscl = face_value<R>(qmm, qm, qp, qpp, m);  // the donor value + half its slope
    return upwind + (1.0 - cm) * (muscl - upwind);
  }
}

}  // namespace

// (Pointers, so that a step builds no strings.)
struct VofAdvection::Buffers {
  const std::string* alpha;
  const std::vector<std::string>* q;  // carried velocity components, or nullptr
};

void VofAdvection::sweep(int d, const Buffers& in, const Buffers& out, ConstView u, ConstView a0, double dt,
                         const CarriedVelocity* carried) {
  const Reconstruction r = carried ? carried->slope : Reconstruction::upwind;
  switch (r) {
    case Reconstruction::upwind: sweep_kernel<Reconstruction::upwind>(d, in, out, u, a0, dt, carried); break;
    case Reconstruction::minmod: sweep_kernel<Reconstruction::minmod>(d, in, out, u, a0, dt, carried); break;
    case Reconstruction::van_leer: sweep_kernel<Reconstruction::van_leer>(d, in, out, u, a0, dt, carried); break;
    case Reconstruction::superbee: sweep_kernel<Reconstruction::superbee>(d, in, out, u, a0, dt, carried); break;
    case Reconstruction::central: sweep_kernel<Reconstruction::central>(d, in, out, u, a0, dt, carried); break;
  }
}

template <Reconstruction R>
void VofAdvection::sweep_kernel(int d, const Buffers& in, const Buffers& out, ConstView u, ConstView a0, double dt,
                                const CarriedVelocity* carried) {
  const Grid g = s_.grid();
  fill_ghosts(s_[*in.alpha].view(), g, bc_, FieldRole::scalar);
  // Beyond an outlet into a fluid of its own, that fluid where the face takes it in (the donor is
  // outside); where it lets fluid out the ghosts stay the zero gradient, so that what leaves does
  // not depend on what is outside.
  for (int f = 2 * d; f < 2 * d + 2; ++f) {
    if (outside_[std::size_t(f)] < 0.0 || bc_.face[std::size_t(f)].type != BcType::outflow) continue;
    const View al = s_[*in.alpha].view();
    const bool high = face_is_high(f);
    const int n = g.n[d], layers = g.ghost_in(d);
    const double value = outside_[std::size_t(f)];
    Box b = cell_box(g.n);
    b.lo[d] = 0;
    b.hi[d] = 1;
    parallel_for("vof_outside", b, [=](int i, int j, int k) {
      int c[3] = {i, j, k};
      c[d] = high ? n : 0;  // the boundary face's index
      const double U = u(c[0], c[1], c[2]);
      if (!(high ? U < 0.0 : U > 0.0)) return;
      for (int l = 1; l <= layers; ++l) {
        c[d] = high ? n - 1 + l : -l;
        al(c[0], c[1], c[2]) = value;
      }
    });
  }
  const ConstView a = s_[*in.alpha].view();
  const View o = s_[*out.alpha].view();
  const int nq = carried ? int(carried->in.size()) : 0;
  ConstView q[3] = {};
  View qo[3] = {};
  for (int c = 0; c < nq; ++c) {
    fill_ghosts(s_[(*in.q)[std::size_t(c)]].view(), g, bc_, carried->roles[std::size_t(c)]);
    q[c] = s_[(*in.q)[std::size_t(c)]].view();
    qo[c] = s_[(*out.q)[std::size_t(c)]].view();
  }
  const double rl = carried ? carried->rho_liquid : 0.0, ra = carried ? carried->rho_air : 0.0;
  const double beta = opt_.beta;
  const ConstView fl = fluid_;
  const bool masks = fl.p != nullptr;
  // The boundary faces' Q, by the index of the cell beside them across the face (direction d dropped).
  double* const q_first = bc_.periodic(d) ? nullptr : face_q_[std::size_t(2 * d)].data();
  double* const q_last = bc_.periodic(d) ? nullptr : face_q_[std::size_t(2 * d + 1)].data();
  const int nd = g.n[std::size_t(d)];
  const View qf = flux_out_[std::size_t(d)];
  const bool flux_on = qf.p != nullptr;
  parallel_for("vof_sweep", cell_box(g.n), [=](int i, int j, int k) {
    const int di = d == 0, dj = d == 1, dk = d == 2;
    const int id = d == 0 ? i : d == 1 ? j : k;
    const std::size_t across = g.across(d, i, j, k);
    if (masks && fl(i, j, k) < 0.5) {  // a solid cell: no liquid, nothing through its faces
      o(i, j, k) = a(i, j, k);
      for (int c = 0; c < nq; ++c) qo[c](i, j, k) = q[c](i, j, k);
      if (q_first && id == 0) q_first[across] = 0.0;
      if (q_last && id == nd - 1) q_last[across] = 0.0;
      if (flux_on) {
        qf(i + di, j + dj, k + dk) = 0.0;
        if (id == 0) qf(i, j, k) = 0.0;
      }
      return;
    }
    // alpha at (x, y, z) as the reconstructions read it beside a solid: a solid cell reads as the
    // fluid cell (cx, cy, cz) it borders.
    auto a_or = [&](int x, int y, int z, int cx, int cy, int cz) {
      return masks && fl(x, y, z) < 0.5 ? a(cx, cy, cz) : a(x, y, z);
    };
    // Liquid volume through the face between cell (fi, fj, fk) - e_d and (fi, fj, fk), along +d.
    auto face_volume = [&](int fi, int fj, int fk) {
      const double U = u(fi, fj, fk);
      if (U == 0.0) return 0.0;
      const int mi = fi - di, mj = fj - dj, mk = fk - dk;  // cell m below the face, p = the face's cell
      const bool from_m = U > 0.0;
      const double Vd = from_m ? g.cell_volume(mi, mj, mk) : g.cell_volume(fi, fj, fk);
      const double c = std::fabs(U) * dt * g.face_area(d, fi, fj, fk) / Vd;
      const double am = a(mi, mj, mk), ap = a(fi, fj, fk);
      const double amm = a_or(mi - di, mj - dj, mk - dk, mi, mj, mk), app = a_or(fi + di, fj + dj, fk + dk, fi, fj, fk);
      double bd = beta;
      if (from_m ? vof::thinc_active(amm, am, ap) : vof::thinc_active(app, ap, am)) {
        const int ci = from_m ? mi : fi, cj = from_m ? mj : fj, ck = from_m ? mk : fk;
        double n[3];
        vof::youngs_gradient([&](int oi, int oj, int ok) { return a_or(ci + oi, cj + oj, ck + ok, ci, cj, ck); }, g.dim, g.h.data(), n);
        bd = vof::slope_weighted_beta(beta, n, d);
      }
      const double F = vof::thinc_face_flux(amm, am, ap, app, U, c, bd);
      return (from_m ? 1.0 : -1.0) * Vd * F;
    };
    const double q_lo = face_volume(i, j, k), q_hi = face_volume(i + di, j + dj, k + dk);
    if (q_first && id == 0) q_first[across] = q_lo;
    if (q_last && id == nd - 1) q_last[across] = q_hi;
    if (flux_on) {
      qf(i + di, j + dj, k + dk) = q_hi;  // each face once: the hi face of the cell below it,
      if (id == 0) qf(i, j, k) = q_lo;    // and the first face of the row
    }
    const double A_lo = g.face_area(d, i, j, k), A_hi = g.face_area(d, i + di, j + dj, k + dk);
    const double U_lo = u(i, j, k), U_hi = u(i + di, j + dj, k + dk);
    const double dil = A_hi * U_hi - A_lo * U_lo;
    const double cc = a0(i, j, k) > 0.5 ? 1.0 : 0.0;
    const double V = g.cell_volume(i, j, k);
    const double an = a(i, j, k) + (-(q_hi - q_lo) + cc * dt * dil) / V;
    o(i, j, k) = an;
    if (nq == 0) return;
    // Mass through each face [kg] and what the correction term adds at the cell's own velocity.
    const double m_lo = rl * q_lo + ra * (dt * A_lo * U_lo - q_lo), m_hi = rl * q_hi + ra * (dt * A_hi * U_hi - q_hi);
    const double m_dil = (cc * rl + (1.0 - cc) * ra) * dt * dil;
    const double rho_old = ra + (rl - ra) * a(i, j, k), rho_new = ra + (rl - ra) * an;
    // The fraction of the donor's mass that crosses the face: MUSCL's time-centred face value
    // q_D +- (1 - c_m) s / 2 with this c_m keeps what stays in the donor at q_D -+ c_m s / 2,
    // between its neighbours, however much of its mass (the liquid THINC moves first) leaves.
    auto mass_courant = [&](double m, int side) {  // side: 0 the lo face, 1 the hi face
      const bool from_below = m > 0.0;
      const int s = side == 0 ? (from_below ? -1 : 0) : (from_below ? 0 : 1);
      const double a_d = a(i + s * di, j + s * dj, k + s * dk);
      const double md = (ra + (rl - ra) * a_d) * g.cell_volume(i + s * di, j + s * dj, k + s * dk);
      return std::min(1.0, std::fabs(m) / md);
    };
    const double cm_lo = mass_courant(m_lo, 0), cm_hi = mass_courant(m_hi, 1);
    for (int c = 0; c < nq; ++c) {
      const ConstView v = q[c];
      auto at = [&](int s) { return v(i + s * di, j + s * dj, k + s * dk); };
      const double f_lo = carried_face_value<R>(at(-2), at(-1), at(0), at(1), m_lo, cm_lo);
      const double f_hi = carried_face_value<R>(at(-1), at(0), at(1), at(2), m_hi, cm_hi);
      const double mom = rho_old * V * at(0) - (m_hi * f_hi - m_lo * f_lo) + m_dil * at(0);
      qo[c](i, j, k) = mom / (rho_new * V);
    }
  });
}

void VofAdvection::advance(const std::string& in, const std::string& out, ConstView ux, ConstView uy, ConstView uz, double dt,
                           const CarriedVelocity* carried) {
  const Grid g = s_.grid();
  const ConstView a0 = s_[in].view();
  const ConstView u[3] = {ux, uy, uz};
  int order[3] = {0, 1, 2};
  if (steps_ % 2 == 1) std::reverse(order, order + g.dim);
  ++steps_;
  if (carried && carried_work_.size() != carried->in.size()) {
    carried_work_.clear();
    for (const auto& n : carried->in) {
      carried_work_.push_back(n + "__sweep");
      if (!s_.has(carried_work_.back())) s_.add(carried_work_.back(), s_[n].unit());
    }
  }
  const Buffers src{&in, carried ? &carried->in : nullptr}, dst{&out, carried ? &carried->out : nullptr},
      work{&work_, carried ? &carried_work_ : nullptr};
  // Ping-pong so the last sweep lands in `out`: 2-D in -> work -> out, 3-D in -> out -> work -> out.
  if (g.dim == 2) {
    sweep(order[0], src, work, u[order[0]], a0, dt, carried);
    sweep(order[1], work, dst, u[order[1]], a0, dt, carried);
  } else {
    sweep(order[0], src, dst, u[order[0]], a0, dt, carried);
    sweep(order[1], dst, work, u[order[1]], a0, dt, carried);
    sweep(order[2], work, dst, u[order[2]], a0, dt, carried);
  }
  // What crossed the boundary: Q as the sweeps moved it, and dt A U.
  for (int f = 0; f < 6; ++f) out_liquid_[std::size_t(f)] = out_volume_[std::size_t(f)] = 0.0;
  for (int d = 0; d < g.dim; ++d) {
    if (bc_.periodic(d)) continue;
    const int a1 = d == 0 ? 1 : 0, a2 = d == 2 ? 1 : 2;  // the two directions across the face
    for (int side = 0; side < 2; ++side) {
      const int f = 2 * d + side;
      const double sign = side ? 1.0 : -1.0;  // out of the box
      double liquid = 0.0, volume = 0.0;
      std::size_t t = 0;
      for (int c2 = 0; c2 < g.n[std::size_t(a2)]; ++c2)
        for (int c1 = 0; c1 < g.n[std::size_t(a1)]; ++c1, ++t) {
          int idx[3] = {0, 0, 0};
          idx[a1] = c1;
          idx[a2] = c2;
          idx[d] = side ? g.n[std::size_t(d)] : 0;
          liquid += sign * face_q_[std::size_t(f)][t];
          volume += sign * dt * g.face_area(d, idx[0], idx[1], idx[2]) * u[d](idx[0], idx[1], idx[2]);
        }
      out_liquid_[std::size_t(f)] = liquid;
      out_volume_[std::size_t(f)] = volume;
    }
  }
}

double VofAdvection::stable_dt(ConstView ux, ConstView uy, ConstView uz, double fraction) const {
  const Grid g = s_.grid();
  const ConstView u[3] = {ux, uy, uz};
  double rate = 0.0;
  for (int d = 0; d < g.dim; ++d) {
    const ConstView U = u[d];
    const Box faces = face_box(g.n, d);
    const int n = g.n[d];
    rate = std::max(rate, parallel_reduce(
        "vof_rate", faces, 0.0, [](double x, double y) { return std::max(x, y); },
        [=](int i, int j, int k) {
          int m[3] = {i, j, k};
          m[d] -= 1;
          const double v = U(i, j, k);
          const bool from_m = v > 0.0;
          const int* donor = from_m ? m : nullptr;
          const int idx = from_m ? m[d] : (d == 0 ? i : d == 1 ? j : k);
          if (idx < 0 || idx >= n) return 0.0;  // boundary face: the donor is outside
          const double Vd = from_m ? g.cell_volume(donor[0], donor[1], donor[2]) : g.cell_volume(i, j, k);
          return std::fabs(v) * g.face_area(d, i, j, k) / Vd;
        }));
  }
  return rate > 0 ? fraction / rate : std::numeric_limits<double>::infinity();
}

}  // namespace slurry
