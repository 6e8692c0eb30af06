#include "apps/models.hpp"

#include "apps/advect_scene.hpp"
#include "apps/chute_scene.hpp"
#include "apps/common_keys.hpp"
#include "apps/granular_scene.hpp"
#include "apps/mill_scene.hpp"
#include "apps/ns_scene.hpp"

namespace slurry {

const std::vector<ModelEntry>& model_registry() {
  static const std::vector<ModelEntry> registry = {
      {"advect", "passive scalar advected by a prescribed velocity (verification, demo)", advect_schema,
       make_advect},
      {"ns", "incompressible Navier-Stokes by projection, one fluid or suspension/air (THINC/VOF), Cartesian or axisymmetric with swirl",
       ns_schema, make_ns},
      {"granular", "dry granular flow: the Latz-Schmidt continuum (GRAIN) of beads, dilute to dense, Cartesian or axisymmetric with swirl",
       granular_schema, make_granular},
      {"chute", "subaqueous granular bed on an incline: the Papalexandris two-velocity, two-pressure mixture of grains and water (2-D)",
       chute_schema, make_chute},
      {"mill", "vertical rotating-disk bead mill: GRAIN beads coupled by drag to a TiO2 suspension and air (axisymmetric with swirl)",
       mill_schema, make_mill},
  };
  return registry;
}

namespace {
std::vector<std::string> model_names() {
  std::vector<std::string> names;
  for (const auto& m : model_registry()) names.push_back(m.name);
  return names;
}
const ModelEntry* find_model(const std::string& name) {
  for (const auto& m : model_registry())
    if (m.name == name) return &m;
  return nullptr;
}
}  // namespace

Schema scene_schema(const std::string& model) {
  Schema s = common_schema(model_names());
  if (const ModelEntry* m = find_model(model)) s.merge(m->schema());
  return s;
}

LoadedScene load_scene(const SceneSource& src) {
  std::string model;
  if (const auto* t = src.table.get_as<toml::table>("scene"))
    if (const auto* m = t->get_as<std::string>("model")) model = m->get();
  const ModelEntry* entry = find_model(model);
  LoadedScene out{Scene(src, scene_schema(model)), nullptr};  // throws on schema problems
  if (!entry) throw SceneError({src.file + ": scene.model: unknown model '" + model + "'"});
  out.model = entry->make(out.scene);
  out.time = read_time(out.scene);
  out.output = read_output(out.scene, out.model->output_fields());
  out.run = read_run(out.scene);
  out.perturb = read_perturbation(out.scene, out.model->fields().grid(), out.model->perturbable_fields());
  out.scene.throw_if_errors();
  return out;
}

LoadedScene load_scene_file(const std::string& file, const std::vector<std::string>& overrides) {
  return load_scene(read_scene(file, overrides));
}

}  // namespace slurry
