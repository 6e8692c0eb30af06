#pragma once
// Running scenes from tests: a scene text plus overrides, run quietly to its end.

#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>
#include <map>
#include <string>
#include <vector>

#include "apps/driver.hpp"
#include "apps/models.hpp"

namespace slurry::test {

// A whole file as text ("" if it cannot be read).
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A fresh folder per test process: ctest runs test cases in parallel, and two cases of one file
// (or the Release and Sanitize suites) must never share one.
// They are removed when the process ends.
struct ScratchDirs {
  std::vector<std::filesystem::path> made;
  ~ScratchDirs() {
    std::error_code ec;
    for (const auto& p : made) std::filesystem::remove_all(p, ec);
  }
};
inline ScratchDirs& scratch_dirs() {
  static ScratchDirs dirs;
  return dirs;
}

inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("slurry_test_" + name + "_" + std::to_string(::getpid()));
  scratch_dirs().made.push_back(p);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

struct Ran {
  RunOutcome outcome;
  std::map<std::string, double> results;   // the model's end-of-run results
  std::map<std::string, double> initial;   // the same at t = 0
};

inline Ran run_text(const std::string& text, const std::vector<std::string>& sets, const std::string& out,
                    const std::string& restart = "") {
  Ran r;
  {
    LoadedScene probe = load_scene(parse_scene_text(text, "test.toml", sets));
    probe.model->initialise();
    probe.model->prepare();
    for (const auto& x : probe.model->results(0.0)) r.initial[x.name] = x.value;
  }
  LoadedScene l = load_scene(parse_scene_text(text, "test.toml", sets));
  RunOptions opt;
  opt.out_dir = out;
  opt.restart = restart;
  opt.quiet = true;
  r.outcome = run_scene(l, opt);
  for (const auto& x : l.model->results(r.outcome.t)) r.results[x.name] = x.value;
  return r;
}

// The same for a scene file.
inline Ran run_file(const std::string& file, const std::vector<std::string>& sets, const std::string& out,
                    const std::string& restart = "") {
  Ran r;
  {
    LoadedScene probe = load_scene_file(file, sets);
    probe.model->initialise();
    probe.model->prepare();
    for (const auto& x : probe.model->results(0.0)) r.initial[x.name] = x.value;
  }
  LoadedScene l = load_scene_file(file, sets);
  RunOptions opt;
  opt.out_dir = out;
  opt.restart = restart;
  opt.quiet = true;
  r.outcome = run_scene(l, opt);
  for (const auto& x : l.model->results(r.outcome.t)) r.results[x.name] = x.value;
  return r;
}

inline const char* advect_base = R"(
[scene]
model = "advect"
[grid]
n = [64, 64]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
[advect]
velocity = "translate"
u = [1.0, 0.5]
blob = { center = [0.5, 0.5], sigma = 0.12 }
square = { half_width = 0.0 }
[time]
t_end = 0.5
cfl = 0.4
)";

}  // namespace slurry::test
