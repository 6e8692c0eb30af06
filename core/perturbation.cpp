#include "core/perturbation.hpp"

#include <cmath>

#include "core/parallel.hpp"

namespace slurry {

namespace {
// splitmix64's finaliser (Steele, Lea & Flood 2014): a bijective mix with full avalanche, so
// neighbouring counters give independent-looking values.
constexpr std::uint64_t mix(std::uint64_t z) noexcept {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
}  // namespace

double noise_value(std::uint64_t seed, int field, int i, int j, int k) noexcept {
  std::uint64_t h = mix(seed);
  h = mix(h ^ std::uint64_t(std::uint32_t(field)));
  h = mix(h ^ (std::uint64_t(std::uint32_t(i)) | (std::uint64_t(std::uint32_t(j)) << 32)));
  h = mix(h ^ std::uint64_t(std::uint32_t(k)));
  // The top 53 bits as a double in [0, 1), mapped to [-1, 1).
  return double(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

void apply_perturbation(View f, const Grid& g, const Perturbation& p, int field) {
  if (p.kind == Perturbation::Kind::none) return;
  const double A = p.amplitude, phase = p.phase;
  if (p.kind == Perturbation::Kind::noise) {
    const std::uint64_t seed = p.seed;
    parallel_for("perturb_noise", cell_box(g.n), [=](int i, int j, int k) { f(i, j, k) += A * noise_value(seed, field, i, j, k); });
    return;
  }
  double kx[3] = {0, 0, 0};
  for (int d = 0; d < g.dim; ++d) kx[d] = 2.0 * pi * p.wavenumber[std::size_t(d)] / (g.hi[d] - g.lo[d]);
  parallel_for("perturb_mode", cell_box(g.n), [=](int i, int j, int k) {
    double arg = phase + kx[0] * (g.centre(0, i) - g.lo[0]) + kx[1] * (g.centre(1, j) - g.lo[1]);
    if (g.dim == 3) arg += kx[2] * (g.centre(2, k) - g.lo[2]);
    f(i, j, k) += A * std::cos(arg);
  });
}

}  // namespace slurry
