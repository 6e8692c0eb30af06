// The tests' main: doctest's, but a run that skipped (SLURRY_SKIP_IF, tests/skip.hpp) and failed
// nothing exits 77, which CTest reports as skipped (SKIP_RETURN_CODE in tests/CMakeLists.txt). A
// failure before the skip keeps doctest's failing exit code: matching "SKIPPED" in the output
// instead, as until 2026-12-24, marked such a test skipped whatever had failed before it.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include "skip.hpp"

namespace slurry::test {
bool skipped = false;
}

int main(int argc, char** argv) {
  doctest::Context context(argc, argv);
  const int result = context.run();
  if (context.shouldExit() || result != 0) return result;
  return slurry::test::skipped ? 77 : 0;
}
