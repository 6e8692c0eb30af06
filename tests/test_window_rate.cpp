// core/window_rate.hpp: the mean rate of a cumulative quantity over a window and how steady it is.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <cmath>
#include <vector>

#include "core/window_rate.hpp"

using slurry::window_rate;

namespace {

// W(t) = integral of P(s) ds for P = c + k s + a sin(w s), at uneven rows (the mill's steps).
struct Series {
  std::vector<double> t, W;
};
Series sampled(double c, double k, double a, double w) {
  Series s;
  double x = 0;
  for (int n = 0; x <= 1.0 + 1e-12; ++n) {
    s.t.push_back(x);
    s.W.push_back(c * x + 0.5 * k * x * x + (a != 0 ? a * (1 - std::cos(w * x)) / w : 0.0));
    x += 1e-3 * (1.0 + 0.5 * std::sin(0.7 * n));  // uneven steps
  }
  return s;
}

}  // namespace

TEST_CASE("core.window_rate_of_a_steady_rate_has_no_drift_and_no_spread") {
  const Series s = sampled(800.0, 0.0, 0.0, 0.0);
  const slurry::WindowRate r = window_rate(s.t, s.W, 0.5, 0.9, 10);
  CHECK(r.mean == slurry::test::near(800.0).epsilon(1e-12));
  CHECK(std::fabs(r.drift) < 1e-12);
  CHECK(std::fabs(r.batch_sem) < 1e-12);
}

TEST_CASE("core.window_rate_of_a_linear_trend_gives_its_drift_and_the_batches_spread") {
  // P = 800 - 300 t over [0.5, 0.9]: mean 800 - 300 * 0.7 = 590; the halves' means differ by
  // 300 * 0.2 = 60 (drift -60/590); ten batch means 590 + 12 (4.5 - b) for b = 0..9, whose
  // standard deviation is 12 sqrt(55/6), over sqrt(10). (The rows interpolate W linearly: the
  // window's ends are off by k dt^2 / 8, a relative 1e-7 here.)
  const Series s = sampled(800.0, -300.0, 0.0, 0.0);
  const slurry::WindowRate r = window_rate(s.t, s.W, 0.5, 0.9, 10);
  CHECK(r.mean == slurry::test::near(590.0).epsilon(1e-5));
  CHECK(r.drift == slurry::test::near(-60.0 / 590.0).epsilon(1e-5));
  CHECK(r.batch_sem == slurry::test::near(12.0 * std::sqrt(55.0 / 6.0) / std::sqrt(10.0) / 590.0).epsilon(1e-5));
}

TEST_CASE("core.window_rate_relative_to_a_negative_mean") {
  // P = -800 + 300 t (a rate that is negative and rising): the drift is the change over |mean|,
  // +60/590, the same spread as above.
  const Series s = sampled(-800.0, 300.0, 0.0, 0.0);
  const slurry::WindowRate r = window_rate(s.t, s.W, 0.5, 0.9, 10);
  CHECK(r.mean == slurry::test::near(-590.0).epsilon(1e-5));
  CHECK(r.drift == slurry::test::near(60.0 / 590.0).epsilon(1e-5));
  CHECK(r.batch_sem == slurry::test::near(12.0 * std::sqrt(55.0 / 6.0) / std::sqrt(10.0) / 590.0).epsilon(1e-5));
}

TEST_CASE("core.window_rate_of_a_fast_oscillation_is_steady") {
  // A ripple of 20 % at 50 periods per window, 7.3 periods per batch (seven batches: the batches
  // do not hold whole periods) averages out of the mean and nearly out of the batches.
  const double w = 2 * M_PI * 50 / 0.4;
  const Series s = sampled(800.0, 0.0, 160.0, w);
  const slurry::WindowRate r = window_rate(s.t, s.W, 0.5, 0.9, 7);
  CHECK(r.mean == slurry::test::near(800.0).epsilon(1e-3));
  CHECK(std::fabs(r.drift) < 2e-3);
  CHECK(r.batch_sem < 2e-3);
  CHECK(r.batch_sem > 0);
  CHECK_THROWS(window_rate(s.t, s.W, 0.9, 0.5, 10));
  CHECK_THROWS(window_rate(s.t, s.W, 0.5, 0.9, 1));
}
