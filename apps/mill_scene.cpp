#include "apps/mill_scene.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>
#include <vector>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "apps/common_keys.hpp"
#include "apps/csv_row.hpp"
#include "core/atomic_file.hpp"
#include "core/parallel.hpp"
#include "core/window_rate.hpp"
#include "kernels/granular_laws.hpp"
#include "kernels/mixture.hpp"
#include "kernels/strain_rate.hpp"
#include "kernels/viscous_kernels.hpp"
#include "solvers/mill_stepper.hpp"
#include "solvers/residence_time.hpp"

namespace slurry {

Schema mill_schema() {
  Schema s;
  // The rotor.
  s.real("mill.shaft_radius", 0.012, "m", "radius of the shaft (solid cells from the axis out to it)").positive();
  s.real("mill.disk_radius", 0.04, "m", "radius of the disks on the shaft").positive();
  s.real("mill.disk_thickness", 0.008, "m", "axial thickness of each disk").positive();
  s.real_array("mill.disk_heights", "[0.04, 0.08, 0.12, 0.16]", "m", "height z of each disk's mid-plane above the floor").length(0, 64);
  s.real("mill.rpm", 2000.0, "1/min", "rotational speed of the shaft and disks").non_negative();
  s.real("mill.ramp_time", 0.05, "s", "the speed rises linearly from 0 to mill.rpm over this time (0: at once)").non_negative();
  // The beads.
  s.real("mill.bead_diameter", 0.8e-3, "m", "bead diameter d (drag law, kinetic-theory coefficients)").positive();
  s.real("mill.bead_density", 6000.0, "kg/m^3", "bead material density rho_bead (ZrO2); phi_b = rho / rho_bead").positive();
  s.real("mill.bead_filling", 0.7, "1", "bead bulk volume at the cross-over packing rho_co, as a fraction of the chamber's open volume").range(0.0, 0.95);
  s.real("mill.rho_cp", 3840.0, "kg/m^3", "random close packing of the beads, as a bulk density (0.64 rho_bead)").positive();
  s.real("mill.rho_co", 3480.0, "kg/m^3", "cross-over density: the rate-independent pressure acts above it (0.58 rho_bead)").positive();
  s.real("mill.T_o", 1.0, "m^2/s^2", "scale of the rate-independent pressure P_Y = T_o (rho - rho_co) G(rho)").non_negative();
  s.real("mill.restitution", 0.9, "1", "normal restitution coefficient of the beads (kinetic-theory eta0, zeta0, lambda0, eps0)").range(0.0, 1.0);
  s.real("mill.T0", 1e-6, "m^2/s^2", "granular temperature of the settled beads at t = 0").positive();
  s.real("mill.T_floor", 1e-6, "m^2/s^2", "least granular temperature (caps the dense viscosities)").positive();
  s.real("mill.empty_fraction", 0.05, "1", "below empty_fraction * rho_cp a cell counts as partly empty of beads (docs/granular.md); the power depends on it: 1047 W at 0.05, 1095 W at 0.03, 1140 W at 0.02 in the closed chamber at 25 x 100 (docs/mill.md, known limits)").range(1e-6, 0.2);
  // The fluids.
  s.real("mill.suspension_density", 1700.0, "kg/m^3", "density of the TiO2 suspension").positive();
  s.real("mill.suspension_viscosity", 0.02, "Pa s", "dynamic viscosity of the suspension").positive();
  s.real("mill.air_density", 1.2, "kg/m^3", "density of the air above the suspension").positive();
  s.real("mill.air_viscosity", 1.8e-5, "Pa s", "dynamic viscosity of the air").positive();
  s.real("mill.suspension_level", 0.17, "m", "height of the suspension's surface at t = 0 (air above it)").non_negative();
  s.real("mill.gravity", 9.81, "m/s^2", "gravitational acceleration, along -z").non_negative();
  // The flow through the mill.
  s.real("mill.throughput", 0.0, "kg/h",
         "suspension fed through the floor (uniform over its open annulus); it leaves through the screen. 0: a closed mill "
         "(no inlet, no screen)").non_negative();
  s.real_array("mill.screen_heights", "[0.145, 0.165]", "m",
               "lower and upper edge z of the screen in the chamber's wall (with mill.throughput > 0): it passes the fluid and "
               "holds the beads").length(2, 2);
  s.real("mill.product_level", 0.0, "m",
         "height z of the suspension standing in the product line behind the screen (with mill.throughput > 0): the "
         "screen opens into its hydrostatic pressure, rho_sus g (level - z) under the air's column, so that a still "
         "suspension standing at that level neither leaves nor enters. At or below the screen's lower edge: a free "
         "discharge into air, p = 0 over the screen (the hydrostatic pressure inside drives the liquid out below; through "
         "a plain screen, mill.screen_one_way = false, air comes in above). Not within the screen's height").non_negative();
  s.boolean("mill.screen_one_way", true,
            "the screen lets next to nothing in (with mill.throughput > 0): each of its faces is a check valve that closes "
            "where the last step's flow came back into the chamber (a face that turns inward lets that one step in) and "
            "opens again once the chamber's pressure would drive the flow out (false: a plain pressure outlet, through which "
            "the outside flows back where the chamber's pressure is the lower; docs/mill.md, the screen)");
  s.boolean("mill.vent", false,
            "the lid opens into the atmosphere (p = 0 there): air enters and leaves above the suspension, whose level "
            "follows what the feed brings and the screen takes (false: the air is a sealed cushion under a closed lid). "
            "With a screen, meant with mill.product_level at the suspension's level: a free discharge drains the "
            "suspension to the screen. Turning, the swirl pumps suspension out through the screen until the surface "
            "there stands at the product line's level: at 2000 rpm, 50 kg/h, 21 % of the suspension by t = 1 s, then what "
            "is fed (docs/mill.md, the screen and the vent)");
  s.boolean("mill.residence_time", false,
            "the suspension's residence-time distribution (with mill.throughput > 0): a tracer pulse at the feed carried "
            "by the mean liquid flux of the run's second half until it has left (rtd.csv; docs/mill.md)");
  // The coupling.
  s.choice("mill.drag_law", "gidaspow", {"gidaspow", "wen_yu", "ergun"},
           "drag between beads and fluid: Gidaspow (Ergun above a bead fraction of 0.2, Wen-Yu below), or one branch alone");
  s.choice("mill.drag_scheme", "implicit", {"implicit", "explicit"},
           "implicit: the exact drag pair with the phases' other forces held over the step (any beta dt / rho); explicit: a "
           "force from the slip at the step's start, stable only while beta dt (1/rho_b + 1/rho_f) < 2 (refused beyond)");
  s.boolean("mill.fluctuation_damping", false,
            "the liquid damps the beads' fluctuations: a sink -2 beta T in the temperature equation (Gidaspow's -3 beta Theta; "
            "not in the seed's equations). Without it dilute beads sheared at the disks' rims heat without bound on fine grids");
  s.boolean("mill.buoyancy", false,
            "the beads feel the fluid's pressure gradient, -phi_b grad p (the buoyancy of a volume-averaged two-fluid model; "
            "not in the seed's equations): a bed in the suspension weighs (rho_bead - rho_f) phi_b g. The fluid feels no "
            "reaction; the energy balance books the work as a source, and a run whose buoyancy does more than a hundredth of the shaft's "
            "work stops (exit 3; none of the runs re-measured after the screen's fix of 2026-12-24 does, docs/mill.md)");
  s.boolean("mill.displaced_volume", false,
            "the fluid volume the beads displace, in the fluid's continuity: the mixture's volume flux phi_f u + phi_b v is "
            "divergence-free, so the liquid the settling beads displace rises (a volume-averaged two-fluid model's term; not "
            "in the seed's equations). The fluid's momentum stays the seed's; the energy balance books the pressure's work "
            "on the displaced volume as a source (displacement_work), the suspension's books the liquid it moves "
            "(suspension_volume_displaced). Meant with mill.buoyancy, the other term (docs/mill.md)");
  s.choice("mill.granular_pressure", "semi_implicit", {"semi_implicit", "explicit"},
           "the beads' pressure: semi-implicit (no acoustic CFL) or explicit (needs c dt < h; fails as the beads compact)");
  s.choice("mill.granular_heating", "faces", {"faces", "cells"},
           "the beads' viscous heating: faces (the kinetic energy their stresses take, face by face as their momentum loses it) "
           "or cells (2 eta kappa:kappa of the cell-centred strain rate, as the granular scenes have it: it misses a part of "
           "the loss at the disks' rims, and the energy balance stays open by it)");
  s.choice("mill.bulk_heating", "stress_work", {"stress_work", "cells"},
           "the beads' bulk viscous heating zeta (div v)^2: the work the pressure correction's bulk stress did on their flow "
           "(stress_work) or zeta (div v)^2 of the cell (cells, the scheme before 2026-12-25: where the beads' density falls "
           "steeply along the flow it heats more than the stress took; at h = 0.5 mm the books then make energy and the run "
           "stops, exit 3; docs/mill.md)");
  s.choice("mill.partly_empty_heating", "fill_scaled", {"fill_scaled", "seed"},
           "the beads' heating in partly empty cells (rho < mill.empty_fraction rho_cp, their viscosities scaled by rho / "
           "rho_floor): scaled by rho / rho_floor once more, as their inertia rho_floor takes that share of the stresses' work "
           "from the kinetic energy booked with rho (fill_scaled), or the seed's 2 eta kappa:kappa with those viscosities "
           "(seed: 1.9 points less of the energy balance open in the closed chamber, 2.2 % more power; docs/mill.md)");
  s.choice("mill.bead_transport", "van_leer", {"upwind", "minmod", "van_leer"},
           "the reconstruction of the beads' momentum on the faces that carry it: upwind (first order), or minmod or "
           "van_leer (second order, limited), which take less kinetic energy where the velocity varies (the disks' rims: the "
           "closed mill's energy balance leaves 5.5 % open with van_leer, 7.9 % with upwind; docs/mill.md)");
  s.real("mill.solver_tol", 1e-9, "1", "relative residual of the multigrid solves").range(1e-15, 1e-3);
  return s;
}

namespace {

bead_drag::Law drag_law(const std::string& s) {
  return s == "wen_yu" ? bead_drag::Law::wen_yu : s == "ergun" ? bead_drag::Law::ergun : bead_drag::Law::gidaspow;
}

class MillModel final : public Model {
 public:
  // Heap per interior cell: the fluid's (~60 fields with its multigrids), the beads' (~45), the coupling's (~12).
  static constexpr double bytes_per_cell = 2200;

  // With throughput the chamber's wall is a ring of solid cells at rest outside grid.hi[0], one
  // column (two where grid.n[0] is even, so that the multigrid still halves it), open at the
  // screen's rows: the fluid leaves through the grid's outer face there (a pressure outlet), and
  // the beads find a wall.
  static int wall_columns(Scene& scene) {
    if (!(scene.get_real("mill.throughput") > 0.0)) return 0;
    const auto n = scene.get_int_array("grid.n");
    return n.empty() ? 0 : n[0] % 2 == 0 ? 2 : 1;
  }
  static Grid mill_grid(Scene& scene) {
    Grid g = read_grid(scene, 2, bytes_per_cell);
    const int k = wall_columns(scene);
    if (k == 0 || scene.has_errors()) return g;
    std::array<int, 3> n = g.n;
    std::array<double, 3> hi = g.hi;
    n[0] += k;
    hi[0] += k * g.h[0];
    return Grid::make(g.geometry, n, g.lo, hi, g.ghost);
  }

  explicit MillModel(Scene& scene) : grid_(mill_grid(scene)), store_(grid_) {
    if (scene.has_errors()) scene.throw_if_errors();
    if (!grid_.axisymmetric()) scene.error("grid.geometry", "the mill is axisymmetric (r, z): grid.geometry = \"axisymmetric\"");
    if (grid_.lo[0] != 0.0 || grid_.lo[1] != 0.0)
      scene.error("grid.lo", "the chamber is the grid's box from the axis and the floor: grid.lo = [0.0, 0.0]");
    for (int f = 0; f < 4; ++f)
      for (const char* k : {".type", ".velocity", ".omega", ".value"})
        if (scene.has(std::string("boundary.") + face_name(f) + k) && scene.where(std::string("boundary.") + face_name(f) + k) != "default")
          scene.error(std::string("boundary.") + face_name(f) + k,
                      "the mill sets its own boundaries (axis, the chamber's wall and floor, the lid (mill.vent), the feed and the screen): docs/mill.md");
    scene.throw_if_errors();
    wall_cols_ = wall_columns(scene);
    n_chamber_ = grid_.n[0] - wall_cols_;
    R_ = grid_.face(0, n_chamber_);
    H_ = grid_.hi[1];
    g_ = scene.get_real("mill.gravity");
    // Boundaries: the axis (inside the shaft), the chamber's wall and floor at rest, a lid.
    for (BoundarySet* bc : {&fbc_, &bbc_}) {
      bc->face[x_lo].type = BcType::axis;
      bc->face[x_hi].type = BcType::no_slip;
      bc->face[y_lo].type = BcType::no_slip;
      bc->face[y_hi].type = BcType::free_slip;
    }
    const double throughput = scene.get_real("mill.throughput") / 3600.0;  // kg/s
    const auto screen = scene.get_real_array("mill.screen_heights");
    if (wall_cols_ > 0) {
      screen_lo_ = screen[0];
      screen_hi_ = screen[1];
      if (!(screen_lo_ > 0.0 && screen_hi_ > screen_lo_ && screen_hi_ < H_))
        scene.error("mill.screen_heights", "needs 0 < lower < upper < the chamber's height (grid.hi[1])");
      fbc_.face[x_hi].type = BcType::outflow;  // at the screen; the ring's solid cells close the rest
      fbc_.face[y_lo].type = BcType::inflow;
      fbc_.face[y_lo].value = 1.0;  // what enters is suspension
    }
    product_level_ = scene.get_real("mill.product_level");
    if (wall_cols_ > 0 && product_level_ > screen_lo_ && product_level_ < screen_hi_)
      scene.error("mill.product_level", "within the screen's height (mill.screen_heights): the line's pressure is then not "
                                        "one hydrostatic profile over it; put it at or below the lower edge or at or above the upper");
    if (!(product_level_ <= H_)) scene.error("mill.product_level", "above the lid (grid.hi[1])");
    vent_ = scene.get_bool("mill.vent");
    // Into the air at p = 0 (the shaft's cells close their part); for the beads the lid stays a wall.
    if (vent_) fbc_.face[y_hi].type = BcType::outflow;
    // The rotor.
    r_shaft_ = scene.get_real("mill.shaft_radius");
    r_disk_ = scene.get_real("mill.disk_radius");
    t_disk_ = scene.get_real("mill.disk_thickness");
    disks_ = scene.get_real_array("mill.disk_heights");
    if (!(r_shaft_ < R_)) scene.error("mill.shaft_radius", "must be below the chamber's radius (grid.hi[0])");
    if (!disks_.empty() && !(r_disk_ > r_shaft_ && r_disk_ < R_))
      scene.error("mill.disk_radius", "must lie between mill.shaft_radius and the chamber's radius");
    for (std::size_t q = 0; q < disks_.size(); ++q) {
      if (!(disks_[q] - 0.5 * t_disk_ > 0.0 && disks_[q] + 0.5 * t_disk_ < H_))
        scene.error("mill.disk_heights", "disk " + std::to_string(q) + " does not fit between the floor and the lid");
      if (q > 0 && !(disks_[q] - disks_[q - 1] > t_disk_)) scene.error("mill.disk_heights", "the disks must be in increasing order, apart");
    }
    omega_ = scene.get_real("mill.rpm") * 2.0 * pi / 60.0;
    ramp_ = scene.get_real("mill.ramp_time");
    solid_.assign(grid_.cells(), 0);
    rotor_.assign(grid_.cells(), 0);
    int open = 0, disk_cells = 0;
    for (int j = 0; j < grid_.n[1]; ++j)
      for (int i = 0; i < grid_.n[0]; ++i) {
        const double r = grid_.centre(0, i), z = grid_.centre(1, j);
        bool s = r < r_shaft_;
        for (double zd : disks_)
          if (r < r_disk_ && std::fabs(z - zd) < 0.5 * t_disk_) {
            if (!s) ++disk_cells;
            s = true;
          }
        const std::size_t q = grid_.cell_index(i, j, 0);
        rotor_[q] = s;
        if (i >= n_chamber_) {
          const bool in_screen = z > screen_lo_ && z < screen_hi_;
          s = !in_screen;
          screen_cells_ += in_screen;
        }
        solid_[q] = s;
        open += !s;
      }
    if (wall_cols_ > 0 && screen_cells_ == 0) scene.error("mill.screen_heights", "the screen holds no cell centre (narrower than a cell?)");
    if (wall_cols_ > 0) {
      // The feed's velocity over the floor's open annulus (NsStepper gives none to the shaft's cells).
      double A = 0.0;
      for (int i = 0; i < grid_.n[0]; ++i)
        if (!solid_[grid_.cell_index(i, 0, 0)]) A += grid_.face_area(1, i, 0, 0);
      inflow_volume_rate_ = throughput / scene.get_real("mill.suspension_density");
      fbc_.face[y_lo].velocity[1] = A > 0 ? inflow_volume_rate_ / A : 0.0;
    }
    if (grid_.centre(0, 0) >= r_shaft_) scene.error("mill.shaft_radius", "thinner than the first cell: the shaft holds no cell centre");
    if (!disks_.empty() && disk_cells < int(disks_.size())) scene.error("mill.disk_thickness", "a disk holds no cell centre (thinner than a cell?)");
    if (open == 0) scene.error("mill.shaft_radius", "the rotor fills the chamber");
    // The beads.
    GranularOptions b;
    b.prefix = "b_";
    const double rho_cp = scene.get_real("mill.rho_cp"), rho_co = scene.get_real("mill.rho_co");
    rho_bead_ = scene.get_real("mill.bead_density");
    d_ = scene.get_real("mill.bead_diameter");
    if (!(rho_co < rho_cp)) scene.error("mill.rho_co", "must be below mill.rho_cp");
    if (!(rho_cp < rho_bead_)) scene.error("mill.rho_cp", "a bulk density below the beads' own, mill.bead_density");
    scene.throw_if_errors();
    b.material = granular::kinetic_theory(d_, rho_bead_, scene.get_real("mill.restitution"), rho_co, rho_cp, rho_co, scene.get_real("mill.T_o"));
    b.gravity = {0.0, -g_, 0.0};
    b.swirl = true;
    b.pressure = scene.get_string("mill.granular_pressure") == "explicit" ? GranularPressure::explicit_update : GranularPressure::semi_implicit;
    b.rho_floor = scene.get_real("mill.empty_fraction") * rho_cp;
    b.T_floor = scene.get_real("mill.T_floor");
    b.heating = scene.get_string("mill.granular_heating") == "cells" ? GranularHeating::cell_strain : GranularHeating::momentum_faces;
    b.bulk_heating = scene.get_string("mill.bulk_heating") == "cells" ? BulkHeating::cell_divergence : BulkHeating::stress_work;
    b.partly_empty_heating = scene.get_string("mill.partly_empty_heating") == "seed" ? PartlyEmptyHeating::seed : PartlyEmptyHeating::fill_scaled;
    b.momentum_transport = reconstruction_named(scene.get_string("mill.bead_transport"), Reconstruction::upwind);
    b.solver.pcg = true;
    b.solver.tol = scene.get_real("mill.solver_tol");
    b.solver.max_iterations = 200;
    filling_ = scene.get_real("mill.bead_filling");
    T0_ = scene.get_real("mill.T0");
    // The fluids.
    NsOptions f;
    f.prefix = "f_";
    f.two_fluid = true;
    f.rho = scene.get_real("mill.suspension_density");
    f.mu = scene.get_real("mill.suspension_viscosity");
    f.rho_air = scene.get_real("mill.air_density");
    f.mu_air = scene.get_real("mill.air_viscosity");
    f.gravity = {0.0, -g_, 0.0};
    f.swirl = true;
    f.momentum = MomentumTransport::consistent;
    f.viscous = ViscousScheme::automatic;
    f.pressure.pcg = true;
    f.pressure.tol = scene.get_real("mill.solver_tol");
    f.viscous_solver.tol = scene.get_real("mill.solver_tol");
    f.viscous_solver.max_iterations = 100;
    if (wall_cols_ > 0 && product_level_ >= screen_hi_) {
      // The product line: suspension up to its level, air above it up to the lid's height.
      f.ambient[x_hi].p = f.rho_air * g_ * (H_ - product_level_);
      f.ambient[x_hi].rho = f.rho;
      f.ambient[x_hi].origin = {0.0, product_level_, 0.0};
      f.ambient[x_hi].alpha = 1.0;  // the line's suspension flows back in, not the air of a screen cell
    }
    if (vent_) f.ambient[y_hi].alpha = 0.0;  // the atmosphere's air
    f.one_way[x_hi] = wall_cols_ > 0 && scene.get_bool("mill.screen_one_way");
    level_ = scene.get_real("mill.suspension_level");
    if (!(level_ <= H_)) scene.error("mill.suspension_level", "above the lid (grid.hi[1])");
    MillCouplingOptions m;
    m.law = drag_law(scene.get_string("mill.drag_law"));
    m.bead_density = rho_bead_;
    m.bead_diameter = d_;
    m.implicit = scene.get_string("mill.drag_scheme") == "implicit";
    m.fluctuation_damping = scene.get_bool("mill.fluctuation_damping");
    m.buoyancy = scene.get_bool("mill.buoyancy");
    m.displaced_volume = scene.get_bool("mill.displaced_volume");
    cfl_ = scene.get_real("time.cfl");
    dt_fixed_ = scene.get_real("time.dt");
    scene.throw_if_errors();
    try {
      fluid_ = std::make_unique<NsStepper>(store_, fbc_, f);
      beads_ = std::make_unique<GranularStepper>(store_, bbc_, b);
      mill_ = std::make_unique<MillStepper>(store_, fbc_, *fluid_, *beads_, m);
    } catch (const std::invalid_argument& e) {
      scene.error("mill", e.what());
      scene.throw_if_errors();
    }
    for (const auto& [n, unit] : std::vector<std::pair<const char*, const char*>>{
             {"b_phi", "1"}, {"m_visc_power_f", "W/m^3"}, {"m_gran_power", "W/m^3"}, {"m_tau_f", "Pa"}, {"m_tau_b", "Pa"}})
      store_.add(n, unit);
    rtd_ = scene.get_bool("mill.residence_time");
    if (rtd_ && wall_cols_ == 0) scene.error("mill.residence_time", "needs a feed: mill.throughput > 0");
    scene.throw_if_errors();
    if (rtd_) {
      // The steps' liquid volumes through each face, their sums over the window (state: a
      // restart continues the sums; the screen's faces, the x faces' last, in a cell field), and
      // the liquid volume's integral over the window per cell.
      window_ = 0.5 * scene.get_real("time.t_end");
      for (const char* n : {"m_liquid_step_x", "m_liquid_step_y", "m_liquid_sum_x", "m_liquid_sum_y", "m_liquid_sum_x_last"})
        store_.add(n, "m^3");
      store_.add("m_liquid_volume_time", "m^3 s");
      fluid_->set_liquid_flux_out({store_["m_liquid_step_x"].view(), store_["m_liquid_step_y"].view(), View{}});
    }
    hmin_ = std::min(grid_.h[0], grid_.h[1]);
    u_scale_ = std::max({std::sqrt(g_ * H_), 0.2 * omega_ * r_disk_, 1e-3});
  }

  std::string name() const override { return "mill"; }
  FieldStore& fields() override { return store_; }
  std::vector<std::string> output_fields() const override {
    return {"f_alpha", "f_u", "f_v", "f_w", "f_p", "b_rho", "b_phi", "b_u", "b_v", "b_w", "b_T", "b_P",
            "m_beta", "m_drag_power", "m_visc_power_f", "m_gran_power", "m_tau_f", "m_tau_b"};
  }
  std::vector<SnapshotVector> output_vectors() const override {
    return {{"fluid_velocity", {"f_u", "f_v", ""}}, {"bead_velocity", {"b_u", "b_v", ""}}};
  }
  std::vector<std::string> state_fields() const override {
    std::vector<std::string> s = fluid_->state();
    for (const auto& n : beads_->state()) s.push_back(n);
    if (rtd_)
      for (const char* n : {"m_liquid_sum_x", "m_liquid_sum_y", "m_liquid_sum_x_last", "m_liquid_volume_time"}) s.push_back(n);
    return s;
  }
  void set_output_dir(const std::string& dir) override { dir_ = dir; }

  void initialise() override {
    settle_beads();
    const Grid g = grid_;
    const View a = store_["f_alpha"].view();
    const double level = level_;
    parallel_for("mill_initial_alpha", cell_box(g.n), [=](int i, int j, int k) {
      a(i, j, k) = std::clamp((level - g.face(1, j)) / g.h[1], 0.0, 1.0);
    });
  }
  void prepare() override {
    set_spin(0.0);
    beads_->prepare();
    fluid_->project_initial();
    after_commit();
    energy0_ = energy();
    last_ = rates();
    series_.push_back(row(0.0));
  }
  void restarted(long long step) override {
    steps_ = step;
    fluid_->restored(step);
    beads_->update_pressure();
  }
  std::map<std::string, double> checkpoint_reals() const override {
    return {{"t", t_now_}, {"energy0", energy0_}, {"work", work_}, {"dissipated_f", diss_f_}, {"dissipated_g", diss_g_},
            {"dissipated_d", diss_d_}, {"unconverged", double(unconverged_)}, {"energy_out", energy_out_}, {"mass_in", mass_in_},
            {"mass_out", mass_out_}, {"suspension_in", suspension_in_}, {"suspension_out", suspension_out_}, {"window_time", window_time_},
            {"buoyancy_work", buoyancy_work_}, {"floor_heat", floor_heat_}, {"work_laplacian_flux", work_laplacian_},
            {"loss_transport_fluid", loss_transport_f_}, {"loss_transport_beads", loss_transport_b_},
            {"loss_cells_from_faces", loss_cells_from_faces_}, {"heat_withheld", heat_withheld_},
            {"rotor_impulse", rotor_impulse_}, {"housing_impulse", housing_impulse_}, {"displacement_work", displacement_work_},
            {"suspension_displaced", suspension_displaced_}, {"screen_one_way", fluid_->options().one_way[x_hi] ? 1.0 : 0.0},
            {"screen_volume_in", screen_in_}, {"books_made_min", made_min_}};
  }
  std::string restart_refusal(const std::map<std::string, double>& r) const override {
    if (!r.count("work_laplacian_flux"))
      return "was written before the mill booked the shaft's torque from the wall's traction (2026-12-24): its shaft work "
             "and mill.csv rows hold the Laplacian flux's booking, which the run would go on mixing with the new one; run the "
             "scene again from its start";
    if (!r.count("loss_transport_fluid") || !r.count("heat_withheld"))
      return "was written before the mill booked the schemes' losses and the heat withheld from partly empty cells "
             "(2026-12-24): its mill.csv rows lack their columns, and the run would book them from the restart only; run the "
             "scene again from its start";
    if (!r.count("rotor_impulse") || !r.count("housing_impulse"))
      return "was written before the mill booked the beads' shaft work as their step applied it (2026-12-24): its work "
             "is a trapezoid of the state's tractions, which the run would go on mixing with the new booking; run the scene "
             "again from its start";
    if (!r.count("screen_one_way") && wall_cols_ > 0 && fluid_->options().one_way[x_hi])
      return "was written before the screen's faces became check valves (mill.screen_one_way, 2026-12-25): its screen "
             "was a plain pressure outlet, and the run would go on with the valves; run the scene again from its start, or "
             "restart it with mill.screen_one_way = false";
    if (r.count("screen_one_way") && (r.at("screen_one_way") != 0.0) != fluid_->options().one_way[x_hi])
      return std::string("was written with mill.screen_one_way = ") + (r.at("screen_one_way") != 0.0 ? "true" : "false") +
             ", which this run's scene does not have: the screen would change mid-run; restart with the key as it was";
    if (!r.count("displacement_work") || !r.count("suspension_displaced"))
      return "was written before the mill.csv rows gained the displaced volume's work (2026-12-24): the run would read "
             "none of its rows back; run the scene again from its start";
    return {};
  }
  void restore_reals(const std::map<std::string, double>& r) override {
    auto get = [&](const char* k, double& v) {
      if (auto it = r.find(k); it != r.end()) v = it->second;
    };
    get("t", t_now_);
    get("energy0", energy0_);
    get("work", work_);
    get("dissipated_f", diss_f_);
    get("dissipated_g", diss_g_);
    get("dissipated_d", diss_d_);
    get("energy_out", energy_out_);
    get("mass_in", mass_in_);
    get("mass_out", mass_out_);
    get("suspension_in", suspension_in_);
    get("suspension_out", suspension_out_);
    get("window_time", window_time_);
    get("buoyancy_work", buoyancy_work_);
    get("floor_heat", floor_heat_);
    get("work_laplacian_flux", work_laplacian_);
    get("loss_transport_fluid", loss_transport_f_);
    get("loss_transport_beads", loss_transport_b_);
    get("loss_cells_from_faces", loss_cells_from_faces_);
    get("heat_withheld", heat_withheld_);
    get("rotor_impulse", rotor_impulse_);
    get("housing_impulse", housing_impulse_);
    get("displacement_work", displacement_work_);
    get("suspension_displaced", suspension_displaced_);
    get("screen_volume_in", screen_in_);
    if (rtd_) {
      // The sums' last x faces (the screen's) back from their cells.
      const View F = store_["m_liquid_sum_x"].view();
      const ConstView C = store_["m_liquid_sum_x_last"].view();
      for (int j = 0; j < grid_.n[1]; ++j) F(grid_.n[0], j) = C(grid_.n[0] - 1, j);
    }
    double u = 0;
    get("unconverged", u);
    unconverged_ = (long long)u;
    set_spin(t_now_);
    after_commit();
    last_ = rates();
    read_back_series();
    // The books' running minimum (books_make_energy); a checkpoint without it gives the restart's
    // own, at most 0.
    made_min_ = std::min(0.0, books_made(series_.back()));
    get("books_made_min", made_min_);
  }
  void checkpointed() override { write_series(); }

  DtLimit stable_dt(double) override {
    if (dt_fixed_ > 0) return {dt_fixed_, "fixed dt"};
    std::string limit;
    double dt = mill_->stable_dt(cfl_, limit);
    // From rest the flow is bounded by its scales: the beads' free fall over the chamber and a
    // fifth of the disks' rim speed (the secondary flow in r, z; the swirl needs no CFL).
    const double ds = cfl_ * hmin_ / u_scale_;
    if (ds < dt) {
      dt = ds;
      limit = "velocity-scale CFL";
    }
    char buf[128];
    std::snprintf(buf, sizeof buf, "%s %.3g", limit.c_str(), cfl_);
    return {dt, buf};
  }
  void step(double t, double dt) override {
    if (!(kinetic_scale_ > 0)) kinetic_scale_ = kinetic_scale();  // (the first step's state: the start's, or a restart's)
    set_spin(t);
    const SolveStats st = mill_->step(dt);
    if (!st.converged || !beads_->last_stats().converged) ++unconverged_;
    t_next_ = t + dt;
    dt_ = dt;
    // The buoyancy's power at the candidate's end, with the accelerations the step ran with: the
    // runaway check and commit() book the step's work with it (after_commit() then refreshes the
    // accelerations from the new pressure for the next step).
    buoyancy_end_ = mill_->options().buoyancy ? buoyancy_power("b_rho__next", "b_u__next", "b_v__next") : 0.0;
  }
  std::vector<std::pair<std::string, std::string>> candidates() const override {
    auto c = fluid_->monitored();
    for (const auto& p : beads_->monitored()) c.push_back(p);
    return c;
  }
  // The buoyancy's power on the beads [W] with the accelerations in m_buoyancy_x/y (from the
  // fluid's pressure at the last step's end, which the step then runs with): the beads' momentum
  // gains rho_b a on each face, per cell the mean of its two faces. From the committed fields or
  // the candidate's.
  double buoyancy_power(const char* rho_name, const char* u_name, const char* v_name) const {
    const Grid g = grid_;
    const ConstView ax = store_[std::string("m_buoyancy_x")].cview(), ay = store_[std::string("m_buoyancy_y")].cview();
    const ConstView rho = store_[std::string(rho_name)].cview(), vx = store_[std::string(u_name)].cview(),
                    vy = store_[std::string(v_name)].cview();
    return parallel_reduce("mill_buoyancy_power", cell_box(g.n), 0.0, [](double a, double b) { return a + b; },
                           [=](int i, int j, int k) {
                             const double a0 = 0.5 * (ax(i, j, k) + ax(i + 1, j, k)), a1 = 0.5 * (ay(i, j, k) + ay(i, j + 1, k));
                             return rho(i, j, k) * (vx(i, j, k) * a0 + vy(i, j, k) * a1) * g.cell_volume(i, j, k);
                           });
  }
  std::string candidate_problem() const override {
    std::string problem = mill_->candidate_problem();
    if (!problem.empty()) return problem;
    // The candidate's books, as commit() would book them (the fluid's share of the step's work,
    // viscous dissipation and outflux from the state's rates): a step that makes energy from
    // nothing is caught before it is committed.
    {
      const GranularStepStats& bs = beads_->last_stats();
      const TemperatureLedger& heat = bs.temperature;
      const double W = work_ + last_.power_f * dt_ + bs.turning_work;
      const double D = diss_f_ + diss_g_ + diss_d_ + last_.visc_f * dt_ + heat.dissipated + heat.sunk + mill_->last_drag_dissipation();
      const double F = energy_out_ + last_.outflux * dt_;
      const double S = buoyancy_work_ + 0.5 * (last_.buoyancy + buoyancy_end_) * dt_ + displacement_work_ + mill_->last_displacement_work() +
                       floor_heat_ + heat.floor_added;
      const Energy e = energy_parts(true);
      const double made = books_made(e.total(), W, D, F, S);
      if (books_make_energy(made, made_min_, W, kinetic_scale_)) {
        const double low = std::min(made_min_, 0.0);
        char buf[720];
        std::snprintf(buf, sizeof buf,
                      "the energy books made %.4g J from nothing since their lowest, %.4g J (the phases' energy gained, dissipated "
                      "and carried out, less what the shaft and the sources put in), more than the bound 0.01 (|W| + K) = %.4g J "
                      "with the shaft's work W = %.4g J and the mill's kinetic energy scale K = %.4g J: a numerical instability, "
                      "the beads' kinetic energy now %.4g J and their thermal energy %.4g J (docs/mill.md, known limits)",
                      made - low, low, books_bound(W, kinetic_scale_), W, kinetic_scale_, e.ke_b, e.thermal);
        return buf;
      }
    }
    if (!mill_->options().buoyancy) return problem;
    // The buoyancy's work with the candidate step's share, as commit() books it: a runaway is
    // caught before the step that crosses the threshold is committed, so the last good state is
    // short of it.
    const double work = buoyancy_work_ + 0.5 * (last_.buoyancy + buoyancy_end_) * dt_;
    if (buoyancy_runs_away(work, work_, energy0_)) {
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "the buoyancy runs away: it would have done %.4g J of work on the beads against the shaft's %.4g J (the fluid "
                    "feels no reaction to -phi_b grad p, so nothing bounds the feedback of the fluid's pressure on the beads; "
                    "docs/mill.md, known limits)",
                    work, work_);
      problem = buf;
    }
    return problem;
  }
  void commit() override {
    const double drag = mill_->last_drag_dissipation();
    screen_in_ += screen_inflow() * dt_;  // (the state's faces: the ones the step's VOF moved by)
    mill_->commit();
    ++steps_;
    t_now_ = t_next_;
    set_spin(t_now_);  // the rotor's state at the new time (its torque below)
    after_commit();
    const Rates now = rates();
    // The shaft's work: the beads' as their step applied the turning solids' force (their
    // predictor's, GranularStepStats::turning_work), the fluid's a trapezoid of its state's
    // tractions. (A trapezoid of the beads' state tractions over-counted the work their step took
    // in, by 1.3 % of the closed chamber's at CFL 0.1 and 2.5 % at 0.2: docs/mill.md.)
    const GranularStepStats& bs = beads_->last_stats();
    work_ += 0.5 * (last_.power_f + now.power_f) * dt_ + bs.turning_work;
    rotor_impulse_ += -0.5 * (last_.torque_f + now.torque_f) * dt_ + bs.turning_torque * dt_;
    housing_impulse_ += 0.5 * (last_.torque_stator_f + now.torque_stator_f) * dt_ + bs.resting_torque * dt_;
    work_laplacian_ += 0.5 * (last_.power_laplacian + now.power_laplacian) * dt_;
    diss_f_ += 0.5 * (last_.visc_f + now.visc_f) * dt_;
    // The beads' dissipation and the liquid's damping of their fluctuations as the temperature
    // step removed them (its ledger), and the heat its floor added: a trapezoid of 3/2 rho eps T
    // at the step's ends under-counted what the exponential step removes, by 1.1 % of the
    // shaft's work in the closed chamber at CFL 0.1 (docs/mill.md).
    const TemperatureLedger& heat = bs.temperature;
    diss_g_ += heat.dissipated;
    floor_heat_ += heat.floor_added;
    heat_withheld_ += heat.withheld;
    diss_d_ += drag + heat.sunk;
    energy_out_ += 0.5 * (last_.outflux + now.outflux) * dt_;
    // What the schemes took (MillStepper::last_cells_from_faces_energy and the steppers'
    // transport energies): the fluid's transport also carried kinetic energy through the open
    // faces, which energy_out books.
    loss_transport_f_ -= fluid_->last_transport_energy() + 0.5 * (last_.kinetic_outflux + now.kinetic_outflux) * dt_;
    loss_transport_b_ -= bs.transport_energy;
    loss_cells_from_faces_ -= mill_->last_cells_from_faces_energy();
    buoyancy_work_ += 0.5 * (last_.buoyancy + buoyancy_end_) * dt_;  // (step(): the step's accelerations)
    displacement_work_ += mill_->last_displacement_work();  // (the step's own pressure: MillStepper::displacement_work)
    suspension_displaced_ += mill_->last_displaced_liquid();
    if (const VofAdvection* vof = fluid_->vof()) {
      // What the step's VOF moved through the open faces, as suspension and air.
      const auto& liquid = vof->boundary_liquid();
      const auto& volume = vof->boundary_volume();
      const double rs = fluid_->options().rho, ra = fluid_->options().rho_air;
      for (int f : {x_hi, y_lo, y_hi}) {
        const double l = liquid[std::size_t(f)], m = rs * l + ra * (volume[std::size_t(f)] - l);
        if (f == y_lo) {  // the feed: what left through it came in
          mass_in_ -= m;
          suspension_in_ -= l;
        } else {
          mass_out_ += m;
          suspension_out_ += l;
        }
      }
    }
    last_ = now;
    if (rtd_ && t_now_ - dt_ >= window_ * (1.0 - 1e-12)) add_to_window();
    series_.push_back(row(t_now_));
    made_min_ = std::min(made_min_, books_made(series_.back()));
  }
  double reference_scale(const std::string& f) const override {
    if (f == "b_rho") return beads_->options().material.rho_cp;
    if (f == "f_alpha") return 1.0;
    if (f == "b_T") return std::max(T0_, omega_ * omega_ * r_disk_ * r_disk_);
    return std::max(omega_ * R_, std::sqrt(g_ * H_));
  }
  std::vector<std::string> warnings() const override {
    std::vector<std::string> w;
    if (cfl_ > 0.1) w.push_back("time.cfl = " + std::to_string(cfl_) + ": the swirling free surface at 1000:1 blew up at 0.2 (docs/mill.md)");
    if (vent_ && wall_cols_ > 0 && product_level_ < screen_hi_)
      w.push_back("mill.vent with a free discharge at the screen (mill.product_level at or below it): the suspension drains "
                  "to the screen (docs/mill.md, the vent)");
    return w;
  }

  std::vector<Result> results(double) override {
    std::vector<Result> r;
    const Row& last = series_.back();
    r.push_back({"steps", double(steps_), "1"});
    r.push_back({"unconverged_steps", double(unconverged_), "1"});
    r.push_back({"rpm", omega_ * 60.0 / (2.0 * pi), "1/min"});
    r.push_back({"torque", last.torque_f + last.torque_b, "N m"});
    r.push_back({"torque_fluid", last.torque_f, "N m"});
    r.push_back({"torque_beads", last.torque_b, "N m"});
    r.push_back({"power", last.power, "W"});
    // Over the second half of the run: the steady power and the balance's closure there.
    // (the first row at or after half the run's time: rows are per step, not evenly spaced)
    std::size_t half = 0;
    while (half + 1 < series_.size() && series_[half].t < 0.5 * last.t) ++half;
    const Row& mid = series_[half];
    const double span = last.t - mid.t;
    if (span > 0) {
      const double W = last.work - mid.work, D = (last.diss_f - mid.diss_f) + (last.diss_g - mid.diss_g) + (last.diss_d - mid.diss_d);
      // The volume-averaged options' work: the buoyancy's on the beads, the pressure's on the displaced volume.
      const double Bb = last.buoyancy_work - mid.buoyancy_work, Bd = last.displacement_work - mid.displacement_work;
      const double dE = last.energy - mid.energy, F = last.energy_out - mid.energy_out, B = Bb + Bd, Q = last.floor_heat - mid.floor_heat;
      r.push_back({"power_mean_second_half", W / span, "W"});
      // The power the rotor's faces would give with the Laplacian flux mu dw/dr on the radial ones
      // instead of the wall's traction (a diagnostic: docs/mill.md, the shaft's traction).
      r.push_back({"power_laplacian_flux_second_half", (last.work_laplacian - mid.work_laplacian) / span, "W"});
      // How steady the power is there: the change between the window's halves and the batch
      // means' standard error (ten batches), both over the mean (core/window_rate.hpp).
      std::vector<double> ts, ws;
      ts.reserve(series_.size());
      ws.reserve(series_.size());
      for (const Row& row : series_) {
        ts.push_back(row.t);
        ws.push_back(row.work);
      }
      const WindowRate steady = window_rate(ts, ws, mid.t, last.t, 10);
      r.push_back({"power_drift_second_half", steady.drift, "1"});
      r.push_back({"power_batch_sem_second_half", steady.batch_sem, "1"});
      r.push_back({"energy_balance_second_half", W != 0 ? (W + B + Q - D - dE - F) / W : 0.0, "1"});
      // The schemes' losses there (Row), and what the balance leaves open beyond them.
      const double Lf = last.loss_transport_f - mid.loss_transport_f, Lb = last.loss_transport_b - mid.loss_transport_b,
                   Lc = last.loss_cells_from_faces - mid.loss_cells_from_faces;
      r.push_back({"loss_transport_fluid_second_half", W != 0 ? Lf / W : 0.0, "1"});
      r.push_back({"loss_transport_beads_second_half", W != 0 ? Lb / W : 0.0, "1"});
      r.push_back({"loss_cells_from_faces_second_half", W != 0 ? Lc / W : 0.0, "1"});
      r.push_back({"energy_balance_beyond_scheme_losses_second_half", W != 0 ? (W + B + Q - D - dE - F - Lf - Lb - Lc) / W : 0.0, "1"});
      // The heat the partly empty cells' fill scaling withheld (mill.partly_empty_heating), and
      // what stays open beyond it too.
      const double Hw = last.heat_withheld - mid.heat_withheld;
      r.push_back({"heat_withheld_second_half", W != 0 ? Hw / W : 0.0, "1"});
      r.push_back({"energy_balance_beyond_booked_losses_second_half", W != 0 ? (W + B + Q - D - dE - F - Lf - Lb - Lc - Hw) / W : 0.0, "1"});
      r.push_back({"floor_heat_second_half", W != 0 ? Q / W : 0.0, "1"});
      if (mill_->options().buoyancy) r.push_back({"buoyancy_work_second_half", W != 0 ? Bb / W : 0.0, "1"});
      if (mill_->options().displaced_volume) r.push_back({"displacement_work_second_half", W != 0 ? Bd / W : 0.0, "1"});
      r.push_back({"energy_outflow_second_half", W != 0 ? F / W : 0.0, "1"});
      r.push_back({"dissipation_share_fluid", D > 0 ? (last.diss_f - mid.diss_f) / D : 0.0, "1"});
      r.push_back({"dissipation_share_granular", D > 0 ? (last.diss_g - mid.diss_g) / D : 0.0, "1"});
      r.push_back({"dissipation_share_drag", D > 0 ? (last.diss_d - mid.diss_d) / D : 0.0, "1"});
      // The angular momentum's balance there: the rotor's and the housing's angular impulses on
      // the phases (booked as the work: the beads' as their step applied them, the fluid's a
      // trapezoid of its state's tractions) against the change of theirs.
      double J_rotor = last.rotor_impulse - mid.rotor_impulse, J_stator = last.housing_impulse - mid.housing_impulse, W_empty = 0, P_state = 0;
      for (std::size_t q = half + 1; q < series_.size(); ++q) {
        const double dt = series_[q].t - series_[q - 1].t;
        W_empty += 0.5 * (series_[q].power_partly_empty + series_[q - 1].power_partly_empty) * dt;
        P_state += 0.5 * (series_[q].power + series_[q - 1].power) * dt;
      }
      r.push_back({"torque_stator_mean_second_half", J_stator / span, "N m"});
      // The power a trapezoid of the state's tractions gives (the power column; until 2026-12-24
      // the booked work): a diagnostic of the time step's error in it.
      r.push_back({"power_state_tractions_second_half", P_state / span, "W"});
      // (A closed mill's: a fed one's feed and screen carry angular momentum, not booked.)
      if (wall_cols_ == 0)
        r.push_back({"angular_momentum_balance_second_half",
                     J_rotor != 0 ? (J_rotor + J_stator - (last.angular_momentum - mid.angular_momentum)) / J_rotor : 0.0, "1"});
      // The share of the shaft's work done on the beads of partly empty cells (Rates::power_partly_empty,
      // a trapezoid of the state's tractions, over the booked work).
      r.push_back({"power_partly_empty_second_half", W != 0 ? W_empty / W : 0.0, "1"});
    }
    r.push_back({"work", last.work, "J"});
    r.push_back({"energy_initial", energy0_, "J"});
    r.push_back({"energy_change", last.energy - energy0_, "J"});
    r.push_back({"dissipated", last.diss_f + last.diss_g + last.diss_d, "J"});
    if (mill_->options().buoyancy) r.push_back({"buoyancy_work", last.buoyancy_work, "J"});
    if (mill_->options().displaced_volume) r.push_back({"displacement_work", last.displacement_work, "J"});
    r.push_back({"dissipated_granular", last.diss_g, "J"});
    r.push_back({"floor_heat", last.floor_heat, "J"});
    r.push_back({"energy_balance", last.work != 0 ? (last.work + last.buoyancy_work + last.displacement_work + last.floor_heat - (last.diss_f + last.diss_g + last.diss_d) - (last.energy - energy0_) - last.energy_out) / last.work : 0.0, "1"});
    r.push_back({"throughput", inflow_volume_rate_ * fluid_->options().rho * 3600.0, "kg/h"});
    r.push_back({"mass_in", last.mass_in, "kg"});
    r.push_back({"mass_out", last.mass_out, "kg"});
    {
      // The suspension's volume inside changes by what the VOF moved in and out (round-off and the projection's tolerance).
      // (With mill.displaced_volume the liquid also gains what the divergence of its faces adds.)
      const double change = last.suspension - series_.front().suspension,
                   booked = suspension_in_ - suspension_out_ + suspension_displaced_;
      r.push_back({"suspension_volume_in", suspension_in_, "m^3"});
      r.push_back({"suspension_volume_out", suspension_out_, "m^3"});
      // What came in through the screen, suspension and air, by the faces the VOF moved with (a
      // one-way screen's valves act on the last step's flow: a face that turns inward lets one
      // step in).
      r.push_back({"screen_volume_in", screen_in_, "m^3"});
      if (mill_->options().displaced_volume) r.push_back({"suspension_volume_displaced", suspension_displaced_, "m^3"});
      r.push_back({"suspension_volume_unbooked_relative", (change - booked) / series_.front().suspension, "1"});
    }
    if (wall_cols_ > 0 && last.power > 0) {
      const double steady = span > 0 ? (last.work - mid.work) / span : last.power;
      // kWh per tonne of suspension fed: W / (kg/s) = J/kg, and 1 kWh/t = 3.6e6 J / 1000 kg = 3600 J/kg.
      r.push_back({"specific_energy", steady / (inflow_volume_rate_ * fluid_->options().rho) / 3600.0, "kWh/t"});
    }
    r.push_back({"screen_rho_max_over_rho_cp", last.screen_rho_max / beads_->options().material.rho_cp, "1"});
    r.push_back({"screen_rho_mean_over_rho_cp", last.screen_rho_mean / beads_->options().material.rho_cp, "1"});
    residence_time_results(r);
    r.push_back({"bead_mass", last.bead_mass, "kg"});
    r.push_back({"open_volume", open_volume(), "m^3"});
    r.push_back({"bead_mass_change_relative", (last.bead_mass - series_.front().bead_mass) / series_.front().bead_mass, "1"});
    r.push_back({"suspension_volume_change_relative", (last.suspension - series_.front().suspension) / series_.front().suspension, "1"});
    r.push_back({"air_volume_change_relative",
                 series_.front().air > 0 ? (last.air - series_.front().air) / series_.front().air : 0.0, "1"});
    r.push_back({"bead_fraction_max", last.rho_max / rho_bead_, "1"});
    r.push_back({"bead_rho_max_over_rho_cp", last.rho_max / beads_->options().material.rho_cp, "1"});
    const auto speeds = max_speeds();
    r.push_back({"fluid_speed_max", speeds.first, "m/s"});
    r.push_back({"bead_speed_max", speeds.second, "m/s"});
    r.push_back({"kinetic_energy_fluid", last.ke_f, "J"});
    r.push_back({"kinetic_energy_beads", last.ke_b, "J"});
    return r;
  }
  void write_files(const std::string&) override { write_series(); }

 private:
  struct Rates {
    double power = 0, torque_f = 0, torque_b = 0, visc_f = 0;
    double power_f = 0;  // the fluid's part of power [W]
    double torque_stator_f = 0;  // the fluid's part of torque_stator [N m]
    double power_laplacian = 0;  // with the Laplacian flux mu dw/dr on the rotor's radial faces [W] (a diagnostic)
    double torque_stator = 0;    // the torque the housing (walls at rest, both phases) exerts on the phases [N m]
    // The beads' power through the rotor's faces of partly empty cells (rho < rho_floor, where the
    // granular model is regularised: docs/granular.md, floors) [W].
    double power_partly_empty = 0;
    double buoyancy = 0;  // the work rate of the buoyancy on the beads [W] (mill.buoyancy)
    double outflux = 0;  // the fluid's energy leaving through the open faces [W]: (rho |u|^2 / 2 + rho g z + p) U A
    double kinetic_outflux = 0;  // its kinetic part, rho |u|^2 / 2 U A [W]
  };
  static constexpr int columns = 42;
  struct Row {
    double t, omega, torque_f, torque_b, power, ke_f, ke_b, pe, thermal, energy, visc_f, gran, drag_rate, work, diss_f, diss_g,
        diss_d, bead_mass, suspension, air, rho_max, energy_out, mass_in, mass_out, suspension_out, screen_rho_max, screen_rho_mean;
    double buoyancy_work;
    double floor_heat;  // the heat the beads' temperature floor added [J]
    double work_laplacian;  // the shaft's work with the Laplacian flux on the rotor's radial faces [J] (a diagnostic)
    double torque_stator;     // the housing's torque on the phases [N m]
    double angular_momentum;  // both phases' [N m s]
    double power_partly_empty;  // Rates::power_partly_empty [W]
    // The schemes' losses [J]: the kinetic energy the fluid's and the beads' momentum transport
    // took beyond what the fluid's carried out through the open faces, and what cells_from_faces took.
    double loss_transport_f, loss_transport_b, loss_cells_from_faces;
    double heat_withheld;  // the heat the partly empty cells' fill scaling kept from them [J] (TemperatureLedger::withheld)
    double rotor_impulse;    // the rotor's angular impulse on both phases [N m s], booked as the work
    double housing_impulse;  // the housing's [N m s], booked as the rotor's
    double displacement_work;  // the pressure's work on the displaced volume [J] (mill.displaced_volume)
    double screen_closed;      // the screen's faces its valves closed for the last step (mill.screen_one_way)
    double screen_in;          // the volume that entered through the screen [m^3] (suspension and air)
  };

  // How the fluid's velocity meets each face of the box, for the derived stresses and the
  // dissipation: a wall value (no-slip walls 0, the feed's normal velocity), or no gradient (the
  // axis, a free-slip lid's tangential components, an outflow face).
  struct Boundaries {
    BcType type[4];
    double feed;  // the inflow's normal velocity [m/s]
    bool takes_wall(int face, int c) const {
      const BcType t = type[face];
      if (t == BcType::axis || t == BcType::outflow) return false;
      if (t == BcType::free_slip) return c == face / 2;
      return true;
    }
    double wall_velocity(int face, int c) const { return type[face] == BcType::inflow && c == face / 2 ? feed : 0.0; }
  };
  Boundaries boundaries() const {
    return {{fbc_.face[0].type, fbc_.face[1].type, fbc_.face[2].type, fbc_.face[3].type}, fbc_.face[y_lo].velocity[1]};
  }

  double spin_at(double t) const { return ramp_ > 0 ? omega_ * std::min(1.0, t / ramp_) : omega_; }
  // The rotor at Omega(t) in both phases: only when it changed (each step of the ramp, then never:
  // a step calls it for its start and the commit for its end, the same time twice).
  void set_spin(double t) {
    if (spin_set_ && spin_at(t) == spin_now_) return;
    spin_set_ = true;
    spin_now_ = spin_at(t);
    std::vector<double> om(grid_.cells(), 0.0);
    for (std::size_t q = 0; q < om.size(); ++q) om[q] = rotor_[q] ? spin_now_ : 0.0;
    fluid_->set_solid(solid_, om);
    beads_->set_solid(solid_, om);
  }

  // The beads at rest, settled: the discrete hydrostatic balance the granular stepper's faces
  // hold, P(rho_j) - P(rho_{j+1}) = g h max((rho_j + rho_{j+1}) / 2, rho_floor), from a surface
  // row partly filled at rho_co down to the floor, the same in every open cell of a row (a
  // pressure uniform across the row is at rest around the disks too); the surface's height is
  // found by bisection so that the beads' mass is mill.bead_filling of the open volume at rho_co.
  std::vector<double> settled_rows(double s) const {
    const granular::Material m = beads_->options().material;
    const int n = grid_.n[1];
    std::vector<double> rho(std::size_t(n), 0.0);
    const int js = std::min(int(s), n - 1);
    rho[std::size_t(js)] = (s - js) * m.rho_co;
    const double floor = beads_->options().rho_floor, h = grid_.h[1], T = T0_;
    // With buoyancy the suspension at rest carries (rho_f / rho_bead) of the beads' weight.
    const double g = mill_->options().buoyancy ? g_ * (1.0 - fluid_->options().rho / mill_->options().bead_density) : g_;
    for (int j = js - 1; j >= 0; --j) {
      const double above = rho[std::size_t(j + 1)], P_above = granular::pressure(m, above, T);
      double lo = 0.0, hi = m.rho_cp * (1.0 - 1e-12);
      for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        const double need = P_above + g * h * std::max(0.5 * (mid + above), floor);
        (granular::pressure(m, mid, T) > need ? hi : lo) = mid;
      }
      rho[std::size_t(j)] = 0.5 * (lo + hi);
    }
    return rho;
  }
  double row_volume(int j) const {
    double V = 0;
    for (int i = 0; i < grid_.n[0]; ++i)
      if (!solid_[grid_.cell_index(i, j, 0)]) V += grid_.cell_volume(i, j, 0);
    return V;
  }
  double open_volume() const {
    double open = 0;
    for (int j = 0; j < grid_.n[1]; ++j) open += row_volume(j);
    return open;
  }
  void settle_beads() {
    const double open = open_volume();
    const double target = filling_ * beads_->options().material.rho_co * open;
    auto mass = [&](double s) {
      const auto rho = settled_rows(s);
      double M = 0;
      for (int j = 0; j < grid_.n[1]; ++j) M += rho[std::size_t(j)] * row_volume(j);
      return M;
    };
    double lo = 0.0, hi = grid_.n[1] - 1e-9;
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      (mass(mid) > target ? hi : lo) = mid;
    }
    const double top = 0.5 * (lo + hi) * grid_.h[1];
    // The buoyant weight holds under the suspension only.
    if (mill_->options().buoyancy && top > level_)
      throw SceneError({"mill.buoyancy: the settled beads (top " + std::to_string(top) +
                        " m) would stand above mill.suspension_level, where the buoyancy of the settled start does not hold "
                        "(a lower mill.bead_filling or a higher mill.suspension_level)"});
    const auto rho = settled_rows(0.5 * (lo + hi));
    const View rb = store_["b_rho"].view(), T = store_["b_T"].view();
    for (int j = 0; j < grid_.n[1]; ++j)
      for (int i = 0; i < grid_.n[0]; ++i) {
        const bool s = solid_[grid_.cell_index(i, j, 0)];
        rb(i, j) = s ? 0.0 : rho[std::size_t(j)];
        T(i, j) = T0_;
      }
  }

  // The derived output fields of the current state: phi_b, the dissipation rates, the shear stresses.
  void after_commit() {
    mill_->update_fields();
    const Grid g = grid_;
    const granular::Material m = beads_->options().material;
    const ConstView rho = store_["b_rho"].view(), T = store_["b_T"].view(), mu = store_["f_mu"].view();
    const ConstView open = store_["f_fluid"].view();
    const View phi = store_["b_phi"].view(), vf = store_["m_visc_power_f"].view(), gp = store_["m_gran_power"].view();
    const View tf = store_["m_tau_f"].view(), tb = store_["m_tau_b"].view();
    const ConstView fu[3] = {store_["f_u"].view(), store_["f_v"].view(), store_["f_w"].view()};
    const ConstView bu[3] = {store_["b_u"].view(), store_["b_v"].view(), store_["b_w"].view()};
    const double rho_bead = rho_bead_, floor = beads_->options().rho_floor;
    const double spin = spin_now_;
    const unsigned char* rotor = rotor_.data();
    const Boundaries bk = boundaries();
    parallel_for("mill_derived", cell_box(g.n), [=](int i, int j, int k) {
      if (open(i, j, k) < 0.5) {
        phi(i, j, k) = vf(i, j, k) = gp(i, j, k) = tf(i, j, k) = tb(i, j, k) = 0.0;
        return;
      }
      const double r = g.centre(0, i);
      // Gradients from half differences, a wall or a solid taking its velocity at the face.
      auto gradients = [&](const ConstView (&u)[3], double (&gr)[3][3]) {
        for (int c = 0; c < 3; ++c)
          for (int d = 0; d < 3; ++d) gr[c][d] = 0.0;
        for (int c = 0; c < 3; ++c)
          for (int d = 0; d < 2; ++d) {
            double sum = 0.0;
            for (int side = 0; side < 2; ++side) {
              const int ni = i + (d == 0 ? (side ? 1 : -1) : 0), nj = j + (d == 1 ? (side ? 1 : -1) : 0);
              const bool outside = ni < 0 || nj < 0 || ni >= g.n[0] || nj >= g.n[1];
              const double sgn = side ? 1.0 : -1.0;
              if (!outside && open(ni, nj, k) > 0.5) {
                sum += sgn * (u[c](ni, nj, k) - u[c](i, j, k)) / g.h[d];
                continue;
              }
              const double rf = d == 0 ? g.face(0, side ? i + 1 : i) : r;
              double wall = 0.0;
              if (outside) {
                if (!bk.takes_wall(2 * d + side, c)) continue;  // no gradient across a free-slip lid's tangents or an open face
                wall = bk.wall_velocity(2 * d + side, c);
              } else if (c == 2 && rotor[g.cell_index(ni, nj, 0)]) {
                wall = spin * rf;
              }
              sum += sgn * (wall - u[c](i, j, k)) / (0.5 * g.h[d]);
            }
            gr[c][d] = 0.5 * sum;
          }
      };
      double gf[3][3], gb[3][3];
      gradients(fu, gf);
      gradients(bu, gb);
      const strain::Invariants sf = strain::axisymmetric(gf, fu[0](i, j, k) / r, fu[2](i, j, k) / r);
      const strain::Invariants sb = strain::axisymmetric(gb, bu[0](i, j, k) / r, bu[2](i, j, k) / r);
      const double rb = rho(i, j, k), t = T(i, j, k);
      const granular::Transport tr = granular::transport(m, rb, t);
      const double fill = std::min(1.0, rb / floor);
      phi(i, j, k) = rb / rho_bead;
      vf(i, j, k) = 2.0 * mu(i, j, k) * sf.kk;
      gp(i, j, k) = 1.5 * rb * tr.eps * t;
      // |tau| = sqrt(tau : tau / 2) of the deviatoric shear stress 2 eta kappa'.
      tf(i, j, k) = 2.0 * mu(i, j, k) * std::sqrt(std::max(0.0, 0.5 * (sf.kk - sf.div * sf.div / 3.0)));
      tb(i, j, k) = 2.0 * fill * tr.eta * std::sqrt(std::max(0.0, 0.5 * (sb.kk - sb.div * sb.div / 3.0)));
    });
  }

  // The rotor's torque and power from the wall stresses of both phases on its faces: on a radial
  // face the wall's traction tau_rtheta = mu r d(w/r)/dr (viscous::swirl_wall_traction), on an
  // axial one tau_ztheta = mu dw/dz, each over the half cell mu / (h / 2) the viscous operators
  // couple the wall with. (The Laplacian flux mu dw/dr, the implicit solve's split, is not the
  // wall's traction: it misses mu w / r, 3 % of the closed chamber's power; kept as a diagnostic,
  // power_laplacian.) And the fluid's viscous dissipation rate.
  Rates rates() const {
    Rates out;
    const Grid& g = grid_;
    const granular::Material m = beads_->options().material;
    const ConstView wf = store_["f_w"].view(), wb = store_["b_w"].view(), rho = store_["b_rho"].view(), T = store_["b_T"].view();
    // The fluid's viscosity on a face as its viscous step has it (kernels/mixture.hpp: the mean of
    // the two cells; a solid's or a wall's face takes the open cell's), from the state's cell mu:
    // the stepper's own face fields are work fields a restart does not restore.
    const ConstView mu_c = store_["f_mu"].view();
    auto mu_face = [&](int i, int j, int ni, int nj) {
      const bool inside = ni >= 0 && nj >= 0 && ni < g.n[0] && nj < g.n[1] && !solid_[g.cell_index(ni, nj, 0)];
      return inside ? mixture::face_viscosity(mu_c(i, j, 0), mu_c(ni, nj, 0)) : mu_c(i, j, 0);
    };
    const double floor = beads_->options().rho_floor;
    auto solid = [&](int i, int j) { return i >= 0 && j >= 0 && i < g.n[0] && j < g.n[1] && solid_[g.cell_index(i, j, 0)]; };
    auto rotor = [&](int i, int j) { return i >= 0 && j >= 0 && i < g.n[0] && j < g.n[1] && rotor_[g.cell_index(i, j, 0)]; };
    double rotor_hoop_f = 0.0;  // the fluid's mu w / r part of its radial faces' power [W]
    // The housing (its walls at rest: the chamber's wall and floor, the wall ring's solids) pulls
    // each phase's swirl back over the same half cell (at w = 0 the traction is the Laplacian
    // flux); with the rotor's, its torque closes the angular momentum's balance.
    const Boundaries bk = boundaries();
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        if (solid(i, j)) continue;
        const double fill = std::min(1.0, rho(i, j, 0) / floor), eta_b = fill * granular::transport(m, rho(i, j, 0), T(i, j, 0)).eta;
        for (int d = 0; d < 2; ++d)
          for (int side = 0; side < 2; ++side) {
            const int ni = i + (d == 0 ? (side ? 1 : -1) : 0), nj = j + (d == 1 ? (side ? 1 : -1) : 0);
            const bool outside = ni < 0 || nj < 0 || ni >= g.n[0] || nj >= g.n[1], turning = rotor(ni, nj);
            const bool housing = !outside && !turning && solid(ni, nj);
            // (Each phase's own walls: at the screen the beads meet a wall the liquid passes.)
            const bool fluid_wall = outside ? bk.takes_wall(2 * d + side, 2) : housing;
            const bool bead_wall = outside ? bbc_.face[std::size_t(2 * d + side)].type == BcType::no_slip : housing;
            if (!turning && !fluid_wall && !bead_wall) continue;
            const int fi = d == 0 ? (side ? i + 1 : i) : i, fj = d == 1 ? (side ? j + 1 : j) : j;
            const double rf = d == 0 ? g.face(0, fi) : g.centre(0, i), A = g.face_area(d, fi, fj, 0), half = 0.5 * g.h[d];
            const double muf = mu_face(i, j, ni, nj);
            if (!turning) {
              // (At rest the traction is the Laplacian flux on either kind of face.)
              const double tf = fluid_wall ? viscous::swirl_face_traction(d, muf, 0.0, wf(i, j, 0), half, rf, side == 0) : 0.0;
              const double tb = bead_wall ? viscous::swirl_face_traction(d, eta_b, 0.0, wb(i, j, 0), half, rf, side == 0) : 0.0;
              out.torque_stator += (tf + tb) * A * rf;
              out.torque_stator_f += tf * A * rf;
              continue;
            }
            const double wall = spin_now_ * rf;
            // The Laplacian flux's force on each phase, mu (u_wall - u) / (h / 2) A.
            const double Lf = muf * A / half * (wall - wf(i, j, 0)), Lb = eta_b * A / half * (wall - wb(i, j, 0));
            // The wall's traction's (the same on an axial face).
            const double Ff = A * viscous::swirl_face_traction(d, muf, wall, wf(i, j, 0), half, rf, side == 0);
            const double Fb = A * viscous::swirl_face_traction(d, eta_b, wall, wb(i, j, 0), half, rf, side == 0);
            // The rotor feels the opposite force: torque r F back.
            out.torque_f -= Ff * rf;
            out.torque_b -= Fb * rf;
            out.power += (Ff + Fb) * wall;
            out.power_f += Ff * wall;
            out.power_laplacian += (Lf + Lb) * wall;
            if (fill < 1.0) out.power_partly_empty += Fb * wall;
            rotor_hoop_f += (Ff - Lf) * wall;
          }
      }
    // The fluid's viscous dissipation, face by face as its viscous operator has it (the Laplacian
    // part with the hoop term; the transposed gradient is a boundary term for constant mu).
    const ConstView open = store_["f_fluid"].view(), mu = store_["f_mu"].view();
    const ConstView fu[3] = {store_["f_u"].view(), store_["f_v"].view(), store_["f_w"].view()};
    const double spin = spin_now_;
    double visc = 0.0;
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        if (open(i, j, 0) < 0.5) continue;
        const double r = g.centre(0, i), V = g.cell_volume(i, j, 0);
        visc += mu(i, j, 0) * V * (fu[0](i, j, 0) * fu[0](i, j, 0) + fu[2](i, j, 0) * fu[2](i, j, 0)) / (r * r);
        for (int d = 0; d < 2; ++d)
          for (int side = 0; side < 2; ++side) {
            const int ni = i + (d == 0 ? (side ? 1 : -1) : 0), nj = j + (d == 1 ? (side ? 1 : -1) : 0);
            const int fi = d == 0 ? (side ? i + 1 : i) : i, fj = d == 1 ? (side ? j + 1 : j) : j;
            const double A = g.face_area(d, fi, fj, 0), muf = mu_face(i, j, ni, nj);
            const bool outside = ni < 0 || nj < 0 || ni >= g.n[0] || nj >= g.n[1];
            if (!outside && open(ni, nj, 0) > 0.5) {
              if (side == 1)  // each interior face once
                for (int c = 0; c < 3; ++c) {
                  const double du = fu[c](ni, nj, 0) - fu[c](i, j, 0);
                  visc += muf * A / g.h[d] * du * du;
                }
              continue;
            }
            const double rf = d == 0 ? g.face(0, fi) : r;
            for (int c = 0; c < 3; ++c) {
              double wall = 0.0;
              if (outside) {
                if (!bk.takes_wall(2 * d + side, c)) continue;  // the axis, a free-slip lid's tangents, an open face
                wall = bk.wall_velocity(2 * d + side, c);
              } else if (c == 2 && rotor(ni, nj)) {
                wall = spin * rf;
              }
              const double du = wall - fu[c](i, j, 0);
              visc += muf * A / (0.5 * g.h[d]) * du * du;
            }
          }
      }
    // Its energy identity with the Laplacian flux books mu (|grad u|^2 + (u^2 + w^2) / r^2) above
    // against the Laplacian power; the true dissipation mu (dw/dr - w/r)^2 + ... differs from that
    // by -(1/r) d(mu w^2)/dr (constant mu), whose integral is the walls' mu w_wall^2 A / r_f: the
    // rotor's part of the power that the Laplacian flux misses, so that the fluid books its own
    // power whichever traction is used. (The beads' heating is the true 2 eta kappa:kappa.)
    out.visc_f = visc + rotor_hoop_f;
    std::tie(out.outflux, out.kinetic_outflux) = outflux();
    // (The beads' dissipation and the liquid's damping of their fluctuations are booked from the
    // temperature step's ledger in commit(), not from the state.)
    if (mill_->options().buoyancy) out.buoyancy = buoyancy_power("b_rho", "b_u", "b_v");
    return out;
  }

  // The fluid's energy flux out through its open faces (the feed and the screen), from the
  // state's final face velocities: the transported kinetic and potential energy and the pressure's
  // work, with the adjacent cell's values (on an outflow face its ambient pressure, which the
  // projections hold there).
  // The total [W] and its kinetic part [W].
  std::pair<double, double> outflux() const {
    const Grid& g = grid_;
    const ConstView rf = store_["f_rho"].view(), p = store_["f_p"].view();
    const ConstView fu[3] = {store_["f_u"].view(), store_["f_v"].view(), store_["f_w"].view()};
    double F = 0.0, K = 0.0;
    for (int f : {x_hi, y_lo, y_hi}) {
      const BcType t = fbc_.face[std::size_t(f)].type;
      if (t != BcType::inflow && t != BcType::outflow) continue;
      const int d = face_dir(f), side = face_is_high(f) ? 1 : 0;
      const ConstView U = store_[d == 0 ? "f_U_adv_x" : "f_U_adv_y"].view();
      const int m = g.n[1 - d];
      for (int c = 0; c < m; ++c) {
        const int i = d == 0 ? (side ? g.n[0] - 1 : 0) : c, j = d == 1 ? (side ? g.n[1] - 1 : 0) : c;
        if (solid_[g.cell_index(i, j, 0)]) continue;
        const int fi = d == 0 && side ? i + 1 : i, fj = d == 1 && side ? j + 1 : j;
        const double Un = (side ? 1.0 : -1.0) * U(fi, fj, 0), A = g.face_area(d, fi, fj, 0);
        const double z = d == 1 ? g.face(1, fj) : g.centre(1, j);
        const double u2 = fu[0](i, j, 0) * fu[0](i, j, 0) + fu[1](i, j, 0) * fu[1](i, j, 0) + fu[2](i, j, 0) * fu[2](i, j, 0);
        const double pf = t == BcType::outflow ? fluid_->outlet_pressure(f, i, j, 0) : p(i, j, 0);
        // What flows back in through an outlet into a fluid of its own is that fluid (the VOF's
        // ghosts hold it there), not the cell's mixture.
        const double outside = fluid_->options().ambient[std::size_t(f)].alpha;
        const double rho = t == BcType::outflow && Un < 0.0 && outside >= 0.0
                               ? mixture::property(outside, fluid_->options().rho, fluid_->options().rho_air)
                               : rf(i, j, 0);
        F += (0.5 * rho * u2 + rho * g_ * z + pf) * Un * A;
        K += 0.5 * rho * u2 * Un * A;
      }
    }
    return {F, K};
  }
  // The volume flux entering through the screen [m^3/s]: the state's faces U_adv on the grid's
  // outer face, where they point inwards (0 without a screen).
  double screen_inflow() const {
    if (wall_cols_ == 0) return 0.0;
    const Grid& g = grid_;
    const ConstView U = store_["f_U_adv_x"].cview();
    const int n = g.n[0];
    double q = 0.0;
    for (int j = 0; j < g.n[1]; ++j) q += std::max(0.0, -U(n, j, 0)) * g.face_area(0, n, j, 0);
    return q;
  }
  // The beads' density in the screen's cells [kg/m^3]: the largest and the volume mean (0 without a screen).
  std::pair<double, double> screen_density() const {
    if (wall_cols_ == 0) return {0.0, 0.0};
    const ConstView rb = store_["b_rho"].view();
    double mx = 0.0, M = 0.0, V = 0.0;
    for (int j = 0; j < grid_.n[1]; ++j)
      for (int i = n_chamber_; i < grid_.n[0]; ++i) {
        if (solid_[grid_.cell_index(i, j, 0)]) continue;
        const double v = grid_.cell_volume(i, j, 0);
        mx = std::max(mx, rb(i, j, 0));
        M += rb(i, j, 0) * v;
        V += v;
      }
    return {mx, V > 0 ? M / V : 0.0};
  }

  // The committed step's liquid volumes into the window's sums, and its alpha V dt.
  void add_to_window() {
    const Grid g = grid_;
    for (int d = 0; d < 2; ++d) {
      const ConstView q = store_[d == 0 ? "m_liquid_step_x" : "m_liquid_step_y"].view();
      const View S = store_[d == 0 ? "m_liquid_sum_x" : "m_liquid_sum_y"].view();
      parallel_for("mill_liquid_sum", face_box(g.n, d), [=](int i, int j, int k) { S(i, j, k) += q(i, j, k); });
    }
    const ConstView Sx = store_["m_liquid_sum_x"].view();
    const View last = store_["m_liquid_sum_x_last"].view();
    const ConstView a = store_["f_alpha"].view();
    const View Vt = store_["m_liquid_volume_time"].view();
    const double dt = dt_;
    parallel_for("mill_liquid_volume", cell_box(g.n), [=](int i, int j, int k) {
      Vt(i, j, k) += a(i, j, k) * g.cell_volume(i, j, k) * dt;
      if (i == g.n[0] - 1) last(i, j, k) = Sx(i + 1, j, k);
    });
    window_time_ += dt_;
  }
  // The residence-time distribution from the window's mean liquid flux (solvers/residence_time.hpp).
  void residence_time_results(std::vector<Result>& r) {
    if (!rtd_) return;
    if (!(window_time_ > 0)) {
      r.push_back({"residence_time_window", 0.0, "s"});
      return;
    }
    for (const char* n : {"m_rtd_flux_x", "m_rtd_flux_y", "m_rtd_volume", "m_rtd_cell_volume"})
      if (!store_.has(n)) store_.add(n, "");
    const Grid g = grid_;
    const double T = window_time_;
    for (int d = 0; d < 2; ++d) {
      const ConstView S = store_[d == 0 ? "m_liquid_sum_x" : "m_liquid_sum_y"].view();
      const View F = store_[d == 0 ? "m_rtd_flux_x" : "m_rtd_flux_y"].view();
      parallel_for("mill_rtd_flux", face_box(g.n, d), [=](int i, int j, int k) { F(i, j, k) = S(i, j, k) / T; });
    }
    const ConstView Vt = store_["m_liquid_volume_time"].view(), open = store_["f_fluid"].view();
    const View V = store_["m_rtd_volume"].view(), Vc = store_["m_rtd_cell_volume"].view();
    parallel_for("mill_rtd_volume", cell_box(g.n), [=](int i, int j, int k) {
      V(i, j, k) = Vt(i, j, k) / T;
      Vc(i, j, k) = open(i, j, k) > 0.5 ? g.cell_volume(i, j, k) : 0.0;
    });
    ResidenceTimeInput in;
    in.flux[0] = store_["m_rtd_flux_x"].view();
    in.flux[1] = store_["m_rtd_flux_y"].view();
    in.volume = V;
    in.cell_volume = Vc;
    in.feed[y_lo] = true;  // the floor; backflow at the screen brings the cell's own tracer
    const ResidenceTime rt = residence_time(g, in);
    r.push_back({"residence_time_window", T, "s"});
    r.push_back({"residence_time_nominal", rt.nominal, "s"});
    r.push_back({"residence_time_mean", rt.mean, "s"});
    r.push_back({"residence_time_std", std::sqrt(rt.variance), "s"});
    r.push_back({"residence_time_recovered", rt.recovered, "1"});
    r.push_back({"residence_time_feed", rt.q_in, "m^3/s"});
    r.push_back({"residence_time_steps", double(rt.steps), "1"});
    // Levenspiel's active share of the volume: the tracer's mean time over V / Q (what the mean
    // flow's closed recirculations and backflow-fed cells hold back is dead to it).
    r.push_back({"residence_time_active_fraction", rt.nominal > 0 ? rt.mean / rt.nominal : 0.0, "1"});
    r.push_back({"residence_time_divergence", rt.divergence_before, "1"});
    r.push_back({"residence_time_correction", rt.correction, "1"});
    r.push_back({"residence_time_divergence_after", rt.divergence_after, "1"});
    r.push_back({"residence_time_cells_dropped", double(rt.cells_dropped), "1"});
    // What the mean flux reaches from the feed (the tracer's mean is that volume over Q), and the
    // screen's backflow: the liquid coming back in through it, over the feed.
    r.push_back({"residence_time_reached_fraction", rt.nominal > 0 ? rt.reached_volume / (rt.nominal * rt.q_in) : 0.0, "1"});
    r.push_back({"residence_time_reached_over_feed", rt.q_in > 0 ? rt.reached_volume / rt.q_in : 0.0, "s"});
    r.push_back({"screen_backflow_over_feed", rt.q_in > 0 ? rt.backflow / rt.q_in : 0.0, "1"});
    if (!dir_.empty()) {
      std::ostringstream o;
      o.precision(10);
      o << "# " << rt.message << "; dt = " << rt.dt << " s, " << rt.steps << " steps; mean " << rt.mean << " s of V / Q = " << rt.nominal
        << " s; the window's mean flux: divergence " << rt.divergence_before << ", projected by " << rt.correction
        << (rt.projection_converged ? "" : " (its solve did not converge)") << "\n" << "t,E\n";
      for (std::size_t b = 0; b < rt.t.size(); ++b) o << rt.t[b] << "," << rt.E[b] << "\n";
      write_text_atomic(dir_ + "/rtd.csv", o.str());
    }
  }

  struct Energy {
    double ke_f, ke_b, pe, thermal, bead_mass, suspension, air, rho_max;
    double angular_momentum;  // sum of r (rho_f w_f + rho_b w_b) V of both phases [N m s]
    double total() const { return ke_f + ke_b + pe + thermal; }
  };
  // Of the committed state, or of the candidate (the __next fields; the fluid's density from its
  // candidate alpha, which is what f_rho holds once committed: the mill's fluid carries its momentum
  // consistently, MomentumTransport::consistent, whose properties are the new alpha's).
  Energy energy_parts(bool candidate = false) const {
    const Grid g = grid_;
    const std::string n = candidate ? "__next" : "";
    const ConstView open = store_["f_fluid"].view(), rf = store_["f_rho"].view(), a = store_["f_alpha" + n].view();
    const ConstView rb = store_["b_rho" + n].view(), T = store_["b_T" + n].view();
    const ConstView fu = store_["f_u" + n].view(), fv = store_["f_v" + n].view(), fw = store_["f_w" + n].view();
    const ConstView bu = store_["b_u" + n].view(), bv = store_["b_v" + n].view(), bw = store_["b_w" + n].view();
    const double gz = g_, rs = fluid_->options().rho, ra = fluid_->options().rho_air;
    struct Acc {
      double v[9];
    };
    const Acc s = parallel_reduce(
        "mill_energy", cell_box(g.n), Acc{{0, 0, 0, 0, 0, 0, 0, 0, 0}},
        [](Acc x, Acc y) {
          for (int q = 0; q < 9; ++q) x.v[q] = q == 7 ? std::max(x.v[q], y.v[q]) : x.v[q] + y.v[q];
          return x;
        },
        [=](int i, int j, int k) {
          Acc o{{0, 0, 0, 0, 0, 0, 0, 0, 0}};
          if (open(i, j, k) < 0.5) return o;
          const double V = g.cell_volume(i, j, k), z = g.centre(1, j), r = rb(i, j, k);
          const double rho_f = candidate ? mixture::property(a(i, j, k), rs, ra) : rf(i, j, k);
          o.v[0] = 0.5 * rho_f * V * (fu(i, j, k) * fu(i, j, k) + fv(i, j, k) * fv(i, j, k) + fw(i, j, k) * fw(i, j, k));
          o.v[1] = 0.5 * r * V * (bu(i, j, k) * bu(i, j, k) + bv(i, j, k) * bv(i, j, k) + bw(i, j, k) * bw(i, j, k));
          o.v[2] = (rho_f + r) * gz * z * V;
          o.v[3] = 1.5 * r * T(i, j, k) * V;
          o.v[4] = r * V;
          o.v[5] = a(i, j, k) * V;
          o.v[6] = (1.0 - a(i, j, k)) * V;
          o.v[7] = r;
          o.v[8] = g.centre(0, i) * (rho_f * fw(i, j, k) + r * bw(i, j, k)) * V;
          return o;
        });
    return {s.v[0], s.v[1], s.v[2], s.v[3], s.v[4], s.v[5], s.v[6], s.v[7], s.v[8]};
  }
  double energy() const { return energy_parts().total(); }
  // The energy the books have made since the start [J] (books_make_energy), from the phases'
  // energy [J] and the books' sums [J]: the shaft's work, the dissipated, the carried out and the
  // sources' (buoyancy, displaced volume, temperature floor); of a committed row, the negative of
  // the balance's residual times the work.
  double books_made(double energy, double work, double dissipated, double out, double sources) const {
    return energy - energy0_ + dissipated + out - work - sources;
  }
  double books_made(const Row& r) const {
    return books_made(r.energy, r.work, r.diss_f + r.diss_g + r.diss_d, r.energy_out, r.buoyancy_work + r.displacement_work + r.floor_heat);
  }
  // The mill's kinetic energy scale [J] (books_make_energy): the chamber's contents (beads,
  // suspension, air) at the disks' rim speed, 1/2 M (Omega r_disk)^2, or, for a rotor at rest or
  // slow, at the speed of a fall through the chamber, 1/2 M g H.
  double kinetic_scale() const {
    const Energy e = energy_parts();
    const double M = e.bead_mass + fluid_->options().rho * e.suspension + fluid_->options().rho_air * e.air;
    return 0.5 * M * std::max(omega_ * r_disk_ * omega_ * r_disk_, g_ * H_);
  }
  // The largest speed (all three components) of the fluid and of the beads (cells holding more
  // than the empty fraction of beads), in the open cells.
  std::pair<double, double> max_speeds() const {
    const Grid g = grid_;
    const ConstView open = store_["f_fluid"].view(), rb = store_["b_rho"].view();
    const ConstView fu = store_["f_u"].view(), fv = store_["f_v"].view(), fw = store_["f_w"].view();
    const ConstView bu = store_["b_u"].view(), bv = store_["b_v"].view(), bw = store_["b_w"].view();
    const double floor = beads_->options().rho_floor;
    auto mx = [](double a, double b) { return std::max(a, b); };
    const double f = parallel_reduce("mill_fluid_speed", cell_box(g.n), 0.0, mx, [=](int i, int j, int k) {
      return open(i, j, k) > 0.5 ? std::sqrt(fu(i, j, k) * fu(i, j, k) + fv(i, j, k) * fv(i, j, k) + fw(i, j, k) * fw(i, j, k)) : 0.0;
    });
    const double b = parallel_reduce("mill_bead_speed", cell_box(g.n), 0.0, mx, [=](int i, int j, int k) {
      return open(i, j, k) > 0.5 && rb(i, j, k) > floor ? std::sqrt(bu(i, j, k) * bu(i, j, k) + bv(i, j, k) * bv(i, j, k) + bw(i, j, k) * bw(i, j, k)) : 0.0;
    });
    return {f, b};
  }

  Row row(double t) const {
    const Energy e = energy_parts();
    const Rates& q = last_;
    const auto sc = screen_density();
    return {t, spin_now_, q.torque_f, q.torque_b, q.power, e.ke_f, e.ke_b, e.pe, e.thermal, e.total(), q.visc_f,
            dt_ > 0 && t > 0 ? beads_->last_stats().temperature.dissipated / dt_ : 0.0,
            dt_ > 0 && t > 0 ? mill_->last_drag_dissipation() / dt_ : 0.0, work_, diss_f_, diss_g_, diss_d_, e.bead_mass,
            e.suspension, e.air, e.rho_max, energy_out_, mass_in_, mass_out_, suspension_out_, sc.first, sc.second,
            buoyancy_work_, floor_heat_, work_laplacian_, q.torque_stator, e.angular_momentum, q.power_partly_empty,
            loss_transport_f_, loss_transport_b_, loss_cells_from_faces_, heat_withheld_, rotor_impulse_, housing_impulse_,
            displacement_work_, double(fluid_->closed_outlet_faces()), screen_in_};
  }
  static const char* header() {
    return "t,omega,torque_fluid,torque_beads,power,ke_fluid,ke_beads,potential,thermal_beads,energy,dissipation_viscous,"
           "dissipation_granular,dissipation_drag,work,dissipated_viscous,dissipated_granular,dissipated_drag,bead_mass,"
           "suspension_volume,air_volume,bead_rho_max,energy_out,mass_in,mass_out,suspension_volume_out,screen_rho_max,"
           "screen_rho_mean,buoyancy_work,floor_heat,work_laplacian_flux,torque_stator,angular_momentum,power_partly_empty,"
           "loss_transport_fluid,loss_transport_beads,loss_cells_from_faces,heat_withheld,rotor_impulse,housing_impulse,"
           "displacement_work,screen_closed_faces,screen_volume_in\n";
  }
  void write_series() const {
    if (dir_.empty()) return;
    std::ostringstream o;
    o.precision(17);  // what a restart reads back is the row as it was (round trip)
    o << header();
    for (const Row& r : series_) {
      const double v[columns] = {r.t, r.omega, r.torque_f, r.torque_b, r.power, r.ke_f, r.ke_b, r.pe, r.thermal, r.energy, r.visc_f,
                                 r.gran, r.drag_rate, r.work, r.diss_f, r.diss_g, r.diss_d, r.bead_mass, r.suspension, r.air, r.rho_max,
                                 r.energy_out, r.mass_in, r.mass_out, r.suspension_out, r.screen_rho_max, r.screen_rho_mean,
                                 r.buoyancy_work, r.floor_heat, r.work_laplacian, r.torque_stator, r.angular_momentum, r.power_partly_empty,
                                 r.loss_transport_f, r.loss_transport_b, r.loss_cells_from_faces, r.heat_withheld,
                                 r.rotor_impulse, r.housing_impulse, r.displacement_work, r.screen_closed, r.screen_in};
      for (int q = 0; q < columns; ++q) o << (q ? "," : "") << v[q];
      o << "\n";
    }
    write_text_atomic(dir_ + "/mill.csv", o.str());
  }
  // A resumed run: the rows of mill.csv up to the checkpoint's time.
  void read_back_series() {
    series_.clear();
    std::ifstream in(dir_ + "/mill.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      double v[columns];
      if (csv_numbers(line, v, columns) != columns || v[0] > t_now_ * (1 + 1e-12) + 1e-300) continue;
      series_.push_back({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11], v[12], v[13], v[14], v[15], v[16],
                         v[17], v[18], v[19], v[20], v[21], v[22], v[23], v[24], v[25], v[26], v[27], v[28], v[29], v[30], v[31], v[32],
                         v[33], v[34], v[35], v[36], v[37], v[38], v[39], v[40], v[41]});
    }
    if (series_.empty()) series_.push_back(row(t_now_));
  }

  Grid grid_;
  FieldStore store_;
  BoundarySet fbc_, bbc_;
  std::unique_ptr<NsStepper> fluid_;
  std::unique_ptr<GranularStepper> beads_;
  std::unique_ptr<MillStepper> mill_;
  std::vector<unsigned char> solid_;  // every solid cell: the rotor's and the wall ring's
  std::vector<unsigned char> rotor_;  // the shaft's and disks' cells (they turn)
  std::vector<double> disks_;
  std::string dir_;
  double R_ = 0, H_ = 0, g_ = 9.81, r_shaft_ = 0, r_disk_ = 0, t_disk_ = 0, omega_ = 0, ramp_ = 0, spin_now_ = 0;
  double rho_bead_ = 6000, d_ = 8e-4, filling_ = 0.7, T0_ = 1e-6, level_ = 0, product_level_ = 0, cfl_ = 0.2, dt_fixed_ = 0, hmin_ = 1, u_scale_ = 1;
  double kinetic_scale_ = 0;  // [J] (kinetic_scale())
  double made_min_ = 0;       // [J] the least the committed books have made (books_made of the rows)
  double t_now_ = 0, t_next_ = 0, dt_ = 0, energy0_ = 0, work_ = 0, diss_f_ = 0, diss_g_ = 0, diss_d_ = 0;
  double buoyancy_work_ = 0;  // [J]
  double floor_heat_ = 0;     // [J]
  double work_laplacian_ = 0;  // [J] (Rates::power_laplacian)
  double rotor_impulse_ = 0, housing_impulse_ = 0;  // [N m s] (Row)
  double loss_transport_f_ = 0, loss_transport_b_ = 0, loss_cells_from_faces_ = 0, heat_withheld_ = 0;  // [J] (Row)
  double displacement_work_ = 0;  // [J] (Row)
  double suspension_displaced_ = 0;  // the liquid volume the displaced volume's divergence added [m^3]
  double buoyancy_end_ = 0;   // the buoyancy's power at the candidate's end [W] (step())
  double energy_out_ = 0, mass_in_ = 0, mass_out_ = 0, suspension_in_ = 0, suspension_out_ = 0;  // [J], [kg], [m^3]
  double screen_in_ = 0;  // [m^3]
  bool rtd_ = false, vent_ = false;
  double window_ = 0, window_time_ = 0;  // the residence-time window's start and length so far [s]
  long long steps_ = 0, unconverged_ = 0;
  int wall_cols_ = 0, n_chamber_ = 0, screen_cells_ = 0;
  double screen_lo_ = 0, screen_hi_ = 0, inflow_volume_rate_ = 0;
  bool spin_set_ = false;  // set_spin() has given both phases their solids
  Rates last_;
  std::vector<Row> series_;
};

}  // namespace

std::unique_ptr<Model> make_mill(Scene& scene) { return std::make_unique<MillModel>(scene); }

}  // namespace slurry
