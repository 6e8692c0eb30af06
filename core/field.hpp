#pragma once
// Field storage: one flat contiguous array per scalar quantity (structure of arrays), with
// ghost layers, and the trivially copyable views that kernels capture by value.
//
// Layout: x fastest, then y, then z; ghosts on every active side. A 2-D field carries no ghost
// planes in z, so a 2-D scene never pays for 3-D. The view's base pointer addresses interior
// cell (0, 0, 0): ghost cells are reached with negative or >= n indices.

#include <cassert>
#include <cstddef>
#include <map>
#include <memory>
#include <utility>
#include <string>
#include <type_traits>
#include <vector>

#include "core/grid.hpp"

namespace slurry {

struct Extents {
  std::array<int, 3> n{1, 1, 1};   // interior cells
  std::array<int, 3> g{0, 0, 0};   // ghost width per direction
  std::ptrdiff_t sy = 0, sz = 0;   // strides in y and z (x stride is 1)

  static Extents of(const Grid& grid) {
    Extents e;
    for (int d = 0; d < 3; ++d) {
      e.n[d] = grid.n[d];
      e.g[d] = grid.ghost_in(d);
    }
    e.sy = e.n[0] + 2 * e.g[0];
    e.sz = e.sy * (e.n[1] + 2 * e.g[1]);
    return e;
  }
  std::size_t allocation() const { return std::size_t(sz) * (n[2] + 2 * g[2]); }
  std::ptrdiff_t offset(int i, int j, int k) const { return i + j * sy + k * sz; }
  std::ptrdiff_t origin() const { return g[0] + g[1] * sy + g[2] * sz; }
  bool contains(int i, int j, int k) const {
    return i >= -g[0] && i < n[0] + g[0] && j >= -g[1] && j < n[1] + g[1] && k >= -g[2] &&
           k < n[2] + g[2];
  }
};

template <class T>
struct BasicView {
  T* p = nullptr;   // interior cell (0, 0, 0)
  Extents ext;

  T& operator()(int i, int j, int k = 0) const {
#ifdef SLURRY_BOUNDS_CHECK
    assert(ext.contains(i, j, k));
#endif
    return p[ext.offset(i, j, k)];
  }
  T& at_offset(std::ptrdiff_t off) const { return p[off]; }
  // A mutable view reads as a const one.
  operator BasicView<const T>() const { return BasicView<const T>{p, ext}; }
};

using View = BasicView<double>;
using ConstView = BasicView<const double>;
static_assert(std::is_trivially_copyable_v<View>, "kernels capture views by value");
static_assert(std::is_trivially_copyable_v<ConstView>, "kernels capture views by value");

// Field memory, 64-byte aligned.
void* allocate_field_memory(std::size_t bytes);
void free_field_memory(void* p) noexcept;

// Allocates without value-initialising, so that a field's pages are first touched (and zeroed)
// by a parallel loop: the page faults of a large allocation are then shared by the threads, and
// on a NUMA machine the pages land near the threads that use them.
template <class T>
struct FirstTouchAllocator {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = FirstTouchAllocator<U>;
  };
  FirstTouchAllocator() = default;
  template <class U>
  FirstTouchAllocator(const FirstTouchAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(allocate_field_memory(n * sizeof(T))); }
  void deallocate(T* p, std::size_t) noexcept { free_field_memory(p); }
  template <class U>
  bool operator==(const FirstTouchAllocator<U>&) const noexcept { return true; }
  template <class U>
  bool operator!=(const FirstTouchAllocator<U>&) const noexcept { return false; }
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;  // default-initialise: no write
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

using Storage = std::vector<double, FirstTouchAllocator<double>>;

// A named scalar field that owns its memory (zero-initialised in parallel).
class Field {
 public:
  Field(std::string name, std::string unit, const Grid& grid);

  const std::string& name() const { return name_; }
  const std::string& unit() const { return unit_; }
  const Extents& extents() const { return ext_; }
  View view() { return View{data_.data() + ext_.origin(), ext_}; }
  ConstView view() const { return ConstView{data_.data() + ext_.origin(), ext_}; }
  ConstView cview() const { return view(); }
  Storage& storage() { return data_; }
  const Storage& storage() const { return data_; }
  void swap_data(Field& other) { data_.swap(other.data_); }

 private:
  std::string name_, unit_;
  Extents ext_;
  Storage data_;
};

// The fields a scene switched on. Only what is added here is allocated.
class FieldStore {
 public:
  explicit FieldStore(const Grid& grid) : grid_(grid) {}

  Field& add(const std::string& name, const std::string& unit);
  bool has(const std::string& name) const { return fields_.count(name) != 0; }
  Field& operator[](const std::string& name);
  const Field& operator[](const std::string& name) const;
  // Exchange the storage of two fields (double buffering without copies).
  void swap(const std::string& a, const std::string& b);
  std::vector<std::string> names() const;
  const Grid& grid() const { return grid_; }
  std::size_t bytes() const;

 private:
  Grid grid_;
  std::map<std::string, Field> fields_;
};

}  // namespace slurry
