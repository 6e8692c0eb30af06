#pragma once
// Relative closeness at every magnitude. doctest::Approx(v).epsilon(e) passes when
// |x - v| < e (1 + max(|x|, |v|)): for values far below 1 that is an absolute tolerance e, and a
// check such as a torque of 7e-5 N m "to 1e-4" or a granular temperature of 1e-5 "to 2e-3" cannot
// fail. near(v).epsilon(e) passes when |x - v| < e max(|x|, |v|) (and when x == v == 0). A check
// whose tolerance is meant absolute keeps doctest::Approx, said at the check.
#include <doctest/doctest.h>

#include <limits>

namespace slurry::test {

inline doctest::Approx near(double v) { return doctest::Approx(v).scale(std::numeric_limits<double>::min()); }

}  // namespace slurry::test
