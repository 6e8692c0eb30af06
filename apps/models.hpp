#pragma once
// The models a scene can name in scene.model, and loading a scene file into a validated scene
// and a ready model.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "apps/common_keys.hpp"
#include "apps/model.hpp"
#include "core/scene.hpp"

namespace slurry {

struct ModelEntry {
  std::string name;
  std::string summary;
  std::function<Schema()> schema;                          // the model's own keys
  std::function<std::unique_ptr<Model>(Scene&)> make;      // throws SceneError on bad combinations
};

const std::vector<ModelEntry>& model_registry();
// Common keys plus those of `model` (common keys only if the model is unknown).
Schema scene_schema(const std::string& model);

struct LoadedScene {
  Scene scene;
  std::unique_ptr<Model> model;
  TimeControl time{};
  OutputControl output{};
  RunControl run{};
  Perturbation perturb{};
};

// Validates the scene (all problems at once) and builds its model; throws SceneError.
LoadedScene load_scene(const SceneSource& src);
LoadedScene load_scene_file(const std::string& file, const std::vector<std::string>& overrides);

}  // namespace slurry
