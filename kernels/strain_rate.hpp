#pragma once
// The strain rate kappa = (grad v + grad v^T) / 2 of a velocity field, reduced to what the
// granular temperature balance needs: kappa : kappa [1/s^2] and tr(kappa) = div v [1/s].
//
// Input: grad[a][b] = d v_a / d x_b for the velocity components a and the grid's directions b
// (0 where a direction is inactive). Cartesian: a, b in (x, y, z). Axisymmetric: a in
// (r, z, theta), b in (r, z), and the two components the metric adds, u_r / r and u_theta / r:
//   kappa_rr = du_r/dr,  kappa_zz = du_z/dz,  kappa_tt = u_r / r,
//   kappa_rz = (du_r/dz + du_z/dr) / 2,  kappa_rt = (du_t/dr - u_t / r) / 2,  kappa_zt = du_t/dz / 2.

namespace slurry::strain {

struct Invariants {
  double kk;   // kappa : kappa [1/s^2]
  double div;  // tr(kappa) [1/s]
};

inline Invariants cartesian(const double (&g)[3][3]) noexcept {
  double kk = 0.0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const double k = 0.5 * (g[a][b] + g[b][a]);
      kk += k * k;
    }
  return {kk, g[0][0] + g[1][1] + g[2][2]};
}

inline Invariants axisymmetric(const double (&g)[3][3], double ur_over_r, double ut_over_r) noexcept {
  const double rr = g[0][0], zz = g[1][1], tt = ur_over_r;
  const double rz = 0.5 * (g[0][1] + g[1][0]), rt = 0.5 * (g[2][0] - ut_over_r), zt = 0.5 * g[2][1];
  return {rr * rr + zz * zz + tt * tt + 2.0 * (rz * rz + rt * rt + zt * zt), rr + zz + tt};
}

}  // namespace slurry::strain
