#pragma once
// The scene mapped onto the modules' own options, once (docs/architecture.md, "Options"):
// the pair interactions (pairs::InteractionModel) and the time step (dynamics::StepSettings);
// and the scene sections the force kinds declare (docs/interactions.md, "Scene parameters"),
// handed to config's parser, with [contact] read back typed for the stiffness control
// (contact_settings). No module below simulation sees config::Scene.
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

/// How the contact spring constant kn is chosen (contact.stiffness; docs/method.md section 3.5).
enum class ContactStiffness {
  adaptive,  ///< start at kn, adapt so that the largest overlap stays near overlap_target
  fixed,     ///< kn as given
  stress     ///< kn = kn_per_stress * |shear.stress| (LF_DEM's "kn = ...s"); stress control only
};
std::string to_string(ContactStiffness v);
/// Range of an adapted kn, in F0/a (docs/flow-states.md, "Contact stiffness").
inline constexpr double kAdaptiveKnMin = 10.0;
inline constexpr double kAdaptiveKnMax = 1e8;

/// The [contact] section, typed: the contact kind's parameters (pairs/kinds.cpp, ContactSprings;
/// docs/scene-keys.md), from Scene::declared or, for a key the scene lacks, the kind's default.
/// The kernel's values (friction, kt_ratio, relaxation_time) reach the model through
/// ContactSprings::configure; this is for the readers outside the kernel: the starting kn,
/// the stiffness adaptation of a run and of a continuation.
struct ContactSettings {
  double friction = 0.0;
  ContactStiffness stiffness = ContactStiffness::adaptive;
  double kn = 0.0;               ///< F0/a: fixed value, or the starting value (adaptive)
  double kn_per_stress = 0.0;    ///< (F0/a)/sigma0, used when stiffness = stress
  double kt_ratio = 0.0;         ///< kt/kn
  double overlap_target = 0.0;   ///< a, target largest overlap (adaptive)
  double relaxation_time = 0.0;  ///< tau_n, normal dashpot time
  int adapt_steps = 0;           ///< adaptive: also adapt after this many steps without a row
};
ContactSettings contact_settings(const config::Scene& scene);

/// The normal spring constant at the start of a run, in F0/a: contact.kn, or
/// contact.kn_per_stress * |shear.stress| when contact.stiffness = stress.
double initial_normal_stiffness(const config::Scene& scene);

/// The [integrator] and [neighbour] keys the time step reads.
dynamics::StepSettings step_settings(const config::Scene& scene);

}  // namespace jamflow::simulation
