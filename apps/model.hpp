#pragma once
// What the run driver needs from a scene's model. A model owns its fields (only those its
// scene switches on), advances them into candidate buffers, and commits them once the driver has
// checked that they are healthy. Virtual calls happen here, once per step, never in a kernel.

#include <map>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "core/field.hpp"
#include "core/snapshot.hpp"

namespace slurry {

struct DtLimit {
  double dt;          // [s]
  std::string what;   // which limit binds, for the log ("advective CFL 0.4")
};

class Model {
 public:
  virtual ~Model() = default;
  virtual std::string name() const = 0;
  virtual FieldStore& fields() = 0;
  // Fields a snapshot may hold (output.fields chooses among them).
  virtual std::vector<std::string> output_fields() const = 0;
  // Vectors a snapshot writes beside their components (for ParaView), from output fields.
  virtual std::vector<SnapshotVector> output_vectors() const { return {}; }
  // The state that a checkpoint must hold to restart bit for bit.
  virtual std::vector<std::string> state_fields() const = 0;
  virtual void initialise() = 0;
  // State fields a scene may perturb (perturb.fields) between initialise() and prepare().
  virtual std::vector<std::string> perturbable_fields() const { return {}; }
  // Called once after initialise() and the scene's perturbations, before the first step (not on
  // a restart): makes the initial state consistent (the incompressible models project here).
  virtual void prepare() {}
  // Called instead of initialise() when a run resumes from a checkpoint written after `step`
  // steps (the state fields are loaded): for counters the state itself does not carry.
  virtual void restarted(long long /*step*/) {}
  // Numbers beyond the state fields that a checkpoint must hold for a resumed run to go on as
  // the uninterrupted one would (an energy budget's accumulated work); given back after
  // restarted().
  virtual std::map<std::string, double> checkpoint_reals() const { return {}; }
  // The run's output folder, given before initialise() or restarted(): where a model keeps the
  // time series it writes while running (and reads back on a restart).
  virtual void set_output_dir(const std::string& /*dir*/) {}
  // Called after every checkpoint the driver writes: the moment to bring those files up to date,
  // so that a killed run loses no more of them than of its state.
  virtual void checkpointed() {}
  virtual void restore_reals(const std::map<std::string, double>& /*reals*/) {}
  // Why a checkpoint's numbers (checkpoint_reals() as an earlier version wrote them) cannot be
  // continued, e.g. a budget booked another way since; empty if they can. Asked before anything
  // is written, so that a refused restart (exit 2) leaves the folder as it was.
  virtual std::string restart_refusal(const std::map<std::string, double>& /*reals*/) const { return {}; }
  virtual DtLimit stable_dt(double t) = 0;
  // Advances the state from t to t + dt into candidate buffers.
  virtual void step(double t, double dt) = 0;
  // (state field, its candidate) pairs, checked by the driver before commit().
  virtual std::vector<std::pair<std::string, std::string>> candidates() const = 0;
  virtual void commit() = 0;
  // A physical bound the candidate breaks (a density at close packing, a negative temperature),
  // in words with the cell; "" when none. The driver checks it after every step and stops the
  // run as it does on a blow-up (exit 3, last_good.h5): a model reports, it never clamps.
  virtual std::string candidate_problem() const { return {}; }
  // A magnitude the field may legitimately reach (its unit); blow-up means growth far past it.
  virtual double reference_scale(const std::string& field) const = 0;
  // Warnings about the set-up (e.g. a CFL number past the scheme's limit), logged before a run.
  virtual std::vector<std::string> warnings() const { return {}; }
  // Model-specific results at the end of a run (errors against an exact solution, ...), as
  // (name, value, unit) rows; the driver logs them and writes summary.csv.
  struct Result {
    std::string name;
    double value;
    std::string unit;
  };
  virtual std::vector<Result> results(double /*t*/) { return {}; }
  // True once the model has reached its own stopping criterion (a steady state): the driver then
  // ends the run as if t_end were reached. `why` says what was reached, for the log.
  virtual bool finished(std::string& /*why*/) const { return false; }
  // Extra result files (profiles, time series) written into the output folder at the end.
  virtual void write_files(const std::string& /*dir*/) {}
};

}  // namespace slurry
