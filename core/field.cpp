#include "core/field.hpp"

#include <cstdlib>
#include <new>
#include <stdexcept>

#include "core/parallel.hpp"

namespace slurry {

void* allocate_field_memory(std::size_t bytes) {
  // 64-byte alignment for vector loads. Transparent huge pages (madvise) were tried: they cut
  // page faults 10x once the kernel has free huge pages, but the first allocation of a process
  // could stall 300 ms in synchronous compaction on this kind of machine, so they are not used.
  void* p = nullptr;
  if (posix_memalign(&p, 64, bytes ? bytes : 64) != 0) throw std::bad_alloc();
  return p;
}

void free_field_memory(void* p) noexcept { std::free(p); }

Field::Field(std::string name, std::string unit, const Grid& grid)
    : name_(std::move(name)), unit_(std::move(unit)), ext_(Extents::of(grid)) {
  data_.resize(ext_.allocation());
  double* p = data_.data();
  parallel_for("field_zero", std::ptrdiff_t(data_.size()), [=](std::ptrdiff_t i) { p[i] = 0.0; });
}

Field& FieldStore::add(const std::string& name, const std::string& unit) {
  auto [it, inserted] = fields_.try_emplace(name, name, unit, grid_);
  if (!inserted) throw std::logic_error("field '" + name + "' added twice");
  return it->second;
}

Field& FieldStore::operator[](const std::string& name) {
  auto it = fields_.find(name);
  if (it == fields_.end()) throw std::out_of_range("no field '" + name + "' is switched on");
  return it->second;
}

const Field& FieldStore::operator[](const std::string& name) const {
  auto it = fields_.find(name);
  if (it == fields_.end()) throw std::out_of_range("no field '" + name + "' is switched on");
  return it->second;
}

void FieldStore::swap(const std::string& a, const std::string& b) { (*this)[a].swap_data((*this)[b]); }

std::vector<std::string> FieldStore::names() const {
  std::vector<std::string> out;
  for (const auto& [name, f] : fields_) out.push_back(name);
  return out;
}

std::size_t FieldStore::bytes() const {
  std::size_t b = 0;
  for (const auto& [name, f] : fields_) b += f.storage().size() * sizeof(double);
  return b;
}

}  // namespace slurry
