#include "core/diagnostics.hpp"

#include <cmath>
#include <sstream>
#include <limits>

#include "core/parallel.hpp"

namespace slurry {

namespace {
// Reduction state: the lowest linear index of a non-finite value, and the max |value| with the
// lowest linear index among ties, so the result does not depend on the order of combination.
struct HealthAcc {
  long long bad = std::numeric_limits<long long>::max();
  double max_abs = -1.0;
  long long max_at = std::numeric_limits<long long>::max();
};
}  // namespace

FieldHealth field_health(ConstView f, const Grid& g) {
  const int nx = g.n[0], ny = g.n[1];
  const Box box = cell_box(g.n);
  const HealthAcc acc = parallel_reduce(
      "field_health", box, HealthAcc{},
      [](HealthAcc a, HealthAcc b) {
        HealthAcc r;
        r.bad = std::min(a.bad, b.bad);
        if (a.max_abs > b.max_abs || (a.max_abs == b.max_abs && a.max_at < b.max_at)) {
          r.max_abs = a.max_abs;
          r.max_at = a.max_at;
        } else {
          r.max_abs = b.max_abs;
          r.max_at = b.max_at;
        }
        return r;
      },
      [=](int i, int j, int k) {
        const double v = f(i, j, k);
        const long long at = i + (long long)nx * (j + (long long)ny * k);
        HealthAcc a;
        if (!std::isfinite(v)) a.bad = at;
        else { a.max_abs = std::fabs(v); a.max_at = at; }
        return a;
      });
  FieldHealth h;
  auto unflatten = [&](long long at) {
    return std::array<int, 3>{int(at % nx), int((at / nx) % ny), int(at / ((long long)nx * ny))};
  };
  if (acc.bad != std::numeric_limits<long long>::max()) {
    h.finite = false;
    h.bad_cell = unflatten(acc.bad);
  }
  if (acc.max_abs >= 0) {
    h.max_abs = acc.max_abs;
    h.max_cell = unflatten(acc.max_at);
  }
  return h;
}

double volume_integral(ConstView f, const Grid& grid) {
  const Grid g = grid;
  return parallel_reduce("volume_integral", cell_box(g.n), 0.0, [](double a, double b) { return a + b; },
                         [=](int i, int j, int k) { return f(i, j, k) * g.cell_volume(i, j, k); });
}

std::string cell_text(const Grid& g, const std::array<int, 3>& c) {
  std::ostringstream o;
  o.precision(6);
  o << "cell (" << c[0] << ", " << c[1];
  if (g.dim == 3) o << ", " << c[2];
  o << ") at " << (g.axisymmetric() ? "(r, z)" : g.dim == 3 ? "(x, y, z)" : "(x, y)") << " = ("
    << g.centre(0, c[0]) << ", " << g.centre(1, c[1]);
  if (g.dim == 3) o << ", " << g.centre(2, c[2]);
  o << ") m";
  return o.str();
}

}  // namespace slurry
