#pragma once
// The scene mapped onto the modules' own options, once (docs/architecture.md, "Options"):
// the pair interactions (pairs::InteractionModel) and the time step (dynamics::StepSettings).
// No module below simulation sees config::Scene.
#include "jamflow/config/scene.hpp"
#include "jamflow/dynamics/integrator.hpp"
#include "jamflow/pairs/interaction_model.hpp"

namespace jamflow::simulation {

/// The pair interactions of a scene, in internal units (docs/conventions.md), with the
/// standard force kinds.
pairs::InteractionModel model_from_scene(const config::Scene& scene);

/// The [integrator] and [neighbour] keys the time step reads.
dynamics::StepSettings step_settings(const config::Scene& scene);

}  // namespace jamflow::simulation
