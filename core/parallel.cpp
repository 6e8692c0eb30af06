#include "core/parallel.hpp"

#include <tbb/global_control.h>

namespace slurry {

bool parallel_backend_is_tbb() {
#if defined(_PSTL_PAR_BACKEND_TBB)
  return true;
#else
  return false;
#endif
}

ThreadLimit::ThreadLimit(int threads)
    : control_(new tbb::global_control(tbb::global_control::max_allowed_parallelism,
                                       threads > 0 ? std::size_t(threads) : 1)) {}

ThreadLimit::~ThreadLimit() { delete static_cast<tbb::global_control*>(control_); }

int max_threads() {
  return int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

}  // namespace slurry
