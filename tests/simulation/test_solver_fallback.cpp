// A preconditioner that breaks down on a real sheared configuration must not stop the run:
// ICC(1) without a shift meets an indefinite pivot on this N = 500 scene within ~80 steps
// (KSP_DIVERGED_INDEFINITE_PC, seen in practice); the solver redoes the solve with a fallback
// (the factorisation of R + 0.05 diag(R), then point-block Jacobi) until the next
// neighbour-list rebuild and the run finishes. The matrix keeps the zero blocks of the whole
// list skin here (neighbour.matrix_margin = skin): the incomplete factor's fill pattern
// includes stored zero blocks, and this breakdown was seen with that structure.
#include <gtest/gtest.h>
#include <mpi.h>
#include <petscsys.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "jamflow/config/scene.hpp"
#include "jamflow/simulation/model_from_scene.hpp"
#include "jamflow/simulation/run.hpp"
#include "jamflow/simulation/solver_options.hpp"

using namespace jamflow;

TEST(SolverFallback, RunSurvivesAnIndefiniteIncompleteFactorisation) {
  // Options only this process sees (this test has its own executable).
  PetscOptionsInsertString(nullptr, "-sub_pc_type icc -sub_pc_factor_levels 1");
  const auto scene = simulation::scene_from_string(R"(
[particles]
count = 500
volume_fraction = 0.56
[shear]
control = "stress"
stress = 1.0
strain = 0.05
[solver]
preconditioner = "icc"
[neighbour]
matrix_margin = 0.4   # the structure of the breakdown seen: ICC's fill follows the stored (zero) blocks
[output]
data_interval = 0.01
snapshot_interval = 0
checkpoint_interval = 0
)");
  const std::string dir = (std::filesystem::temp_directory_path() / "jamflow_test_solver_fallback").string();
  simulation::RunOptions o;
  o.out_dir = dir;
  o.quiet = true;
  o.petsc_prefix = "";
  EXPECT_EQ(simulation::run_scene(MPI_COMM_WORLD, scene, o), simulation::kFinished);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank == 0) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/summary.json"));
    // The breakdown did happen (this test is about it), and the fallback is not sticky: the
    // neighbour-list rebuilds of the run try ICC(1) again, which breaks down again here.
    std::ifstream in(dir + "/timings.json");
    const auto t = nlohmann::json::parse(in);
    EXPECT_GE(t.at("preconditioner_fallbacks").get<int>(), 1);
    if (t.at("rebuilds").get<int>() > 1) {
      EXPECT_GE(t.at("preconditioner_fallbacks").get<int>(), 2);
    }
  }
}

// One set of solver defaults (docs/solver.md, "Defaults"): a scene without a [solver] section
// gives exactly hydro::SolverOptions{} (what scenes/default.toml ran with before the defaults
// moved: rtol 1e-4, point-block Jacobi, pc_lag 2, guess_depth 3; seen with -ksp_view).
TEST(SolverDefaults, TheSceneDefaultsAreTheHydroDefaults) {
  const hydro::SolverOptions scene = simulation::solver_options(config::Scene{}.solver), hydro_defaults;
  EXPECT_EQ(scene.rtol, hydro_defaults.rtol);
  EXPECT_EQ(scene.max_iterations, hydro_defaults.max_iterations);
  EXPECT_EQ(scene.guess_depth, hydro_defaults.guess_depth);
  EXPECT_EQ(scene.pc_lag, hydro_defaults.pc_lag);
  EXPECT_EQ(scene.preconditioner, hydro_defaults.preconditioner);
  EXPECT_EQ(scene.overlap_width, hydro_defaults.overlap_width);
  EXPECT_EQ(hydro_defaults.rtol, 1e-4);
  EXPECT_EQ(hydro_defaults.pc_lag, 2);
  EXPECT_EQ(hydro_defaults.guess_depth, 3);
  EXPECT_EQ(hydro_defaults.preconditioner, hydro::PreconditionerKind::point_block_jacobi);
}
