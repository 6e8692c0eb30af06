// The frozen-flow residence-time distribution (solvers/residence_time.hpp) on flux fields whose
// distribution is known: a row of cells (tanks in series: mean N V / F, variance N (V / F)^2 in
// the continuous limit, exactly N tau_cell for the explicit steps), two parallel rows at
// different fluxes (mean V_total / Q although each row's own time differs), and a row whose
// upper half holds air (cells below min_fraction take no part).
#include <doctest/doctest.h>

#include "approx.hpp"

#include <algorithm>
#include <cmath>

#include "core/field.hpp"
#include "core/grid.hpp"
#include "core/boundary.hpp"
#include "solvers/residence_time.hpp"

using namespace slurry;

namespace {

struct Setup {
  Grid g;
  FieldStore s;
  explicit Setup(int nx, int ny) : g(Grid::make(Geometry::cartesian2, {nx, ny, 1}, {0, 0, 0}, {double(nx), double(ny), 1}, 1)), s(g) {
    for (const char* f : {"Fx", "Fy", "V", "Vc"}) s.add(f, "");
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) s["V"].view()(i, j) = s["Vc"].view()(i, j) = g.cell_volume(i, j, 0);
  }
  ResidenceTimeInput input() {
    ResidenceTimeInput in;
    in.flux[0] = s["Fx"].view();
    in.flux[1] = s["Fy"].view();
    in.volume = s["V"].view();
    in.cell_volume = s["Vc"].view();
    in.tail = 1e-9;
    in.feed[x_lo] = true;
    return in;
  }
};

}  // namespace

TEST_CASE("mill.residence_time_of_tanks_in_series") {
  // 10 cells of 1 m^3 with 0.5 m^3/s through them: 2 s each, 20 s in all.
  Setup a(10, 1);
  for (int i = 0; i <= 10; ++i) a.s["Fx"].view()(i, 0) = 0.5;
  ResidenceTimeInput in = a.input();
  in.cfl = 0.1;  // a tenth of a tank per step: the distribution resolved
  const ResidenceTime r = residence_time(a.g, in);
  MESSAGE("tanks in series: mean " << r.mean << " s, variance " << r.variance << " s^2 (" << r.steps << " steps, " << r.message << ")");
  CHECK(r.nominal == test::near(20.0).epsilon(1e-14));
  CHECK(r.q_in == test::near(0.5).epsilon(1e-14));
  CHECK(r.recovered == test::near(1.0).epsilon(1e-8));
  CHECK(r.mean == test::near(20.0).epsilon(1e-7));
  // The explicit steps' variance: N (tau^2 - tau dt) for a = dt / tau per step (1 - a) / a^2 steps^2 per tank.
  const double tau = 2.0, dt = r.dt;
  CHECK(r.variance == test::near(10.0 * (tau * tau - tau * dt)).epsilon(1e-6));
  // E integrates to what left, and peaks near N - 1 tank times (the Erlang distribution's mode).
  double area = 0.0, peak_t = 0.0, peak = 0.0;
  for (std::size_t b = 0; b < r.t.size(); ++b) {
    area += r.E[b] * (r.nominal / 100.0);
    if (r.E[b] > peak) peak = r.E[b], peak_t = r.t[b];
  }
  CHECK(area == test::near(r.recovered).epsilon(1e-8));  // (recovered holds the booked tail, below 1e-9)
  CHECK(peak_t == test::near(18.0).epsilon(0.03));
}

TEST_CASE("mill.residence_time_of_parallel_streams_is_the_volume_over_the_flow") {
  // Two rows of 8 cells, 0.1 and 0.9 m^3/s: 80 s and 8.9 s each, together 16 / 1 = 16 s.
  Setup a(8, 2);
  for (int i = 0; i <= 8; ++i) {
    a.s["Fx"].view()(i, 0) = 0.1;
    a.s["Fx"].view()(i, 1) = 0.9;
  }
  const ResidenceTime r = residence_time(a.g, a.input());
  MESSAGE("parallel streams: mean " << r.mean << " s (" << r.message << ")");
  CHECK(r.mean == test::near(16.0).epsilon(1e-6));
  CHECK(r.recovered == test::near(1.0).epsilon(1e-8));
  // A recirculation: a loop of flux 2 m^3/s through both rows (x forward in row 0, back in row 1,
  // up at the last column, down at the first), the through-flow 0.5 m^3/s entering at the first
  // cell of row 0 and leaving at the last of row 0 from the bottom: still V / Q = 32 s.
  Setup b(8, 2);
  const double loop = 2.0, q = 0.5;
  for (int i = 1; i < 8; ++i) {
    b.s["Fx"].view()(i, 0) = loop + q;
    b.s["Fx"].view()(i, 1) = -loop;
  }
  b.s["Fx"].view()(0, 0) = q;      // the inlet (x_lo face of cell (0, 0))
  b.s["Fy"].view()(7, 1) = loop;   // up between (7, 0) and (7, 1)
  b.s["Fy"].view()(0, 1) = -loop;  // down between (0, 1) and (0, 0)
  b.s["Fy"].view()(7, 0) = -q;     // the outlet: the y_lo face of cell (7, 0)
  const ResidenceTime rb = residence_time(b.g, b.input());
  MESSAGE("recirculating: mean " << rb.mean << " s, nominal " << rb.nominal << " s (" << rb.message << ")");
  CHECK(rb.nominal == test::near(32.0).epsilon(1e-14));
  CHECK(rb.mean == test::near(32.0).epsilon(1e-6));
}

TEST_CASE("mill.residence_time_leaves_out_the_cells_of_air") {
  // Two rows; the upper holds 0.5 % liquid (below min_fraction 1 %) and takes no part: the lower's 8 s.
  Setup a(8, 2);
  for (int i = 0; i <= 8; ++i) a.s["Fx"].view()(i, 0) = 1.0;
  for (int i = 0; i < 8; ++i) a.s["V"].view()(i, 1) = 0.005;
  const ResidenceTime r = residence_time(a.g, a.input());
  CHECK(r.nominal == test::near(8.0).epsilon(1e-14));
  CHECK(r.mean == test::near(8.0).epsilon(1e-6));
  // No inflow: said, not a number.
  Setup c(4, 1);
  const ResidenceTime none = residence_time(c.g, c.input());
  CHECK(none.mean == 0.0);
  CHECK(none.message.find("no liquid enters") != std::string::npos);
}

TEST_CASE("mill.residence_time_books_the_tail_and_backflow") {
  // One tank of 4 m^3 with 1 m^3/s: exponential, mean 4 s. Stopped early (t_max_factor 2, 13.5 %
  // inside) the tail, leaving with the decay time it measured, restores the mean.
  Setup a(1, 1);
  a.s["V"].view()(0, 0) = a.s["Vc"].view()(0, 0) = 4.0;
  a.s["Fx"].view()(0, 0) = a.s["Fx"].view()(1, 0) = 1.0;
  ResidenceTimeInput in = a.input();
  in.cfl = 0.01;
  in.t_max_factor = 2.0;
  const ResidenceTime r = residence_time(a.g, in);
  MESSAGE("one tank stopped at 2 tau: mean " << r.mean << " s, tail " << r.tail_left << " with " << r.tail_time << " s");
  CHECK(r.tail_left > 0.1);
  CHECK(r.tail_time == test::near(4.0 - 0.5 * r.dt).epsilon(0.01));
  CHECK(r.recovered == test::near(1.0).epsilon(1e-9));
  CHECK(r.mean == test::near(4.0).epsilon(0.01));
  // Backflow at the outlet (an outlet face with liquid coming in beside one going out) brings the
  // outlets' mix: a row of 4, the last cell's x_hi face out 1.5 m^3/s and its y_hi face in
  // 0.5 m^3/s from outside: the feed's 1 m^3/s takes 4 s in all, like the row without it would.
  Setup b(4, 1);
  for (int i = 0; i <= 3; ++i) b.s["Fx"].view()(i, 0) = 1.0;
  b.s["Fx"].view()(4, 0) = 1.5;
  b.s["Fy"].view()(3, 1) = -0.5;
  const ResidenceTime rb = residence_time(b.g, b.input());
  CHECK(rb.q_in == test::near(1.0).epsilon(1e-14));
  CHECK(rb.nominal == test::near(4.0).epsilon(1e-14));
  CHECK(rb.recovered == test::near(1.0).epsilon(1e-8));
  CHECK(rb.mean == test::near(4.0).epsilon(0.02));
  CHECK(rb.backflow == test::near(0.5).epsilon(1e-14));
  // A cell fed by backflow alone: (0,0) -> (1,0) -> out 1.5 m^3/s through x_hi, (1,1) takes 0.5
  // back in through x_hi and passes it down into (1,0). Its liquid is the outlets' mix, not fresh:
  // all three cells are downstream of the feed, mean 3 m^3 / 1 m^3/s = 3 s (fresh backflow would
  // dilute the tracer: steady c = 1, 2/3, 0 and a mean of 1.7 s).
  Setup c(2, 2);
  c.s["Fx"].view()(0, 0) = 1.0;
  c.s["Fx"].view()(1, 0) = 1.0;
  c.s["Fx"].view()(2, 0) = 1.5;
  c.s["Fx"].view()(2, 1) = -0.5;
  c.s["Fy"].view()(1, 1) = -0.5;
  ResidenceTimeInput ci = c.input();
  ci.min_fraction = 0.0;
  c.s["V"].view()(0, 1) = 0.0;  // (0, 1) holds no liquid
  const ResidenceTime rc = residence_time(c.g, ci);
  MESSAGE("backflow-fed cell: mean " << rc.mean << " s, reached " << rc.reached_volume << " m^3");
  CHECK(rc.reached_volume == test::near(3.0).epsilon(1e-14));
  CHECK(rc.mean == test::near(3.0).epsilon(1e-6));
}

TEST_CASE("mill.residence_time_projects_a_divergent_mean_flux") {
  // The row of 10 tanks with one face carrying 0.7 instead of 0.5 m^3/s (a window's mean over a
  // cell that filled): as given, the tracer's mass drifts with that divergence; projected, the
  // only divergence-free flux with the feed's 0.5 m^3/s is 0.5 everywhere: mean 20 s, all recovered.
  Setup a(10, 1);
  for (int i = 0; i <= 10; ++i) a.s["Fx"].view()(i, 0) = 0.5;
  a.s["Fx"].view()(5, 0) = 0.7;
  ResidenceTimeInput in = a.input();
  in.cfl = 0.1;
  const ResidenceTime p = residence_time(a.g, in);
  in.project = false;
  const ResidenceTime raw = residence_time(a.g, in);
  MESSAGE("projected: mean " << p.mean << " s, recovered " << p.recovered << ", divergence " << p.divergence_before << ", correction "
                             << p.correction << "; as given: mean " << raw.mean << " s, recovered " << raw.recovered);
  CHECK(p.projected);
  CHECK(p.projection_converged);
  CHECK(p.divergence_before == test::near(0.4 / 5.7).epsilon(1e-12));  // |+0.2| + |-0.2| over the faces' 10 x 0.5 + 0.7
  CHECK(p.recovered == test::near(1.0).epsilon(1e-8));
  CHECK(p.mean == test::near(20.0).epsilon(1e-6));
  CHECK(std::fabs(raw.mean - 20.0) > 0.3);
}

TEST_CASE("mill.residence_time_projects_the_outlets_flux") {
  // The row of 10 tanks whose outlet face carries 0.7 m^3/s against the feed's 0.5: the projection
  // takes the excess out through its Dirichlet outlet (psi = 0 there): 0.5 everywhere, 20 s.
  Setup a(10, 1);
  for (int i = 0; i <= 10; ++i) a.s["Fx"].view()(i, 0) = 0.5;
  a.s["Fx"].view()(10, 0) = 0.7;
  ResidenceTimeInput in = a.input();
  in.cfl = 0.1;
  const ResidenceTime p = residence_time(a.g, in);
  CHECK(p.projection_converged);
  CHECK(p.divergence_after < 1e-14);
  CHECK(p.correction == test::near(0.2 / 5.7).epsilon(1e-9));  // only the outlet face changes, by 0.2
  CHECK(p.mean == test::near(20.0).epsilon(1e-6));
}

TEST_CASE("mill.residence_time_projection_sends_nothing_in_through_a_closed_outlet_face") {
  // Two rows of 10 tanks, the lower fed 0.5 m^3/s and its outlet face carrying 0.7, the upper at
  // rest with its outlet face closed over the whole window (a one-way screen's valve: no flux
  // crossed it). The projection takes the lower row's excess out through its own outlet face;
  // the closed face is a wall for it, so no psi-driven flux enters there (with the closed face a
  // Dirichlet face like the open one, 0.058 m^3/s came back in through it and the mean rose from
  // 20 to 29.6 s: measured by undoing the wall).
  Setup a(10, 2);
  for (int i = 0; i <= 10; ++i) a.s["Fx"].view()(i, 0) = 0.5;
  a.s["Fx"].view()(10, 0) = 0.7;
  ResidenceTimeInput in = a.input();
  in.cfl = 0.1;
  const ResidenceTime p = residence_time(a.g, in);
  MESSAGE("backflow " << p.backflow << " m^3/s, correction " << p.correction << ", mean " << p.mean << " s");
  CHECK(p.projection_converged);
  CHECK(p.divergence_after < 1e-14);
  CHECK(p.backflow == 0.0);
  CHECK(p.recovered == test::near(1.0).epsilon(1e-6));
}
