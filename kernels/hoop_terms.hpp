#pragma once
// The inertial terms of an axisymmetric flow with swirl that the finite-volume metric cannot
// carry (DESIGN §3): per unit mass [m/s^2], at radius r > 0 of the cell centre,
//   radial:     + u_theta^2 / r          (centripetal)
//   azimuthal:  - u_r u_theta / r        (Coriolis-type; conserves the angular momentum r u_theta)
// The viscous 1/r^2 terms are in kernels/viscous_kernels.hpp (hoop_coefficient).

namespace slurry::hoop {

inline double centripetal(double u_theta, double r) noexcept { return u_theta * u_theta / r; }
inline double coriolis(double u_r, double u_theta, double r) noexcept { return -u_r * u_theta / r; }

}  // namespace slurry::hoop
