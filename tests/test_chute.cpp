// The chute model (solvers/chute_stepper.hpp, apps/chute_scene.cpp): conservation, bounds, the
// flat bed against an independent 1-D solver, restart, and the stability pairs of the issue.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "apps/chute_diagnostics.hpp"
#include "core/snapshot.hpp"
#include "approx.hpp"
#include "chute_flat_bed_1d.hpp"
#include "scene_helpers.hpp"
#include "skip.hpp"

using namespace slurry;

namespace {

// The paper's set-up at a test's size: 20 h x 4 h, h = 0.115 m.
std::string chute_text(int nx, int ny) {
  std::ostringstream o;
  o << "[scene]\nmodel = \"chute\"\n[grid]\ngeometry = \"cartesian2\"\nn = [" << nx << ", " << ny
    << "]\nlo = [0.0, 0.0]\nhi = [2.3, 0.46]\n"
       "[boundary]\nx_lo = { type = \"periodic\" }\nx_hi = { type = \"periodic\" }\n"
       "y_lo = { type = \"no_slip\" }\ny_hi = { type = \"free_slip\" }\n"
       "[time]\nt_end = 0.2\ncfl = 0.4\n[output]\ninterval = 0.0\nfields = [\"s_phi\"]\n";
  return o.str();
}

struct ChuteRun {
  test::Ran ran;
  std::vector<double> us, uf;  // row means of the x velocities
  std::vector<double> us_spread, uf_spread;  // largest |u(i) - u(0)| per row
  double phi_lo = 0, phi_hi = 0;
};

ChuteRun run_chute(const std::string& text, const std::vector<std::string>& sets, const std::string& name) {
  ChuteRun c;
  const auto out = test::scratch_dir(name);
  LoadedScene l = load_scene(parse_scene_text(text, "test.toml", sets));
  RunOptions opt;
  opt.out_dir = out.string();
  opt.quiet = true;
  c.ran.outcome = run_scene(l, opt);
  for (const auto& x : l.model->results(c.ran.outcome.t)) c.ran.results[x.name] = x.value;
  FieldStore& s = l.model->fields();
  const Grid g = s.grid();
  const ConstView us = s["s_u"].view(), uf = s["f_u"].view(), phi = s["s_phi"].view();
  c.phi_lo = 1e300;
  c.phi_hi = -1e300;
  for (int j = 0; j < g.n[1]; ++j) {
    double a = 0, b = 0, sa = 0, sb = 0;
    for (int i = 0; i < g.n[0]; ++i) {
      a += us(i, j) / g.n[0];
      b += uf(i, j) / g.n[0];
      sa = std::max(sa, std::fabs(us(i, j) - us(0, j)));
      sb = std::max(sb, std::fabs(uf(i, j) - uf(0, j)));
      c.phi_lo = std::min(c.phi_lo, phi(i, j));
      c.phi_hi = std::max(c.phi_hi, phi(i, j));
    }
    c.us.push_back(a);
    c.uf.push_back(b);
    c.us_spread.push_back(sa);
    c.uf_spread.push_back(sb);
  }
  return c;
}

}  // namespace

TEST_CASE("chute.flat_bed_matches_the_1d_reference") {
#if defined(__SANITIZE_ADDRESS__)
  SLURRY_SKIP_IF(true, "three 2-D runs and a 1-D reference of 4000 LU steps; the other chute tests run the same code sanitized");
#endif
  // A flat bed (no perturbation) over the paper's 4 h layer at 30 degrees: streamwise-uniform,
  // the grains creeping under the bed's weight, the water above accelerating freely. Reference: the
  // 1-D solver of tests/chute_flat_bed_1d.hpp on 2560 cells (0.18 mm: the water's viscous layer
  // over the bed, sqrt(nu_f t) = 0.63 mm at t = 0.4 s, is resolved there) with dt = 1e-4 s.
  const double T = 0.4;
  test::FlatBed1D ref;
  ref.n = 2560;
  ref.dt = 1e-4;
  const auto R = ref.solve(T);
  std::vector<double> err_s, err_f, err_fb, err_q;
  for (int ny : {20, 40, 80}) {
    const double dt = 4e-3 * 20.0 / ny;
    const ChuteRun c = run_chute(chute_text(4, ny), {"chute.perturbation=0", "time.t_end=" + std::to_string(T), "time.dt=" + std::to_string(dt)},
                                 "chute_flat_" + std::to_string(ny));
    REQUIRE(c.ran.outcome.code == 0);
    // The reference's cell means over each 2-D row.
    const int r = ref.n / ny;
    double es = 0, ef = 0, ef1 = 0, efb = 0, fbmax = 0, q2 = 0, qr = 0, smax = 0, fmax = 0, spread = 0;
    const int bed_rows = int(std::lround(0.115 / (0.46 / ny)));
    for (int j = 0; j < ny; ++j) {
      double s = 0, f = 0;
      for (int q = 0; q < r; ++q) {
        s += R.us[std::size_t(j * r + q)] / r;
        f += R.uf[std::size_t(j * r + q)] / r;
      }
      const bool bed = (j + 0.5) * 0.46 / ny < 0.115;
      if (bed) {
        es = std::max(es, std::fabs(c.us[std::size_t(j)] - s));
        smax = std::max(smax, std::fabs(s));
      }
      ef = std::max(ef, std::fabs(c.uf[std::size_t(j)] - f));
      ef1 += std::fabs(c.uf[std::size_t(j)] - f) / ny;
      if (j < bed_rows - 1) {
        efb = std::max(efb, std::fabs(c.uf[std::size_t(j)] - f));
        fbmax = std::max(fbmax, std::fabs(f));
      }
      const double phif = j < bed_rows ? 0.3 : 1.0;
      q2 += phif * c.uf[std::size_t(j)];
      qr += phif * f;
      fmax = std::max(fmax, std::fabs(f));
      spread = std::max({spread, c.us_spread[std::size_t(j)], c.uf_spread[std::size_t(j)]});
    }
    err_s.push_back(es / smax);
    err_f.push_back(ef1 / fmax);
    err_fb.push_back(efb / fbmax);
    err_q.push_back(std::fabs(q2 - qr) / qr);
    MESSAGE("ny = " << ny << ": fluid in the bed below its top row, max error " << efb / fbmax << "; fluid discharge " << std::fabs(q2 - qr) / qr);
    MESSAGE("ny = " << ny << ": grains in the bed, max error " << es / smax << " of their largest; fluid, mean error " << ef1 / fmax
                    << " and max error " << ef / fmax << " of its largest; streamwise spread " << spread << " m/s");
    // Streamwise-uniform to round-off.
    CHECK(spread < 1e-11 * fmax);
  }
  // Resolved, and first order (the split drag and backward Euler): the grains' creep, and the
  // fluid inside the bed below its top row. Not resolved by any of these rows (5.75 mm at 80): the
  // fluid's two thin layers at the bed's top, the Brinkman layer inside (sqrt(nu_f m_f / delta) =
  // 0.1 mm) and the water's viscous layer above (sqrt(nu_f t) = 0.6 mm); there the error of one row
  // is O(1) and grows as the row thins (max 0.010, 0.020, 0.039), so the column's mean error
  // converges below first order and the discharge not at all, both staying below 1e-3.
  const double order_s = std::log2(err_s[1] / err_s[2]), order_fb = std::log2(err_fb[1] / err_fb[2]);
  MESSAGE("observed order 40 -> 80: grains " << order_s << ", fluid in the bed " << order_fb << "; fluid mean error "
                                             << std::log2(err_f[1] / err_f[2]));
  CHECK(err_s[2] < err_s[1]);
  CHECK(err_s[1] < err_s[0]);
  CHECK(err_fb[2] < err_fb[1]);
  CHECK(err_fb[1] < err_fb[0]);
  CHECK(order_s > 0.8);
  CHECK(order_fb > 0.8);
  CHECK(err_s[2] < 0.08);
  CHECK(err_fb[2] < 0.07);
  for (std::size_t k = 0; k < err_f.size(); ++k) {
    CHECK(err_f[k] < 2e-3);
    CHECK(err_q[k] < 1e-3);
  }
}

TEST_CASE("chute.reference_1d_converges") {
  // The reference itself: halving its cells changes it far less than the 2-D errors above.
  test::FlatBed1D a, b;
  a.n = 1280;
  b.n = 2560;
  const auto A = a.solve(0.4), B = b.solve(0.4);
  double ds = 0, df = 0, smax = 0, fmax = 0;
  for (std::size_t k = 0; k < A.us.size(); ++k) {
    const double s = 0.5 * (B.us[2 * k] + B.us[2 * k + 1]), f = 0.5 * (B.uf[2 * k] + B.uf[2 * k + 1]);
    if (A.z[k] < 0.115) {
      ds = std::max(ds, std::fabs(A.us[k] - s));
      smax = std::max(smax, std::fabs(s));
    }
    df += std::fabs(A.uf[k] - f) / double(A.us.size());
    fmax = std::max(fmax, std::fabs(f));
  }
  MESSAGE("1-D reference 1280 -> 2560 cells: grains " << ds / smax << ", fluid (mean) " << df / fmax);
  CHECK(ds / smax < 2e-3);
  CHECK(df / fmax < 2e-4);
  // And the physics it encodes: the water far above the bed falls freely along the slope.
  CHECK(B.uf.back() == test::near(9.81 * 0.5 * 0.4).epsilon(1e-6));
}

TEST_CASE("chute.mass_conserved_and_phi_bounded") {
  // The perturbed bed on 50 x 10 for 2 s (18 t_ref): the interface moves (its amplitude changes),
  // the grains' and the fluid's masses stay to round-off, phi_s within [0, 0.7] (up to the
  // projections' residual, 1e-9).
  const ChuteRun c = run_chute(chute_text(50, 10), {"time.t_end=2.0"}, "chute_mass");
  REQUIRE(c.ran.outcome.code == 0);
  const auto& r = c.ran.results;
  MESSAGE("mass change: grains " << r.at("mass_s_change_relative") << ", fluid " << r.at("mass_f_change_relative") << "; phi in ["
                                 << r.at("phi_min_over_run") << ", " << r.at("phi_max_over_run") << "] over " << r.at("steps") << " steps");
  CHECK(std::fabs(r.at("mass_s_change_relative")) < 1e-14);
  CHECK(std::fabs(r.at("mass_f_change_relative")) < 1e-14);  // rho_f (V - sum phi_s V): the same sum
  CHECK(r.at("phi_min_over_run") >= -1e-9);
  CHECK(r.at("phi_max_over_run") <= 0.7 + 1e-9);
  CHECK(c.phi_hi > 0.6);  // the bed is still there
  // The energy budget had margin over the whole run (a false alarm would stop real runs).
  MESSAGE("energy budget: largest rise " << r.at("energy_budget_rise_max_of_allowed") << " of the allowed");
  CHECK(r.at("energy_budget_rise_max_of_allowed") < 0.5);
}

TEST_CASE("chute.phi_floor_does_not_matter") {
  // The flat bed with phi_min = 1e-3 (the default) and 1e-5 against 1e-6: the floor's effect is
  // far below the discretisation error measured above (0.06 in the grains at 80 rows). Measured:
  // 1e-3 moves the bed's grains by 5e-10 and the fluid by 2e-8 (mean) of their largest, 1e-5 by
  // 5e-12 and 2e-10. (With the grains' viscosity floored too, mu_s(phi_min) phi_min = 0.73 mu_f lent
  // the clear water, 1e-3 moved the grains by 3.6e-4; with arithmetic corner means, by 1.6 %.)
  const std::string text = chute_text(4, 40);
  const std::vector<std::string> common = {"chute.perturbation=0", "time.t_end=0.4", "time.dt=0.002"};
  auto with = [&](const std::string& floor) {
    std::vector<std::string> s = common;
    s.push_back("chute.phi_min=" + floor);
    const ChuteRun c = run_chute(text, s, "chute_floor_" + floor);
    REQUIRE(c.ran.outcome.code == 0);
    return c;
  };
  const ChuteRun ref = with("1e-6");
  auto differences = [&](const ChuteRun& a) {
    double ds = 0, df = 0, smax = 0, fmax = 0;
    for (int j = 0; j < 40; ++j) {
      if ((j + 0.5) * 0.46 / 40 < 0.115) {
        ds = std::max(ds, std::fabs(a.us[std::size_t(j)] - ref.us[std::size_t(j)]));
        smax = std::max(smax, std::fabs(ref.us[std::size_t(j)]));
      }
      df += std::fabs(a.uf[std::size_t(j)] - ref.uf[std::size_t(j)]) / 40;
      fmax = std::max(fmax, std::fabs(ref.uf[std::size_t(j)]));
    }
    return std::pair<double, double>{ds / smax, df / fmax};
  };
  const auto d3 = differences(with("1e-3")), d5 = differences(with("1e-5"));
  MESSAGE("against phi_min = 1e-6: 1e-3 changes the bed's grains by " << d3.first << " and the fluid by " << d3.second
                                                                      << " (mean); 1e-5 by " << d5.first << " and " << d5.second);
  CHECK(d3.first < 5e-9);
  CHECK(d3.second < 2e-7);
  CHECK(d5.first < 5e-11);
  CHECK(d5.second < 2e-9);
}

TEST_CASE("chute.diagnostics_measure_what_they_name") {
  // A sampled interface y = 0.1 + 0.02 sin(3 k x) + 0.005 cos(7 k x): the dominant mode is the
  // third, of wavelength L/3 and amplitude 0.02.
  const double L = 2.3;
  std::vector<double> y;
  for (int i = 0; i < 100; ++i) {
    const double x = L * i / 100.0;
    y.push_back(0.1 + 0.02 * std::sin(2 * pi * 3 * x / L) + 0.005 * std::cos(2 * pi * 7 * x / L));
  }
  const auto m = chute_diag::dominant_mode(y, L);
  CHECK(m.k == 3);
  CHECK(m.wavelength == test::near(L / 3).epsilon(1e-12));
  CHECK(m.amplitude == test::near(0.02).epsilon(1e-9));
  CHECK(chute_diag::dominant_mode(std::vector<double>(100, 0.3), L).amplitude < 1e-15);
  // phi falling linearly from 0.7 at y = 0.05 to 0 at y = 0.19 crosses 0.35 at y = 0.12 in every column.
  const Grid g = Grid::make(Geometry::cartesian2, {8, 20, 1}, {0, 0, 0}, {L, 0.4, 1}, 2);
  Field phi("phi", "1", g);
  const View p = phi.view();
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 8; ++i) p(i, j) = std::clamp(0.7 * (0.19 - g.centre(1, j)) / 0.14, 0.0, 0.7);
  for (double h : chute_diag::interface_height(g, phi.view(), 0.35)) CHECK(h == test::near(0.12).epsilon(1e-12));
}

TEST_CASE("chute.flat_bed_normal_balance") {
  // Across a flat bed nothing moves normally, so the projections must find the statics: the fluid
  // pressure hydrostatic, dp_f/dy = -rho_f g cos a, and the grains' contact pressure Pi carrying
  // their buoyant weight less the configuration stress's normal force, face by face:
  //   dPi/dy = -(rho_s - rho_f) phi^ g cos a - d(Gamma phi_y^2)/dy,   Gamma = k2 rho_s phi
  // (the buoyancy is the phi grad p_f the grains feel; at the one-cell interface the configuration
  // term is as large as the weight of a cell of bed, so a sign slip in either term fails here).
  // Over the column the configuration stress, zero at both walls, cancels.
  const auto out = test::scratch_dir("chute_statics");
  LoadedScene l = load_scene(parse_scene_text(chute_text(4, 20), "test.toml", {"chute.perturbation=0", "time.t_end=0.05"}));
  RunOptions opt;
  opt.out_dir = out.string();
  opt.quiet = true;
  REQUIRE(run_scene(l, opt).code == 0);
  FieldStore& s = l.model->fields();
  const Grid g = s.grid();
  const ConstView p = s["f_p"].view(), Pi = s["s_pi"].view(), phi = s["s_phi"].view();
  const double gc = 9.81 * std::cos(pi / 6), dy = g.h[1], k2rs = 4e-5 * 2200;
  auto T33 = [&](int j) {
    const double up = j + 1 < g.n[1] ? phi(1, j + 1) : phi(1, j), dn = j > 0 ? phi(1, j - 1) : phi(1, j);
    const double py = (up - dn) / (2 * dy);
    return k2rs * phi(1, j) * py * py;
  };
  double worst_p = 0, worst_pi = 0, column = 0, conf_max = 0;
  for (int j = 0; j + 1 < g.n[1]; ++j) {
    const double dp = (p(1, j + 1) - p(1, j)) / dy;
    worst_p = std::max(worst_p, std::fabs(dp / (-1000 * gc) - 1));
    const double ph = std::max(0.5 * (phi(1, j) + phi(1, j + 1)), 1e-3);  // the default phi_min
    column += 1200 * ph * gc * dy;
    const double conf = -(T33(j + 1) - T33(j)) / dy;
    conf_max = std::max(conf_max, std::fabs(conf));
    const double expect = -1200 * ph * gc + conf;
    worst_pi = std::max(worst_pi, std::fabs((Pi(1, j + 1) - Pi(1, j)) / dy - expect) / (1200 * 0.7 * gc));
  }
  const double drop = Pi(1, 0) - Pi(1, g.n[1] - 1);
  MESSAGE("hydrostatic p_f to " << worst_p << "; dPi/dy to " << worst_pi << " of the bed's buoyant weight (the configuration term "
                                << conf_max / (1200 * 0.7 * gc) << " of it at the interface); Pi's drop over the column " << drop
                                << " Pa against the buoyant weight " << column << " Pa");
  CHECK(conf_max > 0.05 * 1200 * 0.7 * gc);  // not negligible here: a sign slip would fail the next check by 1e10
  CHECK(worst_p < 1e-12);
  CHECK(worst_pi < 1e-11);
  CHECK(drop == test::near(column).epsilon(1e-11));
}

TEST_CASE("chute.shifted_bed_gives_shifted_fields") {
  // The perturbed bed with its sinusoid shifted by two cells (phase 2 pi 2/50): after 0.5 s every
  // field is the unshifted run's moved by two cells, to round-off. Periodic indexing, ghosts and the
  // x-derivatives of every term (advection, cross derivatives, buoyancy along x, the configuration
  // stress) are then the same at every column; a slip at the seam would break it.
  const std::string text = chute_text(50, 10);
  auto fields = [&](const std::string& phase, const std::string& name) {
    const auto out = test::scratch_dir(name);
    LoadedScene l = load_scene(parse_scene_text(text, "test.toml", {"time.t_end=0.5", "chute.perturbation_phase=" + phase}));
    RunOptions opt;
    opt.out_dir = out.string();
    opt.quiet = true;
    REQUIRE(run_scene(l, opt).code == exit_ok);
    std::map<std::string, std::vector<double>> f;
    FieldStore& s = l.model->fields();
    for (const char* n : {"s_phi", "s_u", "s_v", "f_u", "f_v", "s_pi", "f_p"}) {
      const ConstView v = s[n].view();
      for (int j = 0; j < 10; ++j)
        for (int i = 0; i < 50; ++i) f[n].push_back(v(i, j));
    }
    return f;
  };
  char phase[40];
  std::snprintf(phase, sizeof phase, "%.17g", 2 * pi * 2 / 50);  // to_string's 6 digits would shift by 1e-6 rad
  const auto a = fields("0.0", "chute_shift_a"), b = fields(phase, "chute_shift_b");
  for (const auto& [name, va] : a) {
    const auto& vb = b.at(name);
    double diff = 0, big = 0;
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 50; ++i) {
        diff = std::max(diff, std::fabs(vb[std::size_t(j * 50 + i)] - va[std::size_t(j * 50 + (i + 2) % 50)]));
        big = std::max(big, std::fabs(va[std::size_t(j * 50 + i)]));
      }
    MESSAGE(name << ": shifted by two cells to " << diff / big << " of its largest value");
    CHECK(diff <= 1e-12 * big);
  }
}

namespace {
// Run a chute scene to its end and return the outcome and the message.
RunOutcome run_outcome(const std::string& text, const std::vector<std::string>& sets, const std::string& name) {
  const auto out = test::scratch_dir(name);
  LoadedScene l = load_scene(parse_scene_text(text, "test.toml", sets));
  RunOptions opt;
  opt.out_dir = out.string();
  opt.quiet = true;
  return run_scene(l, opt);
}
}  // namespace

TEST_CASE("chute.explicit_viscosity_fails_where_implicit_runs") {
  // mu_s(0.7) = 5654 Pa s: the explicit limit rho_s h^2 / (8 mu_s) is 1e-4 s on 50 x 10, the CFL
  // step from rest 0.017 s. Explicit: detected at the second step by the energy budget (exit 3,
  // with the last good state; unchecked, the adaptive step shrinks as the velocities grow and the
  // run reaches its end with |Delta p| of 1.2 p_ref: a silent failure); implicit: runs the same 0.3 s.
  const std::string text = chute_text(50, 10);
  const RunOutcome ex = run_outcome(text, {"time.t_end=0.3", "chute.viscosity=\"explicit\""}, "chute_visc_ex");
  const RunOutcome im = run_outcome(text, {"time.t_end=0.3"}, "chute_visc_im");
  MESSAGE("explicit: " << ex.message);
  CHECK(ex.code == exit_blowup);
  CHECK(ex.message.find("energy budget") != std::string::npos);
  CHECK(ex.message.find("last_good.h5") != std::string::npos);
  CHECK(im.code == exit_ok);
}

TEST_CASE("chute.explicit_drag_fails_where_implicit_runs") {
  // Grains of 0.1 mm: delta = 1.3e6 kg/(m^3 s), delta dt / (rho_s phi_s) = 14 at the CFL step
  // (delta dt (1/m_s + 1/m_f) = 85, where explicit drag needs < 2). Explicit: detected; the exact
  // implicit relaxation runs.
  const std::string text = chute_text(50, 10);
  const RunOutcome ex = run_outcome(text, {"time.t_end=0.3", "chute.d_p=1e-4", "chute.drag=\"explicit\""}, "chute_drag_ex");
  const RunOutcome im = run_outcome(text, {"time.t_end=0.3", "chute.d_p=1e-4"}, "chute_drag_im");
  MESSAGE("explicit: " << ex.message);
  CHECK(ex.code == exit_blowup);
  CHECK(ex.message.find("energy budget") != std::string::npos);
  CHECK(im.code == exit_ok);
}

TEST_CASE("chute.unlimited_transport_leaves_the_bounds_where_the_limited_one_stays") {
  // The perturbed bed for 2 s: central (unlimited) reconstruction of phi_s undershoots below 0 or
  // overshoots phi_bed at the moving interface, and the run stops there, saying so; minmod keeps
  // [0, 0.7] over the same run (chute.mass_conserved_and_phi_bounded).
  const RunOutcome c = run_outcome(chute_text(50, 10), {"time.t_end=2.0", "chute.phi_transport=\"central\""}, "chute_central");
  MESSAGE("central: " << c.message);
  CHECK(c.code == exit_blowup);
  CHECK(c.message.find("phi_s") != std::string::npos);
}

TEST_CASE("chute.restart_ends_bit_for_bit_with_its_time_series") {
  // 0.6 s in one run, or 0.3 s and a restart from its checkpoint (both land on 0.3 s, an output
  // time): the same state bit for bit, and the same diagnostics.csv and profiles.csv, rows before
  // the restart read back from the folder and rows after it appended.
  const std::string text = chute_text(50, 10);
  const std::vector<std::string> common = {"output.interval=0.3", "chute.profile_times=[1.0, 4.0]"};
  const auto dir = test::scratch_dir("chute_restart");
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> s = common;
    s.insert(s.end(), extra.begin(), extra.end());
    return s;
  };
  const test::Ran full = test::run_text(text, with({"time.t_end=0.6"}), (dir / "full").string());
  REQUIRE(full.outcome.code == exit_ok);
  REQUIRE(test::run_text(text, with({"time.t_end=0.3"}), (dir / "split").string()).outcome.code == exit_ok);
  const test::Ran rest = test::run_text(text, with({"time.t_end=0.6"}), (dir / "split").string(), (dir / "split" / "checkpoint.h5").string());
  REQUIRE(rest.outcome.code == exit_ok);
  CHECK(rest.outcome.step == full.outcome.step);
  const Snapshot a = read_snapshot((dir / "full" / "checkpoint.h5").string());
  const Snapshot b = read_snapshot((dir / "split" / "checkpoint.h5").string());
  for (const auto& f : {"s_phi", "s_u", "s_v", "s_pi", "f_u", "f_v", "f_p"}) CHECK(a.fields.at(f).values == b.fields.at(f).values);
  const std::string da = test::read_text(dir / "full" / "diagnostics.csv"), db = test::read_text(dir / "split" / "diagnostics.csv");
  CHECK(std::count(da.begin(), da.end(), '\n') > 40);
  CHECK(da == db);
  CHECK(test::read_text(dir / "full" / "profiles.csv") == test::read_text(dir / "split" / "profiles.csv"));
  const std::string ia = test::read_text(dir / "full" / "interface.csv");
  CHECK(std::count(ia.begin(), ia.end(), '\n') == 1 + 2 * 50);  // the two profile times, 50 columns
  CHECK(ia == test::read_text(dir / "split" / "interface.csv"));
  for (const char* k : {"mass_s_change_relative", "energy_budget_rise_max", "energy_budget_rise_max_of_allowed", "worst_solve_iterations",
                        "shields", "wavelength_over_h", "max_abs_dp_over_p_ref"})
    CHECK(full.results.at(k) == rest.results.at(k));
}

TEST_CASE("chute.regularisation_smooths_conserves_and_bounds") {
  // Step ii) of the paper as an option: where neighbouring phi_s differ by more than 0.2, a
  // conservative diffusion step. Against the same run without it: the interface is wider (more
  // cells strictly between 0.05 and 0.65), the grains' mass is kept to round-off and phi_s within
  // [0, 0.7].
  const std::string text = chute_text(50, 10);
  auto cells_between = [&](const std::vector<std::string>& sets, const std::string& name, test::Ran& ran) {
    const auto out = test::scratch_dir(name);
    LoadedScene l = load_scene(parse_scene_text(text, "test.toml", sets));
    RunOptions opt;
    opt.out_dir = out.string();
    opt.quiet = true;
    ran.outcome = run_scene(l, opt);
    for (const auto& x : l.model->results(ran.outcome.t)) ran.results[x.name] = x.value;
    const ConstView phi = l.model->fields()["s_phi"].view();
    int n = 0;
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 50; ++i) n += phi(i, j) > 0.05 && phi(i, j) < 0.65;
    return n;
  };
  test::Ran plain, reg;
  const int n_plain = cells_between({"time.t_end=0.5"}, "chute_noreg", plain);
  const int n_reg = cells_between({"time.t_end=0.5", "chute.regularisation=\"parabolic\""}, "chute_reg", reg);
  REQUIRE(plain.outcome.code == exit_ok);
  REQUIRE(reg.outcome.code == exit_ok);
  MESSAGE("cells with 0.05 < phi_s < 0.65: " << n_plain << " without, " << n_reg << " with the regularisation");
  CHECK(n_reg > n_plain);
  CHECK(std::fabs(reg.results.at("mass_s_change_relative")) < 1e-13);
  CHECK(reg.results.at("phi_min_over_run") >= -1e-9);
  CHECK(reg.results.at("phi_max_over_run") <= 0.7 + 1e-9);
}
