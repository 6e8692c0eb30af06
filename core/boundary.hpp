#pragma once
// Boundary conditions by ghost filling (DESIGN §2): kernels read ghosts and never branch on a
// boundary; one function fills them before a kernel runs. It is also the seam where halo exchange
// with MPI neighbours will go.
//
// A ghost at distance (m - 1/2) h outside a face mirrors the interior cell at (m - 1/2) h inside:
//   Dirichlet value v : u_ghost = 2 v - u_mirror            (odd reflection about v)
//   Neumann  gradient q (outward normal derivative): u_ghost = u_mirror + (2m - 1) h q
// so the face value is second-order accurate. What each physical type means depends on what the
// field is (its role): a velocity component normal or tangential to the face, or a scalar.
//
//   type       scalar                 normal velocity         tangential velocity
//   periodic   copy from opposite     copy                    copy
//   dirichlet  value                  velocity[d]             velocity[d]
//   neumann    gradient = value       gradient = value        gradient = value
//   no_slip    zero gradient          0                       wall velocity[d] (swirl: velocity[2] + omega r)
//   free_slip  zero gradient          0                       zero gradient
//   axis       zero gradient          0                       0 (swirl) / zero gradient (axial)
//   inflow     value (in every ghost)  velocity[d] (profile)   velocity[d] (profile)
//   outflow    zero gradient          zero gradient           zero gradient

#include <array>
#include <optional>
#include <string>

#include "core/field.hpp"
#include "core/grid.hpp"

namespace slurry {

enum class BcType { periodic, dirichlet, neumann, no_slip, free_slip, axis, inflow, outflow };

// Faces in the order x_lo, x_hi, y_lo, y_hi, z_lo, z_hi.
enum Face : int { x_lo = 0, x_hi, y_lo, y_hi, z_lo, z_hi };
inline int face_dir(int face) { return face / 2; }
inline bool face_is_high(int face) { return face % 2 == 1; }
const char* face_name(int face);

const char* bc_name(BcType t);
std::optional<BcType> bc_from_name(const std::string& s);

// The shape of an inflow velocity across its face. `velocity` is the mean over the face either way
// (the flow rate is velocity . n times the face's area).
//   uniform:   velocity everywhere on the face
//   parabolic: the fully developed laminar profile between the face's walls: 6 s (1 - s) across a
//              planar channel (s in [0, 1] across the face), Hagen-Poiseuille 2 (1 - r^2/R^2) on an
//              axisymmetric face normal to z that reaches the axis, the annular Poiseuille profile
//              on one that does not; in 3-D the product of the planar shapes in the two transverse
//              directions (a rectangular duct's profile only approximately).
enum class InflowProfile { uniform, parabolic };

struct FaceBc {
  BcType type = BcType::periodic;
  double value = 0.0;                      // scalar Dirichlet/inflow value or Neumann gradient
  std::array<double, 3> velocity{0, 0, 0}; // wall or inflow velocity [m/s] (inflow: the face mean)
  InflowProfile profile = InflowProfile::uniform;
  // A no-slip wall of an axisymmetric grid spinning about the axis [rad/s]: its swirl velocity is
  // velocity[2] + omega r at each point of the face (a turning bottom or lid: omega r across it).
  double omega = 0.0;
};

// The swirl velocity [m/s] of face b's wall at radius r [m].
inline double wall_swirl(const FaceBc& b, double r) { return b.velocity[2] + b.omega * r; }

struct BoundarySet {
  std::array<FaceBc, 6> face{};
  bool periodic(int d) const { return face[2 * d].type == BcType::periodic; }
};

// What a field is, for the meaning of the physical boundary types. `swirl` is the azimuthal
// velocity of an axisymmetric grid (tangential to every face, zero on the axis).
enum class FieldRole { scalar, velocity_x, velocity_y, velocity_z, swirl };

// The factor (mean 1 over the face) of an inflow profile at the point (x, y, z) of face `face`.
double inflow_shape(const Grid& g, int face, InflowProfile p, double x, double y, double z);

// Fills every ghost cell of `f` (faces, edges and corners) from its interior.
void fill_ghosts(View f, const Grid& grid, const BoundarySet& bc, FieldRole role);

// Sets every ghost layer outside face `face` (across its interior extent) to `value`: what lies
// beyond an opening, after fill_ghosts (an outlet into the liquid: alpha = 1 there).
void set_face_ghosts(View f, const Grid& grid, int face, double value);

}  // namespace slurry
