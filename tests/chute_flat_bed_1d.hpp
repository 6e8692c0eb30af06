#pragma once
// An independent solver of the chute's equations for a flat bed (tests only): with phi_s(x3)
// uniform in x1 and no normal velocity, eqs. (2) and (4) reduce to the streamwise momentum of
// each phase,
//   m_s du_s/dt = d/dz(mu_s phi^ du_s/dz) + delta (u_f - u_s) + m_s g sin a,    m_s = rho_s phi^
//   m_f du_f/dt = d/dz(mu_f phi_f du_f/dz) - delta (u_f - u_s) + m_f g sin a,   m_f = rho_f phi_f
// (phi^ = max(phi_s, phi_min) except in the viscosity, as in solvers/chute_stepper.hpp). Written
// separately from the 2-D solver: cell-centred in z; Crank-Nicolson in time (the 2-D step is
// backward Euler); the drag coupled into the same linear system with delta from the slip
// extrapolated to the half step (the 2-D step splits it off and relaxes it exactly); the
// block-tridiagonal system (2 x 2 Eigen blocks) solved directly each step. Its face viscosities
// are harmonic means, which for a flat bed are what the 2-D grid's harmonic corner means give:
// the space discretisation of the shear is the same, the time integration and the coupling not.

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "kernels/chute_laws.hpp"

namespace slurry::test {

struct FlatBed1D {
  chute::Mixture m;
  double phi_bed = 0.7, h = 0.115, H = 0.46, angle = 30.0 * 3.14159265358979323846 / 180.0, g = 9.81, phi_min = 1e-3;
  bool lo_no_slip = true, hi_no_slip = false;
  int n = 640;       // cells over H
  double dt = 1e-4;  // [s]

  struct Solution {
    std::vector<double> z, us, uf;  // cell centres [m], velocities [m/s]
  };

  Solution solve(double T) const {
    const double dz = H / n;
    const std::size_t cells = std::size_t(n);
    std::vector<double> phi(cells), ms(cells), mf(cells), as(cells + 1, 0.0), af(cells + 1, 0.0);
    Solution s;
    for (int k = 0; k < n; ++k) {
      const double zc = (k + 0.5) * dz;
      s.z.push_back(zc);
      phi[std::size_t(k)] = zc < h ? phi_bed : 0.0;
    }
    auto ph = [&](int k) { return std::max(phi[std::size_t(k)], phi_min); };
    std::vector<double> cs(cells), cf(cells);
    for (int k = 0; k < n; ++k) {
      ms[std::size_t(k)] = m.rho_s * ph(k);
      mf[std::size_t(k)] = m.rho_f * (1 - phi[std::size_t(k)]);
      cs[std::size_t(k)] = chute::granular_viscosity(m, phi[std::size_t(k)]) * phi[std::size_t(k)] + 1e-9 * m.mu_f;
      cf[std::size_t(k)] = m.mu_f * (1 - phi[std::size_t(k)]);
    }
    // Face conductances mu / dz^2 per volume: interior faces harmonic; walls at half a cell.
    for (int k = 1; k < n; ++k) {
      const std::size_t a = std::size_t(k - 1), b = std::size_t(k);
      as[std::size_t(k)] = 2 * cs[a] * cs[b] / (cs[a] + cs[b]) / (dz * dz);
      af[std::size_t(k)] = 2 * cf[a] * cf[b] / (cf[a] + cf[b]) / (dz * dz);
    }
    if (lo_no_slip) {
      as[0] = 2 * cs[0] / (dz * dz);
      af[0] = 2 * cf[0] / (dz * dz);
    }
    if (hi_no_slip) {
      as[std::size_t(n)] = 2 * cs[std::size_t(n) - 1] / (dz * dz);
      af[std::size_t(n)] = 2 * cf[std::size_t(n) - 1] / (dz * dz);
    }
    const double gs = g * std::sin(angle);
    std::vector<double> us(cells, 0.0), uf(cells, 0.0), ws_old(cells, 0.0);
    // Per cell the pair (u_s, u_f): a block-tridiagonal system with 2 x 2 blocks (the drag couples
    // the pair, viscosity the neighbours), solved by block Thomas elimination.
    using M2 = Eigen::Matrix2d;
    using V2 = Eigen::Vector2d;
    std::vector<M2> diag(cells), lower(cells), upper(cells), cprime(cells);
    std::vector<V2> rhs(cells), dprime(cells);
    const int steps = int(std::lround(T / dt));
    for (int st = 0; st < steps; ++st) {
      for (int k = 0; k < n; ++k) {
        const std::size_t kk = std::size_t(k);
        const double w = us[kk] - uf[kk], w_half = 1.5 * w - 0.5 * ws_old[kk];
        const double d = chute::drag_coefficient(m, ph(k), w_half);
        // m/dt u' - 1/2 (L u' + D u') = m/dt u + 1/2 (L u + D u) + m g sin a, for each phase.
        M2 D = M2::Zero(), Lo = M2::Zero(), Up = M2::Zero();
        V2 b;
        for (int p = 0; p < 2; ++p) {
          const std::vector<double>& A = p == 0 ? as : af;
          const std::vector<double>& u = p == 0 ? us : uf;
          const std::vector<double>& other = p == 0 ? uf : us;
          const double mass = p == 0 ? ms[kk] : mf[kk];
          const double lo = A[kk], hi = A[kk + 1];
          double Lu = -(lo + hi) * u[kk];
          if (k > 0) Lu += lo * u[kk - 1];
          if (k + 1 < n) Lu += hi * u[kk + 1];
          b(p) = mass / dt * u[kk] + 0.5 * (Lu + d * (other[kk] - u[kk])) + mass * gs;
          D(p, p) = mass / dt + 0.5 * (lo + hi) + 0.5 * d;
          D(p, 1 - p) = -0.5 * d;
          Lo(p, p) = k > 0 ? -0.5 * lo : 0.0;
          Up(p, p) = k + 1 < n ? -0.5 * hi : 0.0;
        }
        diag[kk] = D;
        lower[kk] = Lo;
        upper[kk] = Up;
        rhs[kk] = b;
        ws_old[kk] = w;
      }
      // Forward elimination, back substitution.
      for (std::size_t k = 0; k < cells; ++k) {
        M2 denom = diag[k];
        V2 r = rhs[k];
        if (k > 0) {
          denom -= lower[k] * cprime[k - 1];
          r -= lower[k] * dprime[k - 1];
        }
        const M2 inv = denom.inverse();
        cprime[k] = inv * upper[k];
        dprime[k] = inv * r;
      }
      V2 x = dprime[cells - 1];
      us[cells - 1] = x(0);
      uf[cells - 1] = x(1);
      for (std::size_t k = cells - 1; k-- > 0;) {
        x = dprime[k] - cprime[k] * x;
        us[k] = x(0);
        uf[k] = x(1);
      }
    }
    s.us = us;
    s.uf = uf;
    return s;
  }
};

}  // namespace slurry::test
