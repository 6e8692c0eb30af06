#pragma once
// Sharp, bounded, mass-conserving transport of a volume fraction alpha by exactly
// divergence-free face velocities: THINC face fluxes (kernels/vof_kernels.hpp) in direction-split
// sweeps with the divergence correction of Weymouth & Yue (2010, J. Comput. Phys. 229, 2853).
//
// Why this scheme: the suspension-air interface of the mill and the chute's free surface need
// alpha in [0, 1] and the liquid's mass kept to round-off over long runs. Each 1-D sweep in
// direction d updates
//   V alpha* = V alpha - (Q_hi - Q_lo) + c_c dt (A_hi U_hi - A_lo U_lo),
// where Q are the THINC volumes through the faces and c_c = 1 if alpha^n > 1/2 in the cell
// (frozen over the step), else 0. The correction term makes each sweep see a divergence-free
// 1-D flow as far as boundedness is concerned: with every swept fraction |U| dt A / V_donor
// <= 1/2 the sweep keeps alpha in [0, 1]. Summed over the sweeps it is c_c dt times the cell's
// net outflow, which vanishes for divergence-free face velocities: the total fluid volume
// changes only by what crosses the boundary (to round-off and the projection's tolerance).
// The order of the sweeps alternates from step to step (x, y, z then z, y, x), which makes the
// splitting error cancel to second order over pairs of steps. THINC's geometric alternative
// (PLIC) is more accurate per cell but needs interface normals and polygon clipping; THINC is
// algebraic, one kernel per sweep, and its shape errors on the Zalesak disk are reported by the
// tests.

#include <array>
#include <string>
#include <vector>

#include "core/boundary.hpp"
#include "core/field.hpp"
#include "kernels/advection_kernels.hpp"

namespace slurry {

struct VofOptions {
  double beta = 3.5;        // THINC steepness [1]: larger is sharper (2-4 in the literature)
};

// Velocity components carried with the mass each sweep moves (consistent mass-momentum transport,
// Rudman 1997; Fuster & Popinet 2018 for collocated grids): through every face the sweep moves
// rho_liquid Q + rho_air (dt A U - Q) of mass, Q the liquid volume THINC gives, at the face
// value of q that `slope` reconstructs from the donor side; the divergence-correction term of
// the sweep adds mass rho_c dt (A_hi U_hi - A_lo U_lo) (rho_c the density of the phase that
// takes it) at the cell's own q. So the momentum changes by exactly the mass the fraction moves
// times a velocity, and q = (rho q)* / rho(alpha*) after each sweep: a uniform q stays uniform to
// round-off at any density ratio, and the light fluid never receives momentum without the mass
// that carries it.
struct CarriedVelocity {
  std::vector<std::string> in, out;   // per component: u^n, and the advected u
  std::vector<FieldRole> roles;       // for their ghost cells
  double rho_liquid = 1.0, rho_air = 1.0;  // [kg/m^3] of alpha = 1 and alpha = 0
  Reconstruction slope = Reconstruction::van_leer;
};

class VofAdvection {
 public:
  // Adds a work field "<alpha>__sweep" to the store.
  VofAdvection(FieldStore& store, const std::string& alpha, const BoundarySet& bc, VofOptions options = {});
  // Advances alpha (field `in`, ghosts filled here) by dt into `out`.
  // With `carried`, its velocity components move with the same sweeps (work fields
  // "<component>__sweep" are added on first use).
  void advance(const std::string& in, const std::string& out, ConstView ux, ConstView uy, ConstView uz, double dt,
               const CarriedVelocity* carried = nullptr);
  // Largest dt with every swept fraction |U| dt A / V_donor at most `fraction` (<= 1/2 bounded).
  double stable_dt(ConstView ux, ConstView uy, ConstView uz, double fraction) const;
  // The sweep order alternates with the step count; a resumed run sets it to continue exactly.
  void set_step_count(long steps) { steps_ = steps; }
  // Solid cells (fluid(i, j, k) < 1/2; the view's owner keeps it alive): they hold no liquid and
  // keep their alpha (0); through their faces nothing flows (the face velocities are 0 there),
  // and the reconstructions beside them read the fluid cell's own alpha in their place, the
  // zero-gradient wall a domain boundary's ghosts give. Empty: no solids.
  void set_solid(ConstView fluid) { fluid_ = fluid; }
  // What lies beyond outflow face `face`: alpha there (1 the liquid, 0 the air), what flows back
  // in through it (the ghosts take it on each sweep's faces that flow in; on those that flow out,
  // and for the other directions' sweeps, they stay the zero gradient); < 0 (the default): the
  // cell beside's own everywhere.
  void set_outside(int face, double alpha) { outside_[std::size_t(face)] = alpha; }
  // What the last advance() moved out through each boundary face (x_lo, x_hi, ... as in Face;
  // negative: in) [m^3]: the liquid volume (THINC's Q on the boundary faces, the sweeps' own
  // numbers, so that the liquid inside changes by exactly minus their sum), and the whole volume
  // dt A U. Periodic faces: 0.
  const std::array<double, 6>& boundary_liquid() const { return out_liquid_; }
  // With face fields set (one per direction; empty views: off), each advance writes to them the
  // liquid volume it moved through every face [m^3, > 0 along +d]: summed over the steps of a
  // window and divided by its length, the mean liquid flux (solvers/residence_time.hpp).
  void set_liquid_flux_out(const std::array<View, 3>& faces) { flux_out_ = faces; }
  const std::array<double, 6>& boundary_volume() const { return out_volume_; }

 private:
  struct Buffers;  // the names one sweep reads and writes
  void sweep(int d, const Buffers& in, const Buffers& out, ConstView u, ConstView a0, double dt, const CarriedVelocity* carried);
  template <Reconstruction R>
  void sweep_kernel(int d, const Buffers& in, const Buffers& out, ConstView u, ConstView a0, double dt, const CarriedVelocity* carried);
  FieldStore& s_;
  std::string alpha_, work_;
  BoundarySet bc_;
  VofOptions opt_;
  long steps_ = 0;
  ConstView fluid_{};
  std::vector<std::string> carried_work_;  // "<component>__sweep", named once
  std::array<std::vector<double>, 6> face_q_;  // THINC's Q on each boundary face of a sweep (> 0 along +d)
  std::array<double, 6> out_liquid_{}, out_volume_{};
  std::array<View, 3> flux_out_{};
  std::array<double, 6> outside_{-1, -1, -1, -1, -1, -1};
};

}  // namespace slurry
