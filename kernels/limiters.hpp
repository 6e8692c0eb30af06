#pragma once
// Slope limiters for MUSCL reconstruction, in slope form: given the backward and forward
// differences a = q_i - q_{i-1} and b = q_{i+1} - q_i, the limited slope s_i. Each is zero at an
// extremum (a b <= 0) and satisfies |s| <= 2 min(|a|, |b|), which makes the reconstructed face
// values lie between neighbouring cell values: the TVD condition of Harten (1983) / Sweby (1984).
//
//   minmod    s = sign(a) min(|a|, |b|)                    most diffusive
//   van Leer  s = 2 a b / (a + b)                          smooth, harmonic mean
//   superbee  s = maxmod(minmod(2a, b), minmod(a, 2b))     most compressive (Roe 1985)

#include <cmath>

namespace slurry::limiter {

inline double minmod(double a, double b) noexcept {
  if (a * b <= 0.0) return 0.0;
  return std::fabs(a) < std::fabs(b) ? a : b;
}

inline double van_leer(double a, double b) noexcept {
  const double ab = a * b;
  return ab > 0.0 ? 2.0 * ab / (a + b) : 0.0;
}

inline double superbee(double a, double b) noexcept {
  if (a * b <= 0.0) return 0.0;
  const double s1 = minmod(2.0 * a, b), s2 = minmod(a, 2.0 * b);
  return std::fabs(s1) > std::fabs(s2) ? s1 : s2;
}

}  // namespace slurry::limiter
