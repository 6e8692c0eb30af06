#include <doctest/doctest.h>

#include "approx.hpp"

#include "skip.hpp"

#include <atomic>
#include <cmath>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "core/field.hpp"
#include "core/parallel.hpp"

using namespace slurry;

TEST_CASE("core.parallel.backend_is_tbb") {
  // Without the TBB backend libstdc++ runs par_unseq serially without a word.
  CHECK(parallel_backend_is_tbb());
  static_assert(std::is_same_v<std::iterator_traits<CountingIterator>::iterator_category,
                               std::random_access_iterator_tag>);
}

TEST_CASE("core.parallel.for_matches_serial") {
  const std::ptrdiff_t n = 1 << 20;
  std::vector<double> a(n), b(n);
  double* pa = a.data();
  parallel_for("test_fill", n, [=](std::ptrdiff_t i) { pa[i] = std::sin(0.001 * double(i)) * double(i % 7); });
  for (std::ptrdiff_t i = 0; i < n; ++i) b[i] = std::sin(0.001 * double(i)) * double(i % 7);
  CHECK(a == b);  // element-wise kernels are bitwise identical to the serial loop

  const Grid g = Grid::make(Geometry::cartesian3, {37, 29, 23}, {0, 0, 0}, {1, 1, 1}, 2);
  FieldStore s(g);
  const View u = s.add("u", "1").view(), w = s.add("w", "1").view();
  Box box;
  box.lo = {-2, -2, -2};
  box.hi = {39, 31, 25};  // ghosts included
  parallel_for("test_box", box, [=](int i, int j, int k) { u(i, j, k) = i + 100.0 * j + 10000.0 * k; });
  for (int k = -2; k < 25; ++k)
    for (int j = -2; j < 31; ++j)
      for (int i = -2; i < 39; ++i) w(i, j, k) = i + 100.0 * j + 10000.0 * k;
  CHECK(s["u"].storage() == s["w"].storage());
}

TEST_CASE("core.parallel.uses_several_threads") {
  // max_threads() before any limit: the cores this process may use (its affinity mask included).
  SLURRY_SKIP_IF(max_threads() < 2, "one core available (" << max_threads() << "): no second thread to see");
  ThreadLimit limit(2);
  CHECK(max_threads() == 2);
  std::mutex m;
  std::set<std::thread::id> ids;
  std::atomic<int> busy{0};
  parallel_for("test_threads", std::ptrdiff_t(1 << 16), [&](std::ptrdiff_t i) {
    if (i % 256 == 0) {
      std::lock_guard<std::mutex> lock(m);
      ids.insert(std::this_thread::get_id());
    }
    // Enough work per element that TBB spreads the range over both workers.
    double x = double(i);
    for (int r = 0; r < 200; ++r) x = std::sqrt(x + 1.0);
    if (x < 0) busy++;
  });
  CHECK(ids.size() >= 2);
}

TEST_CASE("core.parallel.reduce_is_deterministic") {
  const std::ptrdiff_t n = 3'000'001;
  auto f = [](std::ptrdiff_t i) { return 1.0 / double(i + 1) * (i % 2 ? -1.0 : 1.0); };
  auto plus = [](double a, double b) { return a + b; };
  double serial = 0;
  for (std::ptrdiff_t i = 0; i < n; ++i) serial += f(i);
  std::vector<double> results;
  for (int threads : {1, 2, 3}) {
    ThreadLimit limit(threads);
    for (int rep = 0; rep < 3; ++rep) results.push_back(parallel_reduce("test_sum", n, 0.0, plus, f));
  }
  for (double r : results) CHECK(r == results.front());  // same bits for any thread count
  CHECK(results.front() == test::near(serial).epsilon(1e-12));
  CHECK(results.front() == test::near(std::log(2.0)).epsilon(1e-6));

  // Box reductions: max with its cell, and a small box below the serial threshold.
  const Grid g = Grid::make(Geometry::cartesian2, {300, 200, 1}, {0, 0, 0}, {1, 1, 0}, 1);
  Box box;
  box.hi = g.n;
  auto hash = [](int i, int j, int) { return double((i * 7919 + j * 104729) % 10007); };
  const double mx = parallel_reduce(
      "test_max", box, -1.0, [](double a, double b) { return std::max(a, b); }, hash);
  double serial_max = -1.0;
  for (int j = 0; j < 200; ++j)
    for (int i = 0; i < 300; ++i) serial_max = std::max(serial_max, hash(i, j, 0));
  CHECK(mx == serial_max);
  Box small;
  small.hi = {3, 3, 1};
  CHECK(parallel_reduce("test_small", small, 0.0, plus, [](int i, int j, int) { return double(i + j); }) == 18.0);
}
