#pragma once
// A test that cannot check anything (more) on this machine says so instead of passing: it prints
// "SKIPPED: why" and returns, and the test's process exits 77 unless an assertion failed before
// (tests/test_main.cpp), which CTest reports as skipped (SKIP_RETURN_CODE in tests/CMakeLists.txt).
#include <doctest/doctest.h>

namespace slurry::test {
extern bool skipped;  // set by SLURRY_SKIP_IF; tests/test_main.cpp turns it into exit 77
}

#define SLURRY_SKIP_IF(condition, why) \
  do {                                 \
    if (condition) {                   \
      MESSAGE("SKIPPED: " << why);     \
      ::slurry::test::skipped = true;  \
      return;                          \
    }                                  \
  } while (0)
