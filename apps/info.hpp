#pragma once
#include <ostream>
#include <string>

namespace slurry {
// Prints what a snapshot or checkpoint holds: time, step, grid, and each field's shape, unit and
// range. Throws std::runtime_error on a file that is not a slurry output.
void print_info(const std::string& file, std::ostream& out, bool with_scene);
}  // namespace slurry
