#include <doctest/doctest.h>

#include "approx.hpp"

#include "core/boundary.hpp"

using namespace slurry;

namespace {

// A linear field u = a + b.x is reproduced exactly in the ghosts by Dirichlet data equal to its
// face value and by Neumann data equal to its outward gradient: the ghost formulas are exact
// for linear functions, hence second order.
double linear(const Grid& g, int i, int j, int k) {
  return 1.0 + 2.0 * g.centre(0, i) - 3.0 * g.centre(1, j) + (g.dim == 3 ? 0.5 * g.centre(2, k) : 0.0);
}

void fill_interior(View v, const Grid& g, double (*f)(const Grid&, int, int, int)) {
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) v(i, j, k) = f(g, i, j, k);
}

Grid grid2() { return Grid::make(Geometry::cartesian2, {6, 5, 1}, {0, 0, 0}, {1.2, 1.0, 0}, 2); }

}  // namespace

TEST_CASE("core.boundary.periodic") {
  const Grid g = grid2();
  FieldStore s(g);
  View v = s.add("q", "1").view();
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 6; ++i) v(i, j) = 10 * i + j;
  BoundarySet bc;  // periodic everywhere by default
  fill_ghosts(v, g, bc, FieldRole::scalar);
  CHECK(v(-1, 2) == v(5, 2));
  CHECK(v(-2, 2) == v(4, 2));
  CHECK(v(6, 2) == v(0, 2));
  CHECK(v(7, 2) == v(1, 2));
  CHECK(v(3, -1) == v(3, 4));
  CHECK(v(3, 6) == v(3, 1));
  // Corners wrap in both directions.
  CHECK(v(-1, -1) == v(5, 4));
  CHECK(v(7, 6) == v(1, 1));
}

Grid grid_of(Geometry geo) {
  return geo == Geometry::cartesian2 ? grid2()
                                     : Grid::make(Geometry::cartesian3, {4, 5, 3}, {0, 0, 0}, {1, 1, 0.6}, 2);
}

TEST_CASE("core.boundary.neumann_exact_for_linear") {
  for (Geometry geo : {Geometry::cartesian2, Geometry::cartesian3}) {
    const Grid g = grid_of(geo);
    FieldStore s(g);
    View v = s.add("q", "1").view();
    fill_interior(v, g, linear);
    BoundarySet bc;
    const double grad[3] = {2.0, -3.0, 0.5};
    for (int f = 0; f < 2 * g.dim; ++f) {
      bc.face[f].type = BcType::neumann;
      bc.face[f].value = face_is_high(f) ? grad[face_dir(f)] : -grad[face_dir(f)];  // outward
    }
    fill_ghosts(v, g, bc, FieldRole::scalar);
    // Every ghost, edges and corners included, is the linear function continued outside.
    const int gz = g.ghost_in(2);
    for (int k = -gz; k < g.n[2] + gz; ++k)
      for (int j = -2; j < g.n[1] + 2; ++j)
        for (int i = -2; i < g.n[0] + 2; ++i)
          CHECK(v(i, j, k) == doctest::Approx(linear(g, i, j, k)).epsilon(1e-12));  // absolute: the field is O(1), zero inside
  }
}

TEST_CASE("core.boundary.dirichlet_exact_for_linear") {
  // u = 1 + 2 x_d, linear across the faces normal to d; Dirichlet data is its face value there,
  // zero-gradient Neumann on the other faces.
  for (Geometry geo : {Geometry::cartesian2, Geometry::cartesian3}) {
    const Grid g = grid_of(geo);
    for (int d = 0; d < g.dim; ++d) {
      FieldStore s(g);
      View w = s.add("q", "1").view();
      for (int k = 0; k < g.n[2]; ++k)
        for (int j = 0; j < g.n[1]; ++j)
          for (int i = 0; i < g.n[0]; ++i) {
            const int idx[3] = {i, j, k};
            w(i, j, k) = 1.0 + 2.0 * g.centre(d, idx[d]);
          }
      BoundarySet bc;
      for (int dd = 0; dd < g.dim; ++dd)
        bc.face[2 * dd].type = bc.face[2 * dd + 1].type = dd == d ? BcType::dirichlet : BcType::neumann;
      bc.face[2 * d].value = 1.0 + 2.0 * g.lo[d];
      bc.face[2 * d + 1].value = 1.0 + 2.0 * g.hi[d];
      fill_ghosts(w, g, bc, FieldRole::scalar);
      for (int m = 1; m <= 2; ++m) {
        std::array<int, 3> lo{1, 1, g.dim == 3 ? 1 : 0}, hi = lo;
        lo[d] = -m;
        hi[d] = g.n[d] - 1 + m;
        CHECK(w(lo[0], lo[1], lo[2]) == test::near(1.0 + 2.0 * g.centre(d, -m)));
        CHECK(w(hi[0], hi[1], hi[2]) == test::near(1.0 + 2.0 * g.centre(d, g.n[d] - 1 + m)));
      }
    }
  }
}

TEST_CASE("core.boundary.walls_by_role") {
  const Grid g = grid2();
  FieldStore s(g);
  View u = s.add("u", "m/s").view(), w = s.add("v", "m/s").view(), q = s.add("q", "1").view();
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 6; ++i) {
      u(i, j) = 1.0 + i + 0.1 * j;
      w(i, j) = 2.0 + i - 0.2 * j;
      q(i, j) = 3.0 + i * j;
    }
  BoundarySet bc;
  bc.face[y_lo].type = BcType::no_slip;
  bc.face[y_hi].type = BcType::no_slip;
  bc.face[y_hi].velocity = {1.5, 0.0, 0.0};  // moving lid
  bc.face[x_lo].type = BcType::free_slip;
  bc.face[x_hi].type = BcType::free_slip;
  fill_ghosts(u, g, bc, FieldRole::velocity_x);
  fill_ghosts(w, g, bc, FieldRole::velocity_y);
  fill_ghosts(q, g, bc, FieldRole::scalar);
  // no-slip bottom: both components vanish on the face (odd reflection)
  CHECK(u(2, -1) == test::near(-u(2, 0)));
  CHECK(w(2, -1) == test::near(-w(2, 0)));
  CHECK(u(2, -2) == test::near(-u(2, 1)));
  // lid: the tangential component takes the wall velocity, the normal one vanishes
  CHECK(0.5 * (u(2, 5) + u(2, 4)) == test::near(1.5));
  CHECK(0.5 * (w(2, 5) + w(2, 4)) == doctest::Approx(0.0));
  // free slip on x: normal u odd, tangential v even
  CHECK(u(-1, 2) == test::near(-u(0, 2)));
  CHECK(w(-1, 2) == test::near(w(0, 2)));
  CHECK(u(6, 2) == test::near(-u(5, 2)));
  CHECK(w(7, 2) == test::near(w(4, 2)));
  // scalars see zero gradient at walls
  CHECK(q(2, -1) == q(2, 0));
  CHECK(q(-2, 3) == q(1, 3));
}

TEST_CASE("core.boundary.inflow_outflow_axis") {
  const Grid g = Grid::make(Geometry::axisymmetric, {6, 5, 1}, {0, 0, 0}, {1, 1, 0}, 2);
  FieldStore s(g);
  View ur = s.add("ur", "m/s").view(), uz = s.add("uz", "m/s").view(), ut = s.add("ut", "m/s").view(),
       q = s.add("q", "1").view();
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 6; ++i) {
      ur(i, j) = 0.1 * (i + 1);
      uz(i, j) = 1.0 + j;
      ut(i, j) = 0.3 * (i + 1);
      q(i, j) = 5.0 + i + j;
    }
  BoundarySet bc;
  bc.face[x_lo].type = BcType::axis;
  bc.face[x_hi].type = BcType::no_slip;
  bc.face[y_lo].type = BcType::inflow;
  bc.face[y_lo].value = 0.25;
  bc.face[y_lo].velocity = {0.0, 2.0, 0.0};
  bc.face[y_hi].type = BcType::outflow;
  fill_ghosts(ur, g, bc, FieldRole::velocity_x);
  fill_ghosts(uz, g, bc, FieldRole::velocity_y);
  fill_ghosts(ut, g, bc, FieldRole::swirl);
  fill_ghosts(q, g, bc, FieldRole::scalar);
  // axis: radial and swirl velocity vanish, axial velocity and scalars are even
  CHECK(ur(-1, 2) == test::near(-ur(0, 2)));
  CHECK(ut(-1, 2) == test::near(-ut(0, 2)));
  CHECK(uz(-1, 2) == uz(0, 2));
  CHECK(q(-2, 2) == q(1, 2));
  // inflow: face values are the inflow data
  CHECK(0.5 * (uz(3, -1) + uz(3, 0)) == test::near(2.0));
  CHECK(0.5 * (ur(3, -1) + ur(3, 0)) == doctest::Approx(0.0));
  CHECK(q(3, -1) == 0.25);  // an advected scalar's upwind state: the inflow value in every ghost
  CHECK(q(3, -2) == 0.25);
  // outflow: zero gradient for everything
  CHECK(uz(3, 5) == uz(3, 4));
  CHECK(uz(3, 6) == uz(3, 3));
  CHECK(q(3, 5) == q(3, 4));
  CHECK(bc_from_name("free_slip") == BcType::free_slip);
  CHECK_FALSE(bc_from_name("freeslip").has_value());
}

TEST_CASE("core.boundary.spinning_walls_turn_at_omega_r") {
  // A container turning as a whole at omega: its bottom (a z face) moves at omega r of each
  // column, its cylinder (r = R) at omega R; the in-plane components stay at rest. The face value
  // (mean of ghost and mirror) is the wall's.
  const double omega = 3.0, R = 1.2;
  const Grid g = Grid::make(Geometry::axisymmetric, {6, 5, 1}, {0, 0, 0}, {R, 1, 0}, 2);
  FieldStore s(g);
  View ur = s.add("ur", "m/s").view(), ut = s.add("ut", "m/s").view();
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 6; ++i) {
      ur(i, j) = 0.1 * (i + 1) + j;
      ut(i, j) = 0.3 * (i + 1) - 0.2 * j;
    }
  BoundarySet bc;
  bc.face[x_lo].type = BcType::axis;
  for (int f : {x_hi, y_lo, y_hi}) {
    bc.face[f].type = BcType::no_slip;
    bc.face[f].omega = omega;
  }
  bc.face[y_hi].velocity = {0, 0, 0.5};  // a lid also sliding: velocity[2] adds to omega r
  fill_ghosts(ur, g, bc, FieldRole::velocity_x);
  fill_ghosts(ut, g, bc, FieldRole::swirl);
  for (int i = 0; i < 6; ++i) {
    const double r = g.centre(0, i);
    CHECK(0.5 * (ut(i, -1) + ut(i, 0)) == test::near(omega * r));
    CHECK(0.5 * (ut(i, -2) + ut(i, 1)) == test::near(omega * r));
    CHECK(0.5 * (ut(i, 5) + ut(i, 4)) == test::near(omega * r + 0.5));
    CHECK(0.5 * (ur(i, -1) + ur(i, 0)) == doctest::Approx(0.0));
  }
  for (int j = 0; j < 5; ++j) {
    CHECK(0.5 * (ut(6, j) + ut(5, j)) == test::near(omega * R));
    CHECK(0.5 * (ur(6, j) + ur(5, j)) == doctest::Approx(0.0));
  }
  CHECK(wall_swirl(bc.face[y_hi], 0.4) == test::near(0.5 + omega * 0.4));
}
