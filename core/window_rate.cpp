#include "core/window_rate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace slurry {

namespace {

// W at time x, linear between the rows around it.
double at(const std::vector<double>& t, const std::vector<double>& W, double x) {
  const auto hi = std::lower_bound(t.begin(), t.end(), x);
  if (hi == t.begin()) return W.front();
  if (hi == t.end()) return W.back();
  const std::size_t k = std::size_t(hi - t.begin());
  const double span = t[k] - t[k - 1];
  return span > 0 ? W[k - 1] + (W[k] - W[k - 1]) * (x - t[k - 1]) / span : W[k];
}

}  // namespace

WindowRate window_rate(const std::vector<double>& t, const std::vector<double>& W, double t0, double t1, int batches) {
  if (t.size() != W.size() || t.empty() || !(t1 > t0) || batches < 2)
    throw std::invalid_argument("window_rate: rows of equal length, t1 > t0 and at least two batches");
  WindowRate r;
  r.mean = (at(t, W, t1) - at(t, W, t0)) / (t1 - t0);
  const double scale = std::fabs(r.mean);
  if (scale == 0) return r;
  const double mid = 0.5 * (t0 + t1);
  const double first = (at(t, W, mid) - at(t, W, t0)) / (mid - t0), second = (at(t, W, t1) - at(t, W, mid)) / (t1 - mid);
  r.drift = (second - first) / scale;
  const double width = (t1 - t0) / batches;
  double sum2 = 0;
  for (int b = 0; b < batches; ++b) {
    const double a = t0 + b * width, e = b + 1 == batches ? t1 : a + width;
    const double rate = (at(t, W, e) - at(t, W, a)) / (e - a);
    sum2 += (rate - r.mean) * (rate - r.mean);
  }
  r.batch_sem = std::sqrt(sum2 / (batches - 1) / batches) / scale;
  return r;
}

}  // namespace slurry
