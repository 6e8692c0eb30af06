// The pointwise implicit drag exchange between two phases (kernels/drag_exchange.hpp) against the
// ODE it solves, from weak (k dt = 1e-3) to stiff (1e6) coupling.
#include <doctest/doctest.h>

#include "approx.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>

#include "kernels/drag_exchange.hpp"

using namespace slurry;

namespace {

// The forced pair by RK4, with the dissipated energy integral delta w^2 by Simpson's rule on the
// same substeps (a reference independent of the closed forms).
struct Forced {
  drag::Pair end;
  double dissipated;
};
Forced rk4_forced(double us, double uf, double as, double af, double ms, double mf, double delta, double t, int substeps) {
  // RK4 on 2 * substeps steps; Simpson's rule over each pair of them.
  const double h = t / (2 * substeps);
  auto f = [&](double a, double b) { return drag::Pair{as + delta * (b - a) / ms, af + delta * (a - b) / mf}; };
  auto advance = [&]() {
    const drag::Pair k1 = f(us, uf);
    const drag::Pair k2 = f(us + 0.5 * h * k1.us, uf + 0.5 * h * k1.uf);
    const drag::Pair k3 = f(us + 0.5 * h * k2.us, uf + 0.5 * h * k2.uf);
    const drag::Pair k4 = f(us + h * k3.us, uf + h * k3.uf);
    us += h / 6 * (k1.us + 2 * k2.us + 2 * k3.us + k4.us);
    uf += h / 6 * (k1.uf + 2 * k2.uf + 2 * k3.uf + k4.uf);
  };
  double diss = 0.0;
  for (int n = 0; n < substeps; ++n) {
    const double w0 = us - uf;
    advance();
    const double wm = us - uf;
    advance();
    const double w1 = us - uf;
    diss += delta * 2 * h / 6 * (w0 * w0 + 4 * wm * wm + w1 * w1);
  }
  return {{us, uf}, diss};
}

// The ODE m_s u_s' = delta (u_f - u_s), m_f u_f' = delta (u_s - u_f): the forced pair without
// forces (2 substeps RK4 steps): a reference that does not use the closed form under test.
drag::Pair rk4(double us, double uf, double ms, double mf, double delta, double t, int substeps) {
  return rk4_forced(us, uf, 0.0, 0.0, ms, mf, delta, t, substeps).end;
}

}  // namespace

TEST_CASE("drag.exchange_matches_the_ode_from_weak_to_stiff") {
  // The chute's bed: grains phi_s = 0.7 of 2200 kg/m^3 in water, and a dilute cell (phi_s = 1e-3).
  struct Cell { double ms, mf; };
  const Cell cells[] = {{0.7 * 2200.0, 0.3 * 1000.0}, {1e-3 * 2200.0, 0.999 * 1000.0}};
  for (const Cell c : cells) {
    const double k_per_delta = (c.ms + c.mf) / (c.ms * c.mf);
    for (double kdt = 1e-3; kdt <= 1e6 * 1.0001; kdt *= 10.0) {
      CAPTURE(c.ms);
      CAPTURE(kdt);
      const double dt = 1e-3, delta = kdt / (k_per_delta * dt);
      const double us0 = 0.3, uf0 = -0.1, p0 = c.ms * us0 + c.mf * uf0;
      // Ten steps of dt: the closed form composed with itself is the exact solution at 10 dt.
      double us = us0, uf = uf0, w_prev = us0 - uf0;
      for (int n = 0; n < 10; ++n) {
        const drag::Pair a = drag::exchange(us, uf, c.ms, c.mf, delta, dt);
        us = a.us;
        uf = a.uf;
        const double w = us - uf;
        CHECK(w >= 0.0);          // no overshoot: the slip keeps its sign ...
        CHECK(w <= w_prev);       // ... and shrinks
        w_prev = w;
      }
      // Mixture momentum to round-off.
      CHECK(std::fabs(c.ms * us + c.mf * uf - p0) <= 1e-13 * (c.ms * std::fabs(us0) + c.mf * std::fabs(uf0)));
      // The slip decays as exp(-k t), relative to round-off where it is representable at all.
      const double w_exact = (us0 - uf0) * std::exp(-10.0 * kdt);
      CHECK(std::fabs((us - uf) - w_exact) <= 1e-13 * (us0 - uf0) + 1e-12 * w_exact);
      // Against an independent integration of the ODE where RK4 can resolve it (k h <= 0.1).
      if (kdt <= 10.0) {
        const drag::Pair r = rk4(us0, uf0, c.ms, c.mf, delta, 10 * dt, int(std::ceil(100.0 * kdt)) + 100);
        CHECK(std::fabs(us - r.us) <= 1e-9 * std::fabs(us0 - uf0));
        CHECK(std::fabs(uf - r.uf) <= 1e-9 * std::fabs(us0 - uf0));
      }
      // The stiff limit: the common velocity, exactly the momentum-weighted mean.
      if (kdt >= 1e3) {
        CHECK(us == test::near(p0 / (c.ms + c.mf)).epsilon(1e-14));
        CHECK(uf == test::near(p0 / (c.ms + c.mf)).epsilon(1e-14));
      }
    }
  }
}

TEST_CASE("drag.exchange_edge_cases") {
  // No drag, or no time: unchanged.
  drag::Pair a = drag::exchange(1.0, 2.0, 1.0, 1.0, 0.0, 1.0);
  CHECK(a.us == 1.0);
  CHECK(a.uf == 2.0);
  a = drag::exchange(1.0, 2.0, 1.0, 1.0, 5.0, 0.0);
  CHECK(a.us == 1.0);
  CHECK(a.uf == 2.0);
  // A phase of no mass takes the other's velocity at once, and the other is not disturbed.
  a = drag::exchange(1.0, 2.0, 0.0, 1000.0, 5.0, 1e-3);
  CHECK(a.us == 2.0);
  CHECK(a.uf == 2.0);
  a = drag::exchange(1.0, 2.0, 1540.0, 0.0, 5.0, 1e-3);
  CHECK(a.us == 1.0);
  CHECK(a.uf == 1.0);
  // Equal masses: symmetric about the mean.
  a = drag::exchange(1.0, -1.0, 3.0, 3.0, 1.5, 1.0);  // k = 1
  CHECK(a.us == test::near(std::exp(-1.0)).epsilon(1e-15));
  CHECK(a.uf == test::near(-std::exp(-1.0)).epsilon(1e-15));
}


TEST_CASE("drag.forced_exchange_matches_the_ode_and_reaches_the_terminal_slip") {
  // Beads (m_s = 3600 kg/m^3) and suspension (1700) with gravity on the beads only and a pressure
  // force on the liquid, over k dt from 1e-3 to 1e4.
  const double ms = 3600, mf = 1700, as = -9.81, af = 2.0, dt = 1e-3;
  for (double x : {1e-3, 1e-1, 1.0, 10.0, 1e2, 1e4}) {
    const double delta = x / dt * ms * mf / (ms + mf);
    const drag::Pair r = drag::exchange_forced(0.3, -0.1, as, af, ms, mf, delta, dt);
    const int sub = int(std::max(2000.0, 40.0 * x));
    const Forced ref = rk4_forced(0.3, -0.1, as, af, ms, mf, delta, dt, sub);
    CHECK(r.us == test::near(ref.end.us).epsilon(1e-9).scale(1.0));
    CHECK(r.uf == test::near(ref.end.uf).epsilon(1e-9).scale(1.0));
    const double d = drag::dissipated(0.3, -0.1, as, af, ms, mf, delta, dt);
    CHECK(d == test::near(ref.dissipated).epsilon(1e-6));
    // Momentum: the mixture's changes by the forces alone.
    CHECK(ms * r.us + mf * r.uf == test::near(ms * (0.3 + dt * as) + mf * (-0.1 + dt * af)).epsilon(1e-13).scale(1.0));
  }
  // Stiff: the slip is the terminal one, (a_s - a_f) / k, however large k dt.
  const double delta = 1e9, k = delta * (ms + mf) / (ms * mf);
  const drag::Pair r = drag::exchange_forced(0.3, -0.1, as, af, ms, mf, delta, dt);
  CHECK(r.us - r.uf == test::near((as - af) / k).epsilon(1e-9));
  // No force: exchange() itself.
  const drag::Pair a = drag::exchange_forced(0.3, -0.1, 0, 0, ms, mf, 2e6, dt), b = drag::exchange(0.3, -0.1, ms, mf, 2e6, dt);
  CHECK(a.us == test::near(b.us).epsilon(1e-15));
  CHECK(a.uf == test::near(b.uf).epsilon(1e-15));
}

TEST_CASE("drag.fluid_force_response_is_the_forced_exchange_of_a_force_on_the_fluid") {
  const double ms = 3600, mf = 1700, dt = 1e-3, a = 5.0;
  for (double delta : {0.0, 1e3, 1e6, 1e9}) {
    const drag::Pair r = drag::exchange_forced(0.0, 0.0, 0.0, a, ms, mf, delta, dt);
    const drag::Response q = drag::fluid_force_response(ms, mf, delta, dt);
    CHECK(q.fluid * a * dt == test::near(r.uf).epsilon(1e-12).scale(1e-300));
    CHECK(q.solid * a * dt == test::near(r.us).epsilon(1e-12).scale(1e-12));
  }
  // Locked phases move together: the force spreads over the whole mixture.
  const drag::Response stiff = drag::fluid_force_response(ms, mf, 1e12, dt);
  CHECK(stiff.fluid == test::near(mf / (ms + mf)).epsilon(1e-5));
  CHECK(stiff.solid == test::near(mf / (ms + mf)).epsilon(1e-5));
}
