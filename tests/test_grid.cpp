#include <doctest/doctest.h>

#include "approx.hpp"

#include "core/grid.hpp"

using namespace slurry;

TEST_CASE("core.grid.cartesian_metric") {
  const Grid g2 = Grid::make(Geometry::cartesian2, {8, 4, 1}, {0, 0, 0}, {2, 1, 0}, 2);
  CHECK(g2.dim == 2);
  CHECK(g2.n[2] == 1);
  CHECK(g2.ghost_in(2) == 0);
  CHECK(g2.cell_volume(3, 2, 0) == test::near(0.25 * 0.25));
  CHECK(g2.face_area(0, 3, 2, 0) == test::near(0.25));  // dy x 1 m depth
  CHECK(g2.face_area(1, 3, 2, 0) == test::near(0.25));
  CHECK(g2.centre(0, 0) == test::near(0.125));
  CHECK(g2.centre(0, -1) == test::near(-0.125));  // ghost

  const Grid g3 = Grid::make(Geometry::cartesian3, {4, 5, 2}, {0, 0, 0}, {1, 1, 1}, 1);
  CHECK(g3.dim == 3);
  CHECK(g3.cell_volume(0, 0, 0) == test::near(0.25 * 0.2 * 0.5));
  CHECK(g3.face_area(0, 0, 0, 0) == test::near(0.2 * 0.5));
  CHECK(g3.face_area(1, 0, 0, 0) == test::near(0.25 * 0.5));
  CHECK(g3.face_area(2, 0, 0, 0) == test::near(0.25 * 0.2));
}

TEST_CASE("core.grid.axisymmetric_metric") {
  // r in [0.1, 0.5], z in [0, 2]: each cell is an annulus of the exact volume pi (r+^2 - r-^2) dz.
  const double r0 = 0.1, r1 = 0.5, H = 2.0;
  const int nr = 16, nz = 8;
  const Grid g = Grid::make(Geometry::axisymmetric, {nr, nz, 1}, {r0, 0, 0}, {r1, H, 0}, 2);
  const double dr = (r1 - r0) / nr, dz = H / nz;
  double total = 0;
  for (int i = 0; i < nr; ++i) {
    const double rm = r0 + i * dr, rp = rm + dr;
    CHECK(g.cell_volume(i, 3, 0) == test::near(pi * (rp * rp - rm * rm) * dz).epsilon(1e-14));
    CHECK(g.face_area(0, i, 3, 0) == test::near(2 * pi * rm * dz).epsilon(1e-14));  // cylinder
    CHECK(g.face_area(1, i, 3, 0) == test::near(pi * (rp * rp - rm * rm)).epsilon(1e-14));  // annulus
    for (int j = 0; j < nz; ++j) total += g.cell_volume(i, j, 0);
  }
  // The cells tile the hollow cylinder exactly.
  CHECK(total == test::near(pi * (r1 * r1 - r0 * r0) * H).epsilon(1e-13));
  // The outer cylindrical face of the last ring is the whole outer wall.
  double outer = 0;
  for (int j = 0; j < nz; ++j) outer += g.face_area(0, nr, j, 0);
  CHECK(outer == test::near(2 * pi * r1 * H).epsilon(1e-13));
  // On the axis the face area vanishes: nothing crosses r = 0.
  const Grid ga = Grid::make(Geometry::axisymmetric, {4, 4, 1}, {0, 0, 0}, {1, 1, 0}, 2);
  CHECK(ga.face_area(0, 0, 0, 0) == 0.0);
  // Geometric identity of the metric: A_r(i+1) - A_r(i) = V / r_c (the hoop term's weight).
  for (int i = 0; i < nr; ++i) {
    const double rc = g.centre(0, i);
    CHECK(g.face_area(0, i + 1, 0, 0) - g.face_area(0, i, 0, 0) ==
          test::near(g.cell_volume(i, 0, 0) / rc).epsilon(1e-12));
  }
}

TEST_CASE("core.grid.cell_index_runs_x_fastest") {
  // Per-cell arrays (solid masks) are laid out x fastest, then y, then z: every interior cell
  // gets its own slot 0 ... cells() - 1 in that order.
  const Grid g = Grid::make(Geometry::cartesian3, {3, 4, 2}, {0, 0, 0}, {3, 4, 2}, 1);
  std::size_t expect = 0;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 3; ++i) CHECK(g.cell_index(i, j, k) == expect++);
  CHECK(expect == g.cells());
}
