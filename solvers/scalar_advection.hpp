#pragma once
// Time stepping of a passive scalar through prescribed face velocities.
//
// Upwind runs with forward Euler (first order, bounded for CFL <= 1); the MUSCL and central
// reconstructions run with SSP-RK2 (second order; bounded TVD for CFL <= 1/2, central unbounded):
//   q1 = q^n + dt L(q^n, t^n)
//   q^{n+1} = 1/2 q^n + 1/2 (q1 + dt L(q1, t^n + dt))
// The new state is written to a candidate buffer; commit() makes it current, so a caller that
// finds the candidate broken still holds the last good state.

#include <functional>
#include <string>

#include "core/boundary.hpp"
#include "core/field.hpp"
#include "kernels/advection_kernels.hpp"

namespace slurry {

enum class TimeScheme { euler, ssp_rk2 };

class ScalarAdvection {
 public:
  // `set_velocity(t)` fills the face-velocity fields u_face_x/y(/z) of `store` for time t.
  ScalarAdvection(FieldStore& store, std::string scalar, Reconstruction recon, BoundarySet bc,
                  std::function<void(double)> set_velocity);

  // Largest dt allowed at CFL number `cfl` with the face velocities at time t (inf at rest).
  double stable_dt(double t, double cfl);
  // CFL limit of the scheme: 1 for upwind/Euler, 1/2 for MUSCL/SSP-RK2.
  double cfl_limit() const;
  // Advances from t to t + dt into the candidate field.
  void step(double t, double dt);
  const std::string& candidate() const { return next_; }
  void commit();

  TimeScheme time_scheme() const { return time_; }

 private:
  template <Reconstruction R>
  void stage(const std::string& in, const std::string& out, double dt, double w_old);
  void stage_dispatch(const std::string& in, const std::string& out, double dt, double w_old);

  FieldStore& store_;
  std::string q_, stage_, next_;
  Reconstruction recon_;
  TimeScheme time_;
  BoundarySet bc_;
  std::function<void(double)> set_velocity_;
};

}  // namespace slurry
