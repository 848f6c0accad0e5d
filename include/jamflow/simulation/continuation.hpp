#pragma once
// Starting a run from the end of another (a stress sweep's continuation, docs/campaigns.md):
// the scene overrides that carry the previous run's final configuration and, for adaptive
// contact stiffness, its adapted kn rescaled to the new stress.
#include <string>
#include <vector>

#include "jamflow/config/scene.hpp"

namespace jamflow::simulation {

/// Overrides ("section.key=value") that start `scene` from the finished run in `previous_dir`:
/// particles.configuration = previous_dir/final_configuration.dat, and with
/// contact.stiffness = "adaptive" also contact.kn = kn_final x |sigma_new / sigma_previous|
/// (from previous_dir/summary.json; clamped to the adaptive range): the stored overlaps then
/// carry contact forces of the new stress level from the first step, instead of the default
/// kn acting on overlaps adapted to another stiffness. Throws config::SceneError (one line)
/// if the previous run did not finish.
std::vector<std::string> continuation_overrides(const std::string& previous_dir, const config::Scene& scene);

}  // namespace jamflow::simulation
