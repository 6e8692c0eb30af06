#include <doctest/doctest.h>

#include <stdexcept>
#include <type_traits>

#include "core/field.hpp"

using namespace slurry;

TEST_CASE("core.field.views_and_layout") {
  static_assert(std::is_trivially_copyable_v<View>);
  static_assert(std::is_trivially_copyable_v<ConstView>);
  const Grid g = Grid::make(Geometry::cartesian2, {5, 3, 1}, {0, 0, 0}, {1, 1, 0}, 2);
  FieldStore store(g);
  Field& f = store.add("p", "Pa");
  CHECK(f.unit() == "Pa");
  // 2-D: ghosts in x and y only, none in z.
  CHECK(f.storage().size() == std::size_t((5 + 4) * (3 + 4)));
  const View v = f.view();
  CHECK(v.ext.sy == 9);
  // The view addresses interior (0,0); ghosts are negative indices; x is contiguous.
  v(0, 0) = 1.0;
  v(-2, -2) = 2.0;
  v(6, 4) = 3.0;
  CHECK(f.storage()[2 + 2 * 9] == 1.0);
  CHECK(f.storage()[0] == 2.0);
  CHECK(f.storage().back() == 3.0);
  CHECK(&v(1, 0) - &v(0, 0) == 1);
  CHECK(&v(0, 1) - &v(0, 0) == 9);
  const ConstView c = v;  // mutable view reads as const
  CHECK(c(0, 0) == 1.0);
}

TEST_CASE("core.field.store_allocates_only_what_is_added") {
  const Grid g = Grid::make(Geometry::cartesian3, {4, 4, 4}, {0, 0, 0}, {1, 1, 1}, 1);
  FieldStore store(g);
  CHECK(store.bytes() == 0);
  store.add("a", "1");
  CHECK(store.bytes() == 6 * 6 * 6 * sizeof(double));
  CHECK(store.has("a"));
  CHECK_FALSE(store.has("b"));
  CHECK_THROWS_AS(store["b"], std::out_of_range);
  CHECK_THROWS_AS(store.add("a", "1"), std::logic_error);
  store.add("b", "1");
  store["a"].view()(1, 1, 1) = 7.0;
  const double* before = store["a"].storage().data();
  store.swap("a", "b");
  CHECK(store["b"].view()(1, 1, 1) == 7.0);
  CHECK(store["b"].storage().data() == before);  // storage moved, not copied
  CHECK(store.names() == std::vector<std::string>{"a", "b"});
}
