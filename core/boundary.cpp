#include "core/boundary.hpp"

#include <cmath>

#include "core/parallel.hpp"

namespace slurry {

const char* face_name(int face) {
  static const char* names[6] = {"x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi"};
  return names[face];
}

const char* bc_name(BcType t) {
  switch (t) {
    case BcType::periodic: return "periodic";
    case BcType::dirichlet: return "dirichlet";
    case BcType::neumann: return "neumann";
    case BcType::no_slip: return "no_slip";
    case BcType::free_slip: return "free_slip";
    case BcType::axis: return "axis";
    case BcType::inflow: return "inflow";
    case BcType::outflow: return "outflow";
  }
  return "?";
}

std::optional<BcType> bc_from_name(const std::string& s) {
  for (BcType t : {BcType::periodic, BcType::dirichlet, BcType::neumann, BcType::no_slip,
                   BcType::free_slip, BcType::axis, BcType::inflow, BcType::outflow})
    if (s == bc_name(t)) return t;
  return std::nullopt;
}

namespace {

enum class GhostRule { copy_periodic, odd, even, constant };

struct Rule {
  GhostRule rule;
  double value;  // Dirichlet value (odd) or outward gradient (even)
  InflowProfile shape = InflowProfile::uniform;  // of an inflow velocity's value across the face
  double spin = 0.0;  // a spinning wall's omega [rad/s]: value + spin r at each point of the face
};

Rule rule_for(const FaceBc& b, int dir, FieldRole role) {
  const bool vel = role != FieldRole::scalar;
  const int comp = role == FieldRole::velocity_x ? 0
                   : role == FieldRole::velocity_y ? 1
                   : role == FieldRole::velocity_z ? 2
                                                   : -1;
  const bool normal = comp == dir;
  const double vd = comp >= 0 ? b.velocity[comp] : (role == FieldRole::swirl ? b.velocity[2] : 0.0);
  switch (b.type) {
    case BcType::periodic: return {GhostRule::copy_periodic, 0.0};
    case BcType::dirichlet: return vel ? Rule{GhostRule::odd, vd} : Rule{GhostRule::odd, b.value};
    // An inflow scalar is advected in: its ghosts hold the inflow value itself, the upwind state
    // (an odd reflection, 2 v - q, would hand an advection scheme values outside [0, 1]).
    case BcType::inflow: return vel ? Rule{GhostRule::odd, vd, b.profile} : Rule{GhostRule::constant, b.value};
    case BcType::neumann: return {GhostRule::even, b.value};
    case BcType::no_slip:
      if (!vel) return {GhostRule::even, 0.0};
      if (role == FieldRole::swirl) return {GhostRule::odd, vd, InflowProfile::uniform, b.omega};
      return {GhostRule::odd, normal ? 0.0 : vd};
    case BcType::free_slip:
      if (!vel) return {GhostRule::even, 0.0};
      return normal ? Rule{GhostRule::odd, 0.0} : Rule{GhostRule::even, 0.0};
    case BcType::axis:
      if (!vel) return {GhostRule::even, 0.0};
      if (normal || role == FieldRole::swirl) return {GhostRule::odd, 0.0};
      return {GhostRule::even, 0.0};
    case BcType::outflow: return {GhostRule::even, 0.0};
  }
  return {GhostRule::even, 0.0};
}

// Fill the ghosts of one face for all cells of the transverse box `span` (which includes the
// ghosts of directions already filled, so edges and corners come out right).
void fill_face(View f, const Grid& grid, int face, Rule r, Box span) {
  const int d = face_dir(face);
  const bool high = face_is_high(face);
  const int n = grid.n[d], G = grid.ghost_in(d);
  const double h = grid.h[d];
  span.lo[d] = 0;
  span.hi[d] = 1;
  const bool shaped = r.shape != InflowProfile::uniform;
  const Grid g = grid;
  parallel_for("fill_face", span, [=](int i, int j, int k) {
    std::array<int, 3> c{i, j, k};
    Rule rr = r;
    if (shaped) {
      const double x = g.centre(0, i), y = g.centre(1, j), z = g.dim == 3 ? g.centre(2, k) : 0.0;
      rr.value = r.value * inflow_shape(g, face, r.shape, x, y, z);
    }
    // The wall point's radius: the face's own on an r face, the column's on a z face.
    if (r.spin != 0.0) rr.value += r.spin * (d == 0 ? (high ? g.hi[0] : g.lo[0]) : g.centre(0, i));
    for (int m = 1; m <= G; ++m) {
      std::array<int, 3> ghost = c, src = c;
      ghost[d] = high ? n - 1 + m : -m;
      if (r.rule == GhostRule::copy_periodic) {
        src[d] = high ? m - 1 : n - m;
        f(ghost[0], ghost[1], ghost[2]) = f(src[0], src[1], src[2]);
      } else {
        src[d] = high ? n - m : m - 1;
        const double u = f(src[0], src[1], src[2]);
        f(ghost[0], ghost[1], ghost[2]) = rr.rule == GhostRule::odd        ? 2.0 * rr.value - u
                                          : rr.rule == GhostRule::constant ? rr.value
                                                                           : u + (2 * m - 1) * h * rr.value;
      }
    }
  });
}

}  // namespace

double inflow_shape(const Grid& g, int face, InflowProfile p, double x, double y, double z) {
  if (p == InflowProfile::uniform) return 1.0;
  const int d = face_dir(face);
  const double pos[3] = {x, y, z};
  auto planar = [&](int e) {
    const double s = (pos[e] - g.lo[e]) / (g.hi[e] - g.lo[e]);
    return s <= 0.0 || s >= 1.0 ? 0.0 : 6.0 * s * (1.0 - s);
  };
  if (g.axisymmetric() && d == 1) {
    const double R = g.hi[0], r = x;
    if (g.lo[0] <= 0.0) return r >= R ? 0.0 : 2.0 * (1.0 - r * r / (R * R));  // Hagen-Poiseuille
    // Annular Poiseuille: u ~ 1 - (r/R)^2 + (1 - k^2) ln(r/R) / ln(1/k), k = R_i / R, scaled to mean 1
    // over the annulus (area weight r).
    const double k = g.lo[0] / R;
    if (r <= g.lo[0] || r >= R) return 0.0;
    const double L = std::log(1.0 / k);
    const double shape = 1.0 - (r / R) * (r / R) + (1.0 - k * k) * std::log(r / R) / L;
    // Mean of the shape over the annulus (closed form of the integral of shape r dr / int r dr).
    const double mean = 0.5 * ((1.0 + k * k) - (1.0 - k * k) / L);
    return shape / mean;
  }
  double f = 1.0;
  for (int e = 0; e < g.dim; ++e)
    if (e != d) f *= planar(e);
  return f;
}

void fill_ghosts(View f, const Grid& grid, const BoundarySet& bc, FieldRole role) {
  Box span;
  for (int d = 0; d < 3; ++d) {
    span.lo[d] = 0;
    span.hi[d] = grid.n[d];
  }
  for (int d = 0; d < grid.dim; ++d) {
    for (int side = 0; side < 2; ++side) {
      const int face = 2 * d + side;
      fill_face(f, grid, face, rule_for(bc.face[face], d, role), span);
    }
    // Later directions fill across the ghosts of this one: edges and corners.
    span.lo[d] = -grid.ghost_in(d);
    span.hi[d] = grid.n[d] + grid.ghost_in(d);
  }
}

void set_face_ghosts(View f, const Grid& grid, int face, double value) {
  const int d = face_dir(face);
  Box b = cell_box(grid.n);
  b.lo[d] = face_is_high(face) ? grid.n[d] : -grid.ghost_in(d);
  b.hi[d] = face_is_high(face) ? grid.n[d] + grid.ghost_in(d) : 0;
  parallel_for("set_face_ghosts", b, [=](int i, int j, int k) { f(i, j, k) = value; });
}

}  // namespace slurry
