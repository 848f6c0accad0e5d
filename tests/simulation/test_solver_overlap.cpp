// solver.overlap (additive Schwarz over a ghost layer, docs/solver.md) and
// solver.preconditioner change the preconditioner only: a run must give the block-Jacobi
// trajectory to solver tolerance, on one rank (where periodic images of a rank's own particles
// are its only ghosts and must not enter the overlap) and on several.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "jamflow/config/scene.hpp"
#include "jamflow/simulation/model_from_scene.hpp"
#include "jamflow/simulation/run.hpp"

using namespace jamflow;

namespace {
nlohmann::json run_with(config::Preconditioner pc, double overlap, const std::string& name) {
  auto scene = simulation::scene_from_string(R"(
[particles]
count = 200
volume_fraction = 0.56
[shear]
control = "stress"
stress = 1.0
strain = 0.005
[solver]
ksp_rtol = 1e-10
[output]
data_interval = 0.005
snapshot_interval = 0
checkpoint_interval = 0
)");
  scene.solver.preconditioner = pc;
  scene.solver.overlap = overlap;
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("jamflow_test_overlap_" + name + "_np" + std::to_string(size)))
          .string();
  simulation::RunOptions o;
  o.out_dir = dir;
  o.quiet = true;
  o.petsc_prefix = "";
  EXPECT_EQ(simulation::run_scene(MPI_COMM_WORLD, scene, o), simulation::kFinished);
  std::ifstream in(dir + "/summary.json");
  return nlohmann::json::parse(in);
}
}  // namespace

/// Same steps, and eta_r and rate to 1e-6, on rank 0.
void expect_same_run(const nlohmann::json& a, const nlohmann::json& b) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) return;
  EXPECT_EQ(a.at("steps").get<int>(), b.at("steps").get<int>());
  for (const char* key : {"eta_r", "shear_rate"}) {
    const double x = a.at(key).at("mean").get<double>(), y = b.at(key).at("mean").get<double>();
    EXPECT_LT(std::abs(x - y) / std::abs(x), 1e-6) << key << ": " << x << " vs " << y;
  }
}

TEST(SolverOverlap, SameTrajectoryAsBlockJacobiToSolverTolerance) {
  expect_same_run(run_with(config::Preconditioner::icc, 0.0, "plain"),
                  run_with(config::Preconditioner::icc, 1.5, "overlap"));
}

TEST(SolverPreconditioner, PointBlockJacobiGivesTheBlockIccTrajectoryToSolverTolerance) {
  expect_same_run(run_with(config::Preconditioner::icc, 0.0, "icc"),
                  run_with(config::Preconditioner::pbjacobi, 0.0, "pbjacobi"));
}
