#include "apps/granular_scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "apps/common_keys.hpp"
#include "core/atomic_file.hpp"
#include "core/diagnostics.hpp"
#include "core/parallel.hpp"
#include "solvers/granular_stepper.hpp"

namespace slurry {

namespace {
// An optional real key (no default: absent means "derived", e.g. from kinetic theory).
Schema::Ref optional_real(Schema& s, const std::string& path, const std::string& unit, const std::string& doc) {
  KeySpec k;
  k.path = path;
  k.kind = KeyKind::real;
  k.unit = unit;
  k.doc = doc;
  return s.add(k);
}
}  // namespace

Schema granular_schema() {
  Schema s;
  s.real("granular.rho_cp", 1600.0, "kg/m^3", "random close packing, as a bulk density (beads' mass per volume)").positive();
  s.real("granular.rho_co", 1300.0, "kg/m^3", "cross-over density: the rate-independent pressure P_Y acts above it").non_negative();
  s.real("granular.T_o", 1.0, "m^2/s^2", "scale of the rate-independent pressure P_Y = T_o (rho - rho_co) G(rho)").non_negative();
  optional_real(s, "granular.eta0", "kg/m^2", "shear viscosity parameter (eta = eta0 sqrt(T) G F); absent: kinetic theory of the beads").positive();
  optional_real(s, "granular.zeta0", "kg/m^2", "bulk viscosity parameter; absent: kinetic theory of the beads").non_negative();
  optional_real(s, "granular.lambda0", "kg/m^2", "heat conductivity parameter; absent: kinetic theory of the beads").positive();
  optional_real(s, "granular.eps0", "m^5/kg^2", "dissipation parameter (eps = eps0 sqrt(T) rho^2 G F); absent: kinetic theory of the beads").non_negative();
  s.real("granular.bead_diameter", 1e-3, "m", "bead diameter d, for the kinetic-theory defaults of eta0, zeta0, lambda0, eps0").positive();
  s.real("granular.bead_density", 2500.0, "kg/m^3", "bead material density rho_s (kinetic-theory defaults)").positive();
  s.real("granular.restitution", 0.9, "1", "normal restitution coefficient e (kinetic-theory defaults)").range(0.0, 1.0);
  optional_real(s, "granular.rho_ref", "kg/m^3", "bulk density where the kinetic theory is matched (default: rho_co)").positive();
  s.real_array("granular.gravity", "[0.0, 0.0]", "m/s^2", "gravitational acceleration (axisymmetric: (g_r = 0, g_z))").length(2, 3);
  s.boolean("granular.swirl", false, "axisymmetric grids: carry the swirl velocity u_theta (field w)");
  s.choice("granular.pressure", "semi_implicit", {"semi_implicit", "explicit"},
           "granular pressure: semi-implicit (a Helmholtz pressure correction from the linearised equation of state; no "
           "acoustic CFL) or explicit (needs c dt < h with c^2 = dP/drho, which diverges at rho_cp)");
  s.choice("granular.dissipation", "implicit", {"implicit", "explicit"},
           "the dissipation -rho eps T: implicit (exponential factor, positive for any eps dt) or explicit (needs eps dt < 1)");
  s.choice("granular.bulk_heating", "stress_work", {"stress_work", "cells"},
           "the bulk viscous heating zeta (div v)^2 with the semi-implicit pressure: the work the pressure correction's bulk "
           "stress did on the flow (stress_work) or zeta (div v)^2 of the cell (cells, the scheme before 2026-12-25: where the "
           "density falls steeply along the flow it heats more than the stress took, energy from nothing; docs/granular.md)");
  s.real("granular.empty_fraction", 0.05, "1",
         "a cell with rho below empty_fraction * rho_cp counts as partly empty of grains: its viscosities and conductivity "
         "are scaled by rho / (empty_fraction rho_cp), and that density stands in for rho as inertia and least face density "
         "(the kinetic forms keep a dilute gas's viscosity finite as rho -> 0, which heats dust without bound)").range(1e-9, 0.2);
  s.real("granular.T_floor", 1e-6, "m^2/s^2",
         "least granular temperature: the dense viscosities grow as 1/sqrt(T), so it caps them, and sets how fast a packed "
         "region at rest creeps to equilibrium").positive();
  s.string_array("granular.coulomb_walls", "[]", {"x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi"},
                 "no_slip faces that slip once their shear stress reaches granular.wall_friction times P");
  s.real("granular.wall_friction", 0.3, "1", "Coulomb friction coefficient mu_w of the coulomb_walls").non_negative();
  s.real_array("granular.outlet", "[]", "m", "[x0, x1]: the part of face y_lo open for grains to leave (a silo's orifice; axisymmetric: r)").length(0, 2);
  s.real("granular.rho0", 1400.0, "kg/m^3", "bulk density of the beads at t = 0 inside the fill box").non_negative();
  s.real("granular.T0", 1e-4, "m^2/s^2", "granular temperature at t = 0").positive();
  s.real_array("granular.fill_lo", "[]", "m", "lower corner of the box the beads fill at t = 0 (default: the domain)").length(0, 3);
  s.real_array("granular.fill_hi", "[]", "m", "upper corner of that box (default: the domain)").length(0, 3);
  s.choice("granular.initial", "rest", {"rest", "linear_shear"},
           "initial velocity: rest, or linear_shear: u varying linearly in y between the y walls' x velocities (axisymmetric: "
           "w varying linearly in r between the r walls' swirl velocities)");
  s.real("granular.solver_tol", 1e-10, "1", "relative residual of the multigrid solves").range(1e-15, 1e-3);
  return s;
}

namespace {

class GranularModel final : public Model {
 public:
  // Heap per interior cell: about 40 cell-shaped fields (state, candidates, work, faces) and the
  // multigrid hierarchies of the velocity, pressure and temperature solves.
  static constexpr double bytes_per_cell = 900;

  explicit GranularModel(Scene& scene) : grid_(read_grid(scene, 2, bytes_per_cell)), store_(grid_) {
    if (scene.has_errors()) scene.throw_if_errors();
    bc_ = read_boundaries(scene, grid_);
    GranularOptions o;
    granular::Material& m = o.material;
    const double rho_cp = scene.get_real("granular.rho_cp"), rho_co = scene.get_real("granular.rho_co");
    if (!(rho_co < rho_cp)) scene.error("granular.rho_co", "must be below granular.rho_cp");
    const double rho_ref = scene.has("granular.rho_ref") ? scene.get_real("granular.rho_ref") : rho_co;
    m = granular::kinetic_theory(scene.get_real("granular.bead_diameter"), scene.get_real("granular.bead_density"),
                                 scene.get_real("granular.restitution"), rho_ref > 0 ? rho_ref : rho_cp / 2, rho_cp, rho_co,
                                 scene.get_real("granular.T_o"));
    if (scene.has("granular.eta0")) m.eta0 = scene.get_real("granular.eta0");
    if (scene.has("granular.zeta0")) m.zeta0 = scene.get_real("granular.zeta0");
    if (scene.has("granular.lambda0")) m.lambda0 = scene.get_real("granular.lambda0");
    if (scene.has("granular.eps0")) m.eps0 = scene.get_real("granular.eps0");
    if (scene.get_real("granular.bead_density") < rho_cp)
      scene.error("granular.bead_density", "the beads' material density must exceed the bulk close packing granular.rho_cp");
    const auto gr = scene.get_real_array("granular.gravity");
    for (std::size_t d = 0; d < gr.size() && d < 3; ++d) o.gravity[d] = gr[d];
    if (gr.size() == 3 && grid_.dim == 2 && gr[2] != 0.0) scene.error("granular.gravity", "a 2-D grid has no z component");
    if (grid_.axisymmetric() && o.gravity[0] != 0.0) scene.error("granular.gravity", "an axisymmetric grid has no radial gravity");
    o.swirl = scene.get_bool("granular.swirl");
    if (o.swirl && !grid_.axisymmetric()) scene.error("granular.swirl", "the swirl velocity needs grid.geometry = \"axisymmetric\"");
    o.pressure = scene.get_string("granular.pressure") == "explicit" ? GranularPressure::explicit_update : GranularPressure::semi_implicit;
    o.dissipation = scene.get_string("granular.dissipation") == "explicit" ? GranularDissipation::explicit_update
                                                                            : GranularDissipation::implicit_exponential;
    o.bulk_heating = scene.get_string("granular.bulk_heating") == "cells" ? BulkHeating::cell_divergence : BulkHeating::stress_work;
    o.rho_floor = scene.get_real("granular.empty_fraction") * rho_cp;
    o.T_floor = scene.get_real("granular.T_floor");
    o.wall_friction = scene.get_real("granular.wall_friction");
    for (const auto& f : scene.get_string_array("granular.coulomb_walls")) {
      int face = 0;
      while (face < 6 && f != face_name(face)) ++face;
      if (face >= 2 * grid_.dim) scene.error("granular.coulomb_walls", "the grid has no face " + f);
      else if (bc_.face[std::size_t(face)].type != BcType::no_slip)
        scene.error("granular.coulomb_walls", f + " must be a no_slip face (boundary." + f + ".type)");
      else o.coulomb[std::size_t(face)] = true;
    }
    const auto outlet = scene.get_real_array("granular.outlet");
    if (outlet.size() == 2) {
      if (!(outlet[0] < outlet[1])) scene.error("granular.outlet", "needs x0 < x1");
      if (bc_.face[y_lo].type != BcType::no_slip)
        scene.error("granular.outlet", "the outlet is cut into a wall: boundary.y_lo must be no_slip (optionally a Coulomb wall)");
      // The cells whose centres lie in [x0, x1] (clamped in floating point before the cast: a
      // value far outside the grid does not fit an int; the fuzzer's huge numbers found it).
      const double n0 = grid_.n[0];
      const double first = std::clamp(std::ceil((outlet[0] - grid_.lo[0]) / grid_.h[0] - 0.5), 0.0, n0);
      const double last = std::clamp(std::floor((outlet[1] - grid_.lo[0]) / grid_.h[0] - 0.5) + 1.0, 0.0, n0);
      o.outlet_lo = std::isfinite(first) ? int(first) : 0;
      o.outlet_hi = std::isfinite(last) ? int(last) : 0;
      if (o.outlet_hi <= o.outlet_lo) scene.error("granular.outlet", "holds no cell centre: the orifice is narrower than a cell");
      outlet_width_ = (o.outlet_hi - o.outlet_lo) * grid_.h[0];
    } else if (outlet.size() == 1) {
      scene.error("granular.outlet", "needs two entries [x0, x1] (or none)");
    }
    for (int f = 0; f < 2 * grid_.dim; ++f) {
      const BcType t = bc_.face[std::size_t(f)].type;
      if (t != BcType::periodic && t != BcType::no_slip && t != BcType::free_slip && t != BcType::axis)
        scene.error(std::string("boundary.") + face_name(f) + ".type", "the granular scene takes periodic, no_slip, free_slip and axis faces");
      const auto& v = bc_.face[std::size_t(f)].velocity;
      wall_speed_ = std::max(wall_speed_, std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
      if (t == BcType::no_slip && v[std::size_t(face_dir(f))] != 0.0)
        scene.error(std::string("boundary.") + face_name(f) + ".velocity", "a wall may move only tangentially");
    }
    rho0_ = scene.get_real("granular.rho0");
    T0_ = scene.get_real("granular.T0");
    if (!(rho0_ < rho_cp)) scene.error("granular.rho0", "must be below granular.rho_cp");
    fill_lo_ = scene.get_real_array("granular.fill_lo");
    fill_hi_ = scene.get_real_array("granular.fill_hi");
    if (fill_lo_.size() != fill_hi_.size() || (!fill_lo_.empty() && fill_lo_.size() != std::size_t(grid_.dim)))
      scene.error("granular.fill_lo", "fill_lo and fill_hi need one entry per direction each (or none: the whole domain)");
    shear_start_ = scene.get_string("granular.initial") == "linear_shear";
    if (shear_start_ && (bc_.face[y_lo].type != BcType::no_slip || bc_.face[y_hi].type != BcType::no_slip) && !grid_.axisymmetric())
      scene.error("granular.initial", "linear_shear needs no_slip walls at y_lo and y_hi");
    if (shear_start_ && grid_.axisymmetric() && (!o.swirl || bc_.face[x_lo].type != BcType::no_slip || bc_.face[x_hi].type != BcType::no_slip))
      scene.error("granular.initial", "linear_shear on an axisymmetric grid needs granular.swirl and no_slip walls at r_lo and r_hi");
    cfl_ = scene.get_real("time.cfl");
    dt_fixed_ = scene.get_real("time.dt");
    o.solver.pcg = true;
    o.solver.tol = scene.get_real("granular.solver_tol");
    o.solver.max_iterations = 200;
    o.prefix = "";
    scene.throw_if_errors();
    gravity_ = o.gravity;
    g_mag_ = std::sqrt(o.gravity[0] * o.gravity[0] + o.gravity[1] * o.gravity[1] + o.gravity[2] * o.gravity[2]);
    L_ = 0;
    for (int d = 0; d < grid_.dim; ++d) L_ = std::max(L_, grid_.hi[d] - grid_.lo[d]);
    U_ref_ = std::max({wall_speed_, std::sqrt(g_mag_ * L_), std::sqrt(T0_)});
    try {
      gs_ = std::make_unique<GranularStepper>(store_, bc_, o);
    } catch (const std::invalid_argument& e) {
      scene.error("granular", e.what());
      scene.throw_if_errors();
    }
  }

  std::string name() const override { return "granular"; }
  FieldStore& fields() override { return store_; }
  std::vector<std::string> output_fields() const override {
    std::vector<std::string> f = {"rho"};
    for (const auto& v : gs_->velocity()) f.push_back(v);
    f.push_back("T");
    f.push_back("P");
    return f;
  }
  std::vector<SnapshotVector> output_vectors() const override {
    return {{"velocity", {"u", "v", grid_.dim == 3 ? "w" : ""}}};
  }
  std::vector<std::string> state_fields() const override { return gs_->state(); }
  std::vector<std::string> perturbable_fields() const override {
    std::vector<std::string> f = {"rho", "T"};
    for (const auto& v : gs_->velocity()) f.push_back(v);
    return f;
  }

  void initialise() override {
    const Grid g = grid_;
    double lo[3] = {g.lo[0], g.lo[1], g.lo[2]}, hi[3] = {g.hi[0], g.hi[1], g.hi[2]};
    for (std::size_t d = 0; d < fill_lo_.size(); ++d) { lo[d] = fill_lo_[d]; hi[d] = fill_hi_[d]; }
    const View rho = store_["rho"].view(), T = store_["T"].view();
    const double r0 = rho0_, T0 = T0_;
    parallel_for("granular_initial", cell_box(g.n), [=](int i, int j, int k) {
      rho(i, j, k) = r0 * box_overlap(g, lo, hi, i, j, k);
      T(i, j, k) = T0;
    });
    if (shear_start_) {
      // Linear in y between the y walls' x velocities, or in r between the r walls' swirl.
      const bool axi = g.axisymmetric();
      const int d = axi ? 0 : 1;
      const double a = axi ? bc_.face[x_lo].velocity[2] : bc_.face[y_lo].velocity[0];
      const double b = axi ? bc_.face[x_hi].velocity[2] : bc_.face[y_hi].velocity[0];
      const View u = store_[axi ? "w" : "u"].view();
      parallel_for("granular_initial_shear", cell_box(g.n), [=](int i, int j, int k) {
        const double s = (g.centre(d, d == 0 ? i : j) - g.lo[d]) / (g.hi[d] - g.lo[d]);
        u(i, j, k) = a + (b - a) * s;
      });
    }
    (void)T;
  }
  void prepare() override {
    gs_->prepare();
    mass0_ = mass();
    series_.push_back(sample(0.0));
  }
  void restarted(long long step) override {
    steps_ = step;
    gs_->update_pressure();
    // The mass is conserved to round-off, so what left before the restart is the initial mass
    // (the scene's fill, computed again) less what is here. The time series restarts.
    mass0_ = initial_mass();
    mass_out_ = mass0_ - mass();
    transport_loss_ = dissipated_ = floor_heat_ = heat_withheld_ = 0.0;
  }

  DtLimit stable_dt(double) override {
    if (dt_fixed_ > 0) return {dt_fixed_, "fixed dt"};
    std::string limit;
    double dt = gs_->stable_dt(cfl_, limit);
    // From rest a flow driven by walls or gravity is bounded by its velocity scale.
    double hmin = grid_.h[0];
    for (int d = 1; d < grid_.dim; ++d) hmin = std::min(hmin, grid_.h[d]);
    const double dt_scale = cfl_ * hmin / U_ref_;
    if (dt_scale < dt) {
      dt = dt_scale;
      limit = "velocity-scale CFL";
    }
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s %.3g", limit.c_str(), cfl_);
    return {dt, buf};
  }
  void step(double t, double dt) override {
    gs_->step(dt);
    t_next_ = t + dt;
    const auto& st = gs_->last_stats();
    if (!st.converged) ++unconverged_;
    worst_iterations_ = std::max(worst_iterations_, st.worst_iterations);
  }
  std::vector<std::pair<std::string, std::string>> candidates() const override { return gs_->monitored(); }
  std::string candidate_problem() const override { return gs_->candidate_problem(); }
  void commit() override {
    const auto& st = gs_->last_stats();
    mass_out_ += st.outflow;
    transport_loss_ -= st.transport_energy;
    dissipated_ += st.temperature.dissipated;
    floor_heat_ += st.temperature.floor_added;
    heat_withheld_ += st.temperature.withheld;
    rho_max_seen_ = std::max(rho_max_seen_, st.rho_max);
    rho_min_seen_ = std::min(rho_min_seen_, st.rho_min);
    gs_->commit();
    ++steps_;
    series_.push_back(sample(t_next_));
  }
  double reference_scale(const std::string& f) const override {
    if (f == "rho") return gs_->options().material.rho_cp;
    if (f == "T") return std::max(T0_, U_ref_ * U_ref_);
    return U_ref_;
  }

  std::vector<Result> results(double t) override {
    const granular::Material& m = gs_->options().material;
    std::vector<Result> r;
    r.push_back({"steps", double(steps_), "1"});
    r.push_back({"unconverged_solves", double(unconverged_), "1"});
    r.push_back({"worst_solve_iterations", double(worst_iterations_), "1"});
    r.push_back({"eta0", m.eta0, "kg/m^2"});
    r.push_back({"zeta0", m.zeta0, "kg/m^2"});
    r.push_back({"lambda0", m.lambda0, "kg/m^2"});
    r.push_back({"eps0", m.eps0, "m^5/kg^2"});
    const double M = mass();
    r.push_back({"mass", M, "kg"});
    r.push_back({"mass_out", mass_out_, "kg"});
    r.push_back({"mass_change_relative", mass0_ > 0 ? (M + mass_out_ - mass0_) / mass0_ : 0.0, "1"});
    r.push_back({"rho_max_over_run", rho_max_seen_, "kg/m^3"});
    r.push_back({"rho_min_over_run", rho_min_seen_, "kg/m^3"});
    r.push_back({"rho_max_over_rho_cp", rho_max_seen_ / m.rho_cp, "1"});
    r.push_back({"kinetic_energy", sample(t).ke, grid_.dim == 2 && !grid_.axisymmetric() ? "J/m" : "J"});
    const Means mean = means();
    r.push_back({"rho_mean", mean.rho, "kg/m^3"});
    r.push_back({"T_mean", mean.T, "m^2/s^2"});
    r.push_back({"P_mean", mean.P, "Pa"});
    if (g_mag_ == 0 && wall_speed_ == 0) {
      // Homogeneous cooling: the exact T(t) of the implemented eps at the mean density.
      const double exact = granular::homogeneous_cooling_temperature(m, mean.rho, T0_, t);
      r.push_back({"cooling_T_exact", exact, "m^2/s^2"});
      r.push_back({"cooling_error_relative", exact > 0 ? (mean.T - exact) / exact : mean.T, "1"});
    }
    if (wall_speed_ > 0 && g_mag_ == 0) {
      // Simple shear: the shear stress over the pressure, against the derived friction.
      r.push_back({"shear_rate", mean.gamma, "1/s"});
      r.push_back({"shear_stress", mean.tau, "Pa"});
      r.push_back({"shear_friction", mean.P_mid > 0 ? mean.tau / mean.P_mid : 0.0, "1"});
      r.push_back({"shear_friction_theory", granular::steady_shear_friction(m, mean.rho_mid), "1"});
      r.push_back({"shear_T_theory", granular::steady_shear_temperature(m, mean.rho_mid, mean.gamma), "m^2/s^2"});
      r.push_back({"kinetic_pressure_mean", mean.PK, "Pa"});
    }
    if (grid_.axisymmetric() && store_.has("w")) {
      // The angular-momentum flux r^2 tau_r_theta through every interior r-face (z-averaged):
      // constant across the gap of a steady annulus whatever the density and temperature do.
      const Grid g = grid_;
      const ConstView rho = store_["rho"].view(), T = store_["T"].view(), w = store_["w"].view();
      const double floor = gs_->options().rho_floor;
      std::vector<double> flux;
      for (int i = 1; i < g.n[0]; ++i) {
        double sum = 0;
        for (int j = 0; j < g.n[1]; ++j) {
          auto eta = [&](int ii) {
            return std::min(1.0, rho(ii, j, 0) / floor) * granular::transport(m, rho(ii, j, 0), T(ii, j, 0)).eta;
          };
          const double rf = g.face(0, i), ef = 0.5 * (eta(i - 1) + eta(i)), wf = 0.5 * (w(i - 1, j, 0) + w(i, j, 0));
          sum += rf * rf * ef * ((w(i, j, 0) - w(i - 1, j, 0)) / g.h[0] - wf / rf);
        }
        flux.push_back(sum / g.n[1]);
      }
      if (!flux.empty()) {
        const auto [lo, hi] = std::minmax_element(flux.begin(), flux.end());
        double avg = 0;
        for (double f : flux) avg += f / double(flux.size());
        r.push_back({"angular_momentum_flux_spread", avg != 0 ? (*hi - *lo) / std::fabs(avg) : 0.0, "1"});
        // 2 pi r^2 tau_r_theta: the torque per metre of height the beads exert (on the inner
        // cylinder it is negative: they brake it) [N m / m].
        r.push_back({"torque_per_height", 2 * pi * avg, "N"});
      }
    }
    if (outlet_width_ > 0) {
      r.push_back({"outlet_width", outlet_width_, "m"});
      r.push_back({"discharge_rate", discharge_rate(), grid_.axisymmetric() ? "kg/s" : "kg/(s m)"});
    }
    return r;
  }

  void write_files(const std::string& dir) override {
    std::ostringstream o;
    o.precision(10);
    // The last four columns are summed since the series began (a restart begins it again): the
    // kinetic energy the momentum's upwind transport lost (not heat: the scheme's own loss), the
    // inelastic dissipation rho eps T, the heat the temperature floor added, and the heat the
    // partly empty cells' fill scaling withheld (TemperatureLedger::withheld) [J] (2-D: per m).
    o << "t,mass,mass_out,rho_max,T_mean,kinetic_energy,thermal_energy,potential_energy,transport_loss,dissipated,floor_heat,"
         "heat_withheld\n";
    for (const auto& s : series_)
      o << s.t << "," << s.mass << "," << s.mass_out << "," << s.rho_max << "," << s.T << "," << s.ke << "," << s.thermal << ","
        << s.potential << "," << s.transport_loss << "," << s.dissipated << "," << s.floor_heat << "," << s.heat_withheld << "\n";
    write_text_atomic(dir + "/granular.csv", o.str());
    // Profiles over y, averaged over x (and z): what the column test compares with its ODE.
    const Grid g = grid_;
    const ConstView rho = store_["rho"].view(), T = store_["T"].view(), P = store_["P"].view(), u = store_["u"].view(),
                    v = store_["v"].view();
    std::ostringstream p;
    p.precision(12);
    p << "y,rho,P,T,u,v\n";
    for (int j = 0; j < g.n[1]; ++j) {
      double s[5] = {0, 0, 0, 0, 0}, vol = 0;
      for (int k = 0; k < g.n[2]; ++k)
        for (int i = 0; i < g.n[0]; ++i) {
          const double V = g.cell_volume(i, j, k);
          vol += V;
          s[0] += V * rho(i, j, k); s[1] += V * P(i, j, k); s[2] += V * T(i, j, k); s[3] += V * u(i, j, k); s[4] += V * v(i, j, k);
        }
      p << g.centre(1, j);
      for (double x : s) p << "," << x / vol;
      p << "\n";
    }
    write_text_atomic(dir + "/profile_y.csv", p.str());
    // And over x (r), averaged over y and z, with the swirl where there is one.
    const ConstView w = store_.has("w") ? store_["w"].cview() : ConstView{};
    std::ostringstream px;
    px.precision(12);
    px << "x,rho,P,T,u,v,w\n";
    for (int i = 0; i < g.n[0]; ++i) {
      double s[6] = {0, 0, 0, 0, 0, 0}, vol = 0;
      for (int k = 0; k < g.n[2]; ++k)
        for (int j = 0; j < g.n[1]; ++j) {
          const double V = g.cell_volume(i, j, k);
          vol += V;
          s[0] += V * rho(i, j, k); s[1] += V * P(i, j, k); s[2] += V * T(i, j, k); s[3] += V * u(i, j, k); s[4] += V * v(i, j, k);
          if (w.p) s[5] += V * w(i, j, k);
        }
      px << g.centre(0, i);
      for (double x : s) px << "," << x / vol;
      px << "\n";
    }
    write_text_atomic(dir + "/profile_x.csv", px.str());
  }

 private:
  struct Sample {
    double t, mass, mass_out, rho_max, T, ke, thermal, potential;  // energies [J] (2-D: per m)
    double transport_loss, dissipated, floor_heat, heat_withheld;  // [J] (2-D: per m), since the series began
  };
  struct Means {
    double rho, T, P, PK, tau, gamma, P_mid, rho_mid;  // means; the shear's over the middle half
  };
  double mass() const { return volume_integral(store_["rho"].view(), grid_); }
  // The mass initialise() puts in, without touching the fields (a restart's state is loaded).
  double initial_mass() const {
    const Grid g = grid_;
    double lo[3] = {g.lo[0], g.lo[1], g.lo[2]}, hi[3] = {g.hi[0], g.hi[1], g.hi[2]};
    for (std::size_t d = 0; d < fill_lo_.size(); ++d) { lo[d] = fill_lo_[d]; hi[d] = fill_hi_[d]; }
    double m = 0.0;
    for (int k = 0; k < g.n[2]; ++k)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i) m += rho0_ * box_overlap(g, lo, hi, i, j, k) * g.cell_volume(i, j, k);
    return m;
  }
  Sample sample(double t) const {
    const Grid g = grid_;
    const ConstView rho = store_["rho"].view(), T = store_["T"].view();
    std::vector<ConstView> vel;
    for (const auto& n : gs_->velocity()) vel.push_back(store_[n].view());
    const ConstView v0 = vel[0], v1 = vel[1], v2 = vel.size() > 2 ? vel[2] : ConstView{};
    struct Acc { double m, mT, ke, rmax, pe; };
    const std::array<double, 3> gr = gravity_;
    const Acc a = parallel_reduce("granular_sample", cell_box(g.n), Acc{0, 0, 0, 0, 0},
                                  [](Acc x, Acc y) { return Acc{x.m + y.m, x.mT + y.mT, x.ke + y.ke, std::max(x.rmax, y.rmax), x.pe + y.pe}; },
                                  [=](int i, int j, int k) {
                                    const double V = g.cell_volume(i, j, k), r = rho(i, j, k);
                                    double s2 = v0(i, j, k) * v0(i, j, k) + v1(i, j, k) * v1(i, j, k);
                                    if (v2.p) s2 += v2(i, j, k) * v2(i, j, k);
                                    double phi = 0.0;  // the potential -g.x [J/kg]
                                    for (int d = 0; d < g.dim; ++d) phi -= gr[std::size_t(d)] * g.centre(d, d == 0 ? i : d == 1 ? j : k);
                                    return Acc{V * r, V * r * T(i, j, k), 0.5 * V * r * s2, r, V * r * phi};
                                  });
    return {t, a.m, mass_out_, a.rmax, a.m > 0 ? a.mT / a.m : 0.0, a.ke, 1.5 * a.mT, a.pe, transport_loss_, dissipated_, floor_heat_, heat_withheld_};
  }
  // Volume means; the shear stress and rate of simple shear (tau_xy = eta du/dy, or on an
  // axisymmetric grid tau_r_theta = eta (dw/dr - w/r)) over the middle half between the walls.
  Means means() const {
    const Grid g = grid_;
    const granular::Material m = gs_->options().material;
    const ConstView rho = store_["rho"].view(), T = store_["T"].view(), P = store_["P"].view();
    const bool axi = g.axisymmetric();
    // The sheared component and its gradient direction: from the moving walls (Cartesian: the
    // first wall pair with a tangential velocity; axisymmetric: the swirl across r).
    int d = axi ? 0 : 1, comp = axi ? 2 : 0;
    if (!axi)
      for (int f = 0; f < 2 * g.dim; ++f) {
        const auto& v = bc_.face[std::size_t(f)].velocity;
        const int c = std::fabs(v[0]) >= std::fabs(v[1]) && std::fabs(v[0]) >= std::fabs(v[2]) ? 0 : std::fabs(v[1]) >= std::fabs(v[2]) ? 1 : 2;
        if (bc_.face[std::size_t(f)].type == BcType::no_slip && v[std::size_t(c)] != 0.0) {
          d = face_dir(f);
          comp = c;
          break;
        }
      }
    const char* names[3] = {"u", "v", "w"};
    const ConstView q = store_.has(names[comp]) ? store_[names[comp]].cview() : store_["u"].cview();
    Field eta_tmp("eta_tmp", "", g);
    const View eta = eta_tmp.view();
    parallel_for("granular_means_eta", cell_box(g.n), [=](int i, int j, int k) {
      eta(i, j, k) = granular::transport(m, rho(i, j, k), T(i, j, k)).eta;
    });
    double s[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    const int n = g.n[d];
    const int dd[3] = {d == 0, d == 1, d == 2};
    for (int k = 0; k < g.n[2]; ++k)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i) {
          const double V = g.cell_volume(i, j, k);
          s[0] += V;
          s[1] += V * rho(i, j, k);
          s[2] += V * rho(i, j, k) * T(i, j, k);
          s[3] += V * P(i, j, k);
          s[4] += V * granular::kinetic_pressure(m, rho(i, j, k), T(i, j, k));
          const int c = d == 0 ? i : d == 1 ? j : k;
          if (c < n / 4 || c >= n - n / 4 || c == 0 || c == n - 1) continue;
          double grad = (q(i + dd[0], j + dd[1], k + dd[2]) - q(i - dd[0], j - dd[1], k - dd[2])) / (2 * g.h[d]);
          if (axi) grad -= q(i, j, k) / g.centre(0, i);
          s[5] += V;
          s[6] += V * eta(i, j, k) * grad;
          s[7] += V * std::fabs(grad);
          s[8] += V * P(i, j, k);
          s[9] += V * rho(i, j, k);
        }
    Means out{s[1] / s[0], s[1] > 0 ? s[2] / s[1] : 0.0, s[3] / s[0], s[4] / s[0], 0.0, 0.0, 0.0, 0.0};
    if (s[5] > 0) {
      out.tau = std::fabs(s[6] / s[5]);
      out.gamma = s[7] / s[5];
      out.P_mid = s[8] / s[5];
      out.rho_mid = s[9] / s[5];
    }
    return out;
  }
  // The mean outflow rate over the second half of the run (the start-up excluded) [kg/s].
  double discharge_rate() const {
    if (series_.size() < 4) return 0.0;
    const Sample& a = series_[series_.size() / 2];
    const Sample& b = series_.back();
    return b.t > a.t ? (b.mass_out - a.mass_out) / (b.t - a.t) : 0.0;
  }

  Grid grid_;
  FieldStore store_;
  BoundarySet bc_;
  std::unique_ptr<GranularStepper> gs_;
  double rho0_ = 0, T0_ = 0, cfl_ = 0.5, dt_fixed_ = 0, wall_speed_ = 0, g_mag_ = 0, L_ = 1, U_ref_ = 1;
  double outlet_width_ = 0;
  std::array<double, 3> gravity_{0, 0, 0};
  std::vector<double> fill_lo_, fill_hi_;
  bool shear_start_ = false;
  long long steps_ = 0, unconverged_ = 0;
  int worst_iterations_ = 0;
  double t_next_ = 0, mass0_ = 0, mass_out_ = 0, rho_max_seen_ = 0, rho_min_seen_ = 1e300;
  std::vector<Sample> series_;
  double transport_loss_ = 0, dissipated_ = 0, floor_heat_ = 0, heat_withheld_ = 0;  // [J] (Sample)
};

}  // namespace

std::unique_ptr<Model> make_granular(Scene& scene) { return std::make_unique<GranularModel>(scene); }

}  // namespace slurry
