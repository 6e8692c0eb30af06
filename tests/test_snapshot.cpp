#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "core/snapshot.hpp"

using namespace slurry;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slurry_test_snapshot_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void fill(FieldStore& s, const std::string& name, double seed) {
  const Grid& g = s.grid();
  View v = s[name].view();
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) v(i, j, k) = std::sin(seed + 0.37 * i + 1.3 * j + 2.1 * k) / 3.0;
}

}  // namespace

TEST_CASE("io.snapshot.round_trip") {
  const fs::path dir = scratch("round_trip");
  for (Geometry geo : {Geometry::cartesian2, Geometry::cartesian3, Geometry::axisymmetric}) {
    const Grid g = Grid::make(geo, {7, 5, 3}, {0.0, -1.0, 2.0}, {0.7, 1.0, 2.3}, 2);
    FieldStore s(g);
    s.add("p", "Pa");
    s.add("alpha", "1");
    fill(s, "p", 0.1);
    fill(s, "alpha", 0.7);
    SnapshotMeta meta;
    meta.kind = "checkpoint";
    meta.model = "test";
    meta.time = 1.0 / 3.0;
    meta.step = 12345678901LL;
    meta.scene_toml = "[scene]\nmodel = \"test\"\n# a long comment " + std::string(5000, 'x') + "\n";
    meta.ints["next_output"] = 7;
    meta.reals["dt_last"] = 1e-7;
    const std::string file = (dir / (std::string(geometry_name(geo)) + ".h5")).string();
    write_snapshot(file, s, {"p", "alpha"}, meta);

    const Snapshot r = read_snapshot(file);
    CHECK(r.meta.kind == "checkpoint");
    CHECK(r.meta.model == "test");
    CHECK(r.meta.time == meta.time);
    CHECK(r.meta.step == meta.step);
    CHECK(r.meta.scene_toml == meta.scene_toml);
    CHECK(r.meta.ints.at("next_output") == 7);
    CHECK(r.meta.reals.at("dt_last") == 1e-7);
    CHECK(r.grid.geometry == geo);
    CHECK(r.grid.n == g.n);
    CHECK(r.grid.lo == g.lo);
    CHECK(r.grid.hi == g.hi);
    REQUIRE(r.fields.count("p") == 1);
    CHECK(r.fields.at("p").unit == "Pa");
    CHECK(r.fields.at("p").shape.size() == std::size_t(g.dim));
    CHECK(r.fields.at("p").shape.back() == 7);  // x fastest

    // Loading into a fresh store restores every bit.
    FieldStore back(g);
    back.add("p", "Pa");
    load_field(r, "p", back["p"]);
    const ConstView a = s["p"].view(), b = back["p"].view();
    bool same = true;
    for (int k = 0; k < g.n[2]; ++k)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i) same = same && a(i, j, k) == b(i, j, k);
    CHECK(same);
    CHECK_THROWS_AS(load_field(r, "missing", back["p"]), std::runtime_error);
  }
  // No temporary file is left behind.
  for (const auto& e : fs::directory_iterator(dir)) CHECK(e.path().extension() == ".h5");
}

TEST_CASE("io.snapshot.bad_files_are_reported") {
  const fs::path dir = scratch("bad");
  const std::string text = (dir / "text.h5").string();
  std::ofstream(text) << "not hdf5 at all";
  CHECK_THROWS_WITH_AS(read_snapshot(text), doctest::Contains("not an HDF5 file"), std::runtime_error);
  CHECK_THROWS_AS(read_snapshot((dir / "missing.h5").string()), std::runtime_error);
  // A truncated copy of a good file (as a killed writer without the rename would leave).
  const Grid g = Grid::make(Geometry::cartesian2, {64, 64, 1}, {0, 0, 0}, {1, 1, 0}, 2);
  FieldStore s(g);
  s.add("q", "1");
  const std::string good = (dir / "good.h5").string();
  write_snapshot(good, s, {"q"}, SnapshotMeta{});
  const auto size = fs::file_size(good);
  fs::copy_file(good, dir / "cut.h5");
  fs::resize_file(dir / "cut.h5", size / 2);
  CHECK_THROWS_AS(read_snapshot((dir / "cut.h5").string()), std::runtime_error);
  // Writing into a folder that does not exist fails loudly.
  CHECK_THROWS_AS(write_snapshot((dir / "no" / "such" / "x.h5").string(), s, {"q"}, SnapshotMeta{}),
                  std::runtime_error);
}

TEST_CASE("io.xdmf.references_every_snapshot") {
  const fs::path dir = scratch("xdmf");
  const Grid g = Grid::make(Geometry::cartesian3, {4, 3, 2}, {0, 0, 0}, {1, 1, 1}, 1);
  const std::vector<XdmfArray> arrays = {{"c", "1"}, {"p", "Pa"}, {"velocity", "m/s", true}};
  write_xdmf((dir / "a.xmf").string(), g, {{"s0.h5", 0.0, arrays}, {"s1.h5", 0.5, arrays}});
  std::ifstream in(dir / "a.xmf");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string x = ss.str();
  CHECK(x.find("CollectionType=\"Temporal\"") != std::string::npos);
  CHECK(x.find("<Time Value=\"0.5\"/>") != std::string::npos);
  CHECK(x.find("3DCoRectMesh\" Dimensions=\"3 4 5\"") != std::string::npos);  // nodes, z y x
  CHECK(x.find("Dimensions=\"2 3 4\">s1.h5:/fields/p</DataItem>") != std::string::npos);
  CHECK(x.find("Name=\"p [Pa]\"") != std::string::npos);
  CHECK(x.find("AttributeType=\"Vector\"") != std::string::npos);
  CHECK(x.find("Dimensions=\"2 3 4 3\">s1.h5:/vectors/velocity</DataItem>") != std::string::npos);
  CHECK(x.find("Name=\"time [s]\" AttributeType=\"Scalar\" Center=\"Grid\"") != std::string::npos);
  // 2-D: one cell layer of a 3-D mesh, in x-y (the full layout is checked by core.xdmf_layout).
  const Grid g2 = Grid::make(Geometry::cartesian2, {4, 3, 1}, {0, 0, 0}, {1, 1, 0}, 1);
  write_xdmf((dir / "b.xmf").string(), g2, {{"s0.h5", 0.0, {{"c", "1"}}}});
  std::ifstream in2(dir / "b.xmf");
  std::stringstream ss2;
  ss2 << in2.rdbuf();
  CHECK(ss2.str().find("3DCoRectMesh\" Dimensions=\"2 4 5\"") != std::string::npos);
  CHECK(ss2.str().find("Dimensions=\"1 3 4\">s0.h5:/fields/c</DataItem>") != std::string::npos);
  CHECK(ss2.str().find("2DCoRectMesh") == std::string::npos);
}
