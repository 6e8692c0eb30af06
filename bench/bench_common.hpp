#pragma once
// What every benchmark writes beside its numbers: the machine, compiler and library versions,
// and the thread count; and a timer that takes the best of repeated runs after a warm-up.

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include <tbb/version.h>

namespace slurry::bench {

inline std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      auto s = line.substr(line.find(':') + 2);
      std::replace(s.begin(), s.end(), ',', ' ');
      return s;
    }
  return "unknown";
}

inline std::string compiler() {
#if defined(__clang__)
  return std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  return "g++ " + std::to_string(__GNUC__) + "." + std::to_string(__GNUC_MINOR__) + "." +
         std::to_string(__GNUC_PATCHLEVEL__);
#else
  return "unknown";
#endif
}

inline std::string tbb_version() {
  return std::to_string(TBB_VERSION_MAJOR) + "." + std::to_string(TBB_VERSION_MINOR);
}

// Best wall time of `reps` runs of f after one warm-up run [s].
template <class F>
double best_time(int reps, F f) {
  f();
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

// Draws the chart of a CSV with bench/SCRIPT next to it (FILE.png); reports when it cannot.
inline void draw_chart(const std::string& script, const std::string& csv) {
  const std::string cmd = "/usr/bin/python3 " + std::string(SLURRY_SOURCE_DIR) + "/bench/" + script + " " + csv;
  if (std::system(cmd.c_str()) != 0)
    std::fprintf(stderr, "bench: could not draw the chart (%s); the CSV is complete\n", cmd.c_str());
}

}  // namespace slurry::bench
