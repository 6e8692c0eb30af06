#pragma once
namespace slurry {
inline constexpr const char* slurry_version = "0.1.0";
}
