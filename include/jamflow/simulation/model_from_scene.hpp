#pragma once
// The scene mapped onto the modules' own options, once (docs/architecture.md, "Options"):
// the pair interactions (pairs::InteractionModel) and the time step (dynamics::StepSettings);
// and the scene sections the force kinds declare (docs/interactions.md, "Scene parameters"),
// handed to config's parser. No module below simulation sees config::Scene.
#include <string>
#include <vector>

#include "jamflow/config/scene.hpp"
#include "jamflow/dynamics/integrator.hpp"
#include "jamflow/pairs/interaction_model.hpp"

namespace jamflow::simulation {

/// The sections [<kind>] of the kinds with scene parameters (pairs::ForceKind::parameters):
/// the standard kinds, then `extra` (a program's or test's own, RunOptions::extra_forces).
/// Throws std::logic_error when two kinds declare the same section.
config::SceneSchema scene_schema(const pairs::ForceKinds& extra = {});

/// config::load_scene / scene_from_string with scene_schema(extra): every scene a run reads.
config::Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {},
                         const pairs::ForceKinds& extra = {});
config::Scene scene_from_string(const std::string& toml_text, const std::vector<std::string>& overrides = {},
                                const std::string& base_dir = ".", const pairs::ForceKinds& extra = {});

/// The pair interactions of a scene, in internal units (docs/conventions.md): the standard
/// force kinds and then `extra`, each kind's parameters from its scene section (a key the scene
/// lacks takes the kind's default) and ForceKind::configure.
pairs::InteractionModel model_from_scene(const config::Scene& scene, const pairs::ForceKinds& extra = {});

/// The [integrator] and [neighbour] keys the time step reads.
dynamics::StepSettings step_settings(const config::Scene& scene);

}  // namespace jamflow::simulation
