#pragma once
// The one place where slurry launches parallel work (DESIGN §2).
//
// Every loop is a C++17 parallel algorithm, std::for_each(std::execution::par_unseq, ...), over a
// counting iterator that declares random_access_iterator_tag: libstdc++'s parallel algorithms
// silently run serially on iterators of a weaker category (std::views::iota's among them).
// libstdc++ maps par_unseq onto oneTBB (link TBB::tbb); `parallel_backend_is_tbb()` lets a test
// assert that. The same source compiles for a GPU with `nvc++ -stdpar=gpu`.
//
// Cell loops run in parallel over rows (j, k) with a contiguous, vectorisable inner loop in i.
// Ranges below `serial_threshold` cells run serially: a TBB launch costs microseconds, more than
// the work on a coarse multigrid level.
//
// Reductions are deterministic: the range is cut into a fixed number of blocks that does not
// depend on the thread count, each block is reduced in order, and the partial results are combined
// serially in block order. Results are therefore identical for any number of threads.

#include <algorithm>
#include <array>
#include <cstddef>
#include <execution>
#include <iterator>

#include "core/profile.hpp"

namespace slurry {

bool parallel_backend_is_tbb();

// Limits the worker threads of every parallel call while it lives (tbb::global_control).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  void* control_;
};
int max_threads();

class CountingIterator {
 public:
  using iterator_category = std::random_access_iterator_tag;
  using value_type = std::ptrdiff_t;
  using difference_type = std::ptrdiff_t;
  using pointer = const std::ptrdiff_t*;
  using reference = std::ptrdiff_t;

  CountingIterator() = default;
  explicit CountingIterator(std::ptrdiff_t v) : v_(v) {}
  reference operator*() const { return v_; }
  reference operator[](difference_type d) const { return v_ + d; }
  CountingIterator& operator++() { ++v_; return *this; }
  CountingIterator operator++(int) { auto t = *this; ++v_; return t; }
  CountingIterator& operator--() { --v_; return *this; }
  CountingIterator operator--(int) { auto t = *this; --v_; return t; }
  CountingIterator& operator+=(difference_type d) { v_ += d; return *this; }
  CountingIterator& operator-=(difference_type d) { v_ -= d; return *this; }
  friend CountingIterator operator+(CountingIterator a, difference_type d) { return a += d; }
  friend CountingIterator operator+(difference_type d, CountingIterator a) { return a += d; }
  friend CountingIterator operator-(CountingIterator a, difference_type d) { return a -= d; }
  friend difference_type operator-(CountingIterator a, CountingIterator b) { return a.v_ - b.v_; }
  friend bool operator==(CountingIterator a, CountingIterator b) { return a.v_ == b.v_; }
  friend bool operator!=(CountingIterator a, CountingIterator b) { return a.v_ != b.v_; }
  friend bool operator<(CountingIterator a, CountingIterator b) { return a.v_ < b.v_; }
  friend bool operator>(CountingIterator a, CountingIterator b) { return a.v_ > b.v_; }
  friend bool operator<=(CountingIterator a, CountingIterator b) { return a.v_ <= b.v_; }
  friend bool operator>=(CountingIterator a, CountingIterator b) { return a.v_ >= b.v_; }

 private:
  std::ptrdiff_t v_ = 0;
};

// A box of cell indices [lo, hi) in each direction (may include ghosts).
struct Box {
  std::array<int, 3> lo{0, 0, 0};
  std::array<int, 3> hi{1, 1, 1};
  std::ptrdiff_t size() const {
    std::ptrdiff_t s = 1;
    for (int d = 0; d < 3; ++d) s *= std::max(0, hi[d] - lo[d]);
    return s;
  }
};

// The interior cells of an extent n (a Grid's n): the box most kernels run over.
inline Box cell_box(const std::array<int, 3>& n) {
  Box b;
  b.hi = n;
  return b;
}

// The faces normal to direction d of an extent n: n[d] + 1 of them, stored on the low face of
// each cell (face fields are cell-shaped).
inline Box face_box(const std::array<int, 3>& n, int d) {
  Box b = cell_box(n);
  b.hi[d] += 1;
  return b;
}

inline constexpr std::ptrdiff_t serial_threshold = 4096;

// f(idx) for idx in [0, n). `name` labels the launch for profilers.
template <class F>
void parallel_for(const char* name, std::ptrdiff_t n, F f) {
  if (n <= 0) return;
  const profile::Scope scope(name);
  if (n < serial_threshold) {
    for (std::ptrdiff_t i = 0; i < n; ++i) f(i);
    return;
  }
  std::for_each(std::execution::par_unseq, CountingIterator(0), CountingIterator(n), f);
}

// f(i, j, k) for every cell of the box; rows in parallel, i innermost.
template <class F>
void parallel_for(const char* name, const Box& b, F f) {
  const int ni = b.hi[0] - b.lo[0], nj = b.hi[1] - b.lo[1], nk = b.hi[2] - b.lo[2];
  if (ni <= 0 || nj <= 0 || nk <= 0) return;
  const profile::Scope scope(name);
  const int i0 = b.lo[0], i1 = b.hi[0], j0 = b.lo[1], k0 = b.lo[2];
  auto row = [=](std::ptrdiff_t r) {
    const int j = j0 + int(r % nj), k = k0 + int(r / nj);
#pragma omp simd
    for (int i = i0; i < i1; ++i) f(i, j, k);
  };
  const std::ptrdiff_t rows = std::ptrdiff_t(nj) * nk;
  if (b.size() < serial_threshold) {
    for (std::ptrdiff_t r = 0; r < rows; ++r) row(r);
    return;
  }
  std::for_each(std::execution::par, CountingIterator(0), CountingIterator(rows), row);
}

inline constexpr int reduce_blocks = 64;

namespace detail {
// op-reduce f over [0, n) in `reduce_blocks` fixed blocks, the blocks in parallel.
template <class T, class Op, class F>
T blocked_reduce(std::ptrdiff_t n, T init, Op op, F f) {
  std::array<T, reduce_blocks> partial;
  partial.fill(init);
  T* out = partial.data();
  const std::ptrdiff_t per = (n + reduce_blocks - 1) / reduce_blocks;
  std::for_each(std::execution::par, CountingIterator(0), CountingIterator(reduce_blocks),
                [=](std::ptrdiff_t b) {
                  const std::ptrdiff_t first = b * per, last = std::min(n, first + per);
                  T acc = init;
                  for (std::ptrdiff_t i = first; i < last; ++i) acc = op(acc, f(i));
                  out[b] = acc;
                });
  T acc = init;
  for (const T& p : partial) acc = op(acc, p);
  return acc;
}

template <class T, class Op, class F>
T serial_reduce(std::ptrdiff_t n, T init, Op op, F f) {
  T acc = init;
  for (std::ptrdiff_t i = 0; i < n; ++i) acc = op(acc, f(i));
  return acc;
}
}  // namespace detail

// Deterministic reduction: op(acc, f(idx)) over [0, n) with blocks fixed independently of the
// thread count. T must be trivially copyable; op associative up to rounding, which is then fixed.
// Below the serial threshold the result is the plain left fold, also deterministic.
template <class T, class Op, class F>
T parallel_reduce(const char* name, std::ptrdiff_t n, T init, Op op, F f) {
  if (n <= 0) return init;
  const profile::Scope scope(name);
  if (n < serial_threshold) return detail::serial_reduce(n, init, op, f);
  return detail::blocked_reduce(n, init, op, f);
}

// Deterministic reduction over the cells of a box; f(i, j, k) -> T, rows are the unit of work.
template <class T, class Op, class F>
T parallel_reduce(const char* name, const Box& b, T init, Op op, F f) {
  const int ni = b.hi[0] - b.lo[0], nj = b.hi[1] - b.lo[1], nk = b.hi[2] - b.lo[2];
  if (ni <= 0 || nj <= 0 || nk <= 0) return init;
  const profile::Scope scope(name);
  const int i0 = b.lo[0], i1 = b.hi[0], j0 = b.lo[1], k0 = b.lo[2];
  const std::ptrdiff_t rows = std::ptrdiff_t(nj) * nk;
  auto row = [=](std::ptrdiff_t r) {
    const int j = j0 + int(r % nj), k = k0 + int(r / nj);
    T acc = init;
    for (int i = i0; i < i1; ++i) acc = op(acc, f(i, j, k));
    return acc;
  };
  if (b.size() < serial_threshold || rows < 2) return detail::serial_reduce(rows, init, op, row);
  return detail::blocked_reduce(rows, init, op, row);
}

}  // namespace slurry
