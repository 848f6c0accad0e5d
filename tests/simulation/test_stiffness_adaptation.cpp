// Adaptive contact stiffness between output rows (docs/flow-states.md, "Contact stiffness"):
// a run whose rows are rare still adapts kn every contact.adapt_steps steps. With overlaps
// far below the target every adaptation is the lower clamp 0.7, so kn_final is known
// exactly from the step count (the number of adaptations); on 1 and 2 ranks alike (every rank holds the same reduced
// overlaps and steps).
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "jamflow/config/scene.hpp"
#include "jamflow/simulation/model_from_scene.hpp"
#include "jamflow/simulation/run.hpp"

#include "support/mpi_world.hpp"

using namespace jamflow;
using jamflow::testing_support::fresh_world_dir;

namespace {

nlohmann::json run_and_read(const std::string& name, const std::vector<std::string>& extra) {
  // A committed steady state with contacts (bench/testdata/states/N500_s1: phi 0.56, 1 sigma0).
  const std::string src = JAMFLOW_SOURCE_DIR;
  std::vector<std::string> sets = {"particles.configuration=\"" + src +
                                       "/bench/testdata/states/N500_s1/final_configuration.dat\"",
                                   "shear.stress=1",
                                   "contact.stiffness=\"adaptive\"",
                                   "contact.kn=2000",
                                   "contact.overlap_target=0.2",
                                   "shear.strain=0.003",
                                   "output.data_interval=1",
                                   "output.checkpoint_interval=0"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  const config::Scene scene = simulation::load_scene(src + "/scenes/validation.toml", sets);
  const std::string dir = fresh_world_dir("adapt", name);
  simulation::RunOptions o;
  o.out_dir = dir;
  o.quiet = true;
  o.petsc_prefix = "";
  EXPECT_EQ(simulation::run_scene(MPI_COMM_WORLD, scene, o), 0);
  std::ifstream f(dir + "/summary.json");
  return nlohmann::json::parse(f);
}
}  // namespace

TEST(AdaptiveStiffness, KnAdaptsEveryAdaptStepsBetweenRareRows) {
  // Rows only at the start and the end (data_interval 1 > strain 0.003): without the step
  // rule kn adapts once, at the final row; with adapt_steps = 20 also after every 20 steps.
  const auto rows_only = run_and_read("rows_only", {"contact.adapt_steps=1000000000"});
  const auto by_steps = run_and_read("by_steps", {"contact.adapt_steps=20"});
  // Overlaps about 0.005 a at kn 2000 (0.03 at the lowest kn reached) against a target of
  // 0.2: every factor is the clamp 0.7.
  EXPECT_NEAR(rows_only["kn_final"].get<double>(), 2000 * 0.7, 1e-9);
  const long long steps = by_steps["steps"].get<long long>();
  ASSERT_GE(steps, 40);  // the rule acted at least twice
  const double expected = 2000 * std::pow(0.7, static_cast<double>(steps / 20 + 1));
  EXPECT_NEAR(by_steps["kn_final"].get<double>(), expected, 1e-9 * expected) << steps << " steps";
  // A softer contact takes longer steps: fewer steps for the same strain.
  EXPECT_LT(steps, rows_only["steps"].get<long long>());
}
