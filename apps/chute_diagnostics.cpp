#include "apps/chute_diagnostics.hpp"

#include <cmath>

namespace slurry::chute_diag {

std::vector<double> interface_height(const Grid& g, ConstView phi, double level) {
  std::vector<double> y(std::size_t(g.n[0]), g.lo[1]);
  for (int i = 0; i < g.n[0]; ++i) {
    const int top = g.n[1] - 1;
    if (phi(i, top) >= level) {
      y[std::size_t(i)] = g.hi[1];
      continue;
    }
    for (int j = top - 1; j >= 0; --j) {
      if (phi(i, j) < level) continue;
      // phi(j) >= level > phi(j + 1): the crossing between the two centres.
      const double a = phi(i, j), b = phi(i, j + 1);
      const double s = (a - level) / (a - b);
      y[std::size_t(i)] = g.centre(1, j) + s * g.h[1];
      break;
    }
  }
  return y;
}

Mode dominant_mode(const std::vector<double>& y, double L) {
  const std::size_t n = y.size();
  Mode best{0.0, 0.0, 0};
  if (n < 2) return best;
  double mean = 0;
  for (double v : y) mean += v / double(n);
  for (std::size_t k = 1; k <= n / 2; ++k) {
    double c = 0, s = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double a = 2 * 3.14159265358979323846 * double(k) * double(i) / double(n);
      c += (y[i] - mean) * std::cos(a);
      s += (y[i] - mean) * std::sin(a);
    }
    // The amplitude of a sinusoid of mode k (the Nyquist mode's is half as large a sum).
    const double amp = (k == n - k ? 1.0 : 2.0) * std::sqrt(c * c + s * s) / double(n);
    if (amp > best.amplitude * (1 + 1e-12) + 1e-300) best = {L / double(k), amp, int(k)};
  }
  return best;
}

std::vector<double> row_mean(const Grid& g, ConstView q) {
  std::vector<double> m(std::size_t(g.n[1]), 0.0);
  for (int j = 0; j < g.n[1]; ++j) {
    double s = 0;
    for (int i = 0; i < g.n[0]; ++i) s += q(i, j);
    m[std::size_t(j)] = s / g.n[0];
  }
  return m;
}

}  // namespace slurry::chute_diag
