#include "jamflow/simulation/continuation.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "jamflow/simulation/model_from_scene.hpp"

namespace jamflow::simulation {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void refuse(const std::string& dir, const std::string& why) {
  throw config::SceneError("jamflow run: --continue-from " + dir + ": " + why +
                           " (allowed: the folder of a finished jamflow run)");
}

/// kn_final and the imposed stress of a finished run's summary.json.
std::pair<double, double> final_stiffness_and_stress(const std::string& dir) {
  const fs::path path = fs::path(dir) / "summary.json";
  std::ifstream in(path);
  if (!in) refuse(dir, "no summary.json");
  nlohmann::json j;
  try {
    in >> j;
    return {j.at("kn_final").get<double>(), j.at("stress").get<double>()};
  } catch (const nlohmann::json::exception&) {
    refuse(dir, "summary.json has no numeric kn_final and stress");
  }
}

}  // namespace

std::vector<std::string> continuation_overrides(const std::string& previous_dir, const config::Scene& scene) {
  // Absolute: a relative folder means the working directory, not the scene file's.
  const fs::path conf = fs::absolute(fs::path(previous_dir) / "final_configuration.dat");
  if (!fs::exists(conf)) refuse(previous_dir, "no final_configuration.dat (the run did not finish)");
  std::vector<std::string> sets = {"particles.configuration=\"" + conf.string() + "\""};
  if (contact_settings(scene).stiffness != ContactStiffness::adaptive) return sets;
  auto [kn, previous_stress] = final_stiffness_and_stress(previous_dir);
  // Contact forces ~ kn x overlap and scale with the stress: rescaling kn with the stress lets
  // the inherited overlaps carry the new stress level at once (the adaptation then refines it).
  const bool scalable = scene.shear.control == config::ShearControl::stress && scene.shear.stress &&
                        std::abs(previous_stress) > 0.0;
  if (scalable) kn *= std::abs(*scene.shear.stress / previous_stress);
  kn = std::clamp(kn, kAdaptiveKnMin, kAdaptiveKnMax);
  sets.push_back(fmt::format("contact.kn={:.17g}", kn));
  return sets;
}

}  // namespace jamflow::simulation
