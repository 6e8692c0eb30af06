#pragma once
// Files are written under a temporary name in the same folder and renamed into place, so a run
// killed at any moment leaves either the old complete file or the new complete file, never half.

#include <string>

namespace slurry {

// The temporary name to write `path` under (same directory, so rename(2) is atomic).
std::string temporary_name(const std::string& path);
// fsync the temporary file, then rename it over `path`. Throws std::runtime_error on failure.
void commit_file(const std::string& temporary, const std::string& path);
void write_text_atomic(const std::string& path, const std::string& text);

}  // namespace slurry
