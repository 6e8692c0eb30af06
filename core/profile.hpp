#pragma once
// An optional profile of a run (slurry run --profile): the inclusive wall time and the call count
// of every parallel launch (by the name parallel_for and parallel_reduce are given) and of the
// solvers' named regions (a pressure solve, a viscous solve). Off, a launch pays one branch on a
// global flag. Launches are issued from the one thread that steps the model, so the tables need
// no lock; names are string literals, compared by pointer first.

#include <chrono>
#include <string>
#include <vector>

namespace slurry::profile {

extern bool enabled;

struct Entry {
  const char* name;
  double seconds;   // inclusive
  long calls;
};

void record(const char* name, double seconds) noexcept;
// Every entry, slowest first.
std::vector<Entry> report();
void reset() noexcept;

class Scope {
 public:
  explicit Scope(const char* name) noexcept : name_(enabled ? name : nullptr) {
    if (name_) t0_ = std::chrono::steady_clock::now();
  }
  ~Scope() {
    if (name_) record(name_, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count());
  }
  Scope(const Scope&) = delete;
  Scope& operator=(const Scope&) = delete;

 private:
  const char* name_;
  std::chrono::steady_clock::time_point t0_{};
};

}  // namespace slurry::profile
