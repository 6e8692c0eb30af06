#pragma once
// The passive-scalar scene: a smooth Gaussian blob and a square advected by a prescribed,
// discretely divergence-free velocity. It exercises the whole foundation (scene, fields, ghosts,
// parallel kernels, output, restart, blow-up detection) and is the first verification case:
//
//   translate  u = const; on a periodic box the exact solution is the initial field shifted by
//              u t, so the error is known at every time.
//   vortex     LeVeque's (1996) reversing single vortex, from the stream function
//                psi = U0 (Ly / pi) sin^2(pi xi) sin^2(pi eta) cos(pi t / T),
//              xi, eta the coordinates scaled to the box; the blob is stretched into a spiral
//              and returns to its initial shape at t = T, where the error is known.
//
// Face velocities are differences of psi at cell corners, so sum_faces A U = 0 to round-off
// and the scheme's maximum principle holds.

#include <memory>

#include "apps/model.hpp"
#include "core/scene.hpp"

namespace slurry {

Schema advect_schema();
std::unique_ptr<Model> make_advect(Scene& scene);

}  // namespace slurry
