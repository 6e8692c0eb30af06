#include "core/profile.hpp"

#include <algorithm>
#include <array>
#include <cstring>

namespace slurry::profile {

bool enabled = false;

namespace {
constexpr std::size_t capacity = 512;
std::array<Entry, capacity> table{};
std::size_t used = 0;
}  // namespace

void record(const char* name, double seconds) noexcept {
  for (std::size_t e = 0; e < used; ++e)
    if (table[e].name == name || std::strcmp(table[e].name, name) == 0) {
      table[e].seconds += seconds;
      ++table[e].calls;
      return;
    }
  if (used < capacity) table[used++] = Entry{name, seconds, 1};
}

std::vector<Entry> report() {
  std::vector<Entry> out(table.begin(), table.begin() + std::ptrdiff_t(used));
  std::sort(out.begin(), out.end(), [](const Entry& a, const Entry& b) { return a.seconds > b.seconds; });
  return out;
}

void reset() noexcept { used = 0; }

}  // namespace slurry::profile
