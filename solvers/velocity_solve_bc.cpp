#include "solvers/velocity_solve_bc.hpp"

namespace slurry {

std::unique_ptr<Multigrid> make_velocity_solver(const Grid& grid, const BoundarySet& bc, int c, const MultigridOptions& options,
                                                const std::array<bool, 6>& cell_by_cell) {
  PoissonBc pb;
  std::array<double, 6> data{}, spin{};
  for (int f = 0; f < 6; ++f) {
    const int e = face_dir(f);
    const FaceBc& b = bc.face[std::size_t(f)];
    const bool normal = c == e && c < grid.dim;
    const double wall = c < grid.dim ? b.velocity[std::size_t(c)] : b.velocity[2];
    PoissonBcType t = PoissonBcType::neumann;
    if (e >= grid.dim || b.type == BcType::periodic) t = PoissonBcType::periodic;
    else if (cell_by_cell[std::size_t(f)]) t = PoissonBcType::neumann;
    else if (b.type == BcType::no_slip) { t = PoissonBcType::dirichlet; data[std::size_t(f)] = normal ? 0.0 : wall; spin[std::size_t(f)] = c >= grid.dim ? b.omega : 0.0; }
    else if (b.type == BcType::free_slip && normal) t = PoissonBcType::dirichlet;
    else if (b.type == BcType::inflow) { t = PoissonBcType::dirichlet; data[std::size_t(f)] = wall; }
    pb.face[std::size_t(f)] = t;
  }
  auto mg = std::make_unique<Multigrid>(grid, pb, options);
  for (int f = 0; f < 2 * grid.dim; ++f)
    if (pb.face[std::size_t(f)] == PoissonBcType::dirichlet && (data[std::size_t(f)] != 0.0 || spin[std::size_t(f)] != 0.0)) {
      const double v = data[std::size_t(f)], om = spin[std::size_t(f)];
      const InflowProfile shape = bc.face[std::size_t(f)].type == BcType::inflow ? bc.face[std::size_t(f)].profile : InflowProfile::uniform;
      const Grid g = grid;
      // x is the boundary point's radius on an axisymmetric grid: a spinning wall's omega r.
      mg->set_boundary_data(f, [v, om, shape, g, f](double x, double y, double z) { return v * inflow_shape(g, f, shape, x, y, z) + om * x; });
    }
  return mg;
}

}  // namespace slurry
