#pragma once
// Seeded initial perturbations (scene keys perturb.*): a defined start for stability studies, the
// chute's interfacial waves or Taylor vortices. Added to a field after the model's initial state
// and before its start-up (the incompressible models project afterwards, so a velocity
// perturbation loses its divergent part there).
//
//   noise: a uniform random value in [-A, A] per cell, from a counter-based hash of (seed, field,
//          cell): the same for any thread count and any order of evaluation.
//   mode:  A cos(2 pi sum_d k_d (x_d - lo_d) / L_d + phase): k_d whole waves across the domain
//          in direction d (so it is periodic where the domain is).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/field.hpp"
#include "core/grid.hpp"

namespace slurry {

struct Perturbation {
  enum class Kind { none, noise, mode };
  Kind kind = Kind::none;
  std::vector<std::string> fields;      // which fields get it
  double amplitude = 0.0;               // [the field's unit]
  std::uint64_t seed = 1;               // noise
  std::array<int, 3> wavenumber{0, 0, 0};  // mode: waves across the domain per direction
  double phase = 0.0;                   // mode [rad]
};

// The noise value in [-1, 1) of cell (i, j, k) of field number `field` (splitmix64 of the three).
double noise_value(std::uint64_t seed, int field, int i, int j, int k) noexcept;

// Adds the perturbation to the interior of f; `field` numbers the field within p.fields, so each
// field gets its own noise.
void apply_perturbation(View f, const Grid& g, const Perturbation& p, int field);

}  // namespace slurry
