// solver.overlap (additive Schwarz over a ghost layer, docs/solver.md) changes the
// preconditioner only: a run must give the block-Jacobi trajectory to solver tolerance, on
// one rank (where periodic images of a rank's own particles are its only ghosts and must not
// enter the overlap) and on several.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <nlohmann/json.hpp>

#include "jamflow/config/scene.hpp"
#include "jamflow/simulation/run.hpp"

using namespace jamflow;

namespace {
nlohmann::json run_with_overlap(double overlap, const std::string& name) {
  auto scene = config::scene_from_string(R"(
[particles]
count = 200
volume_fraction = 0.56
[shear]
control = "stress"
stress = 1.0
strain = 0.005
[solver]
preconditioner = "icc"
ksp_rtol = 1e-10
[output]
data_interval = 0.005
snapshot_interval = 0
checkpoint_interval = 0
)");
  scene.solver.overlap = overlap;
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("jamflow_test_overlap_" + name + "_np" + std::to_string(size))).string();
  simulation::RunOptions o;
  o.out_dir = dir;
  o.quiet = true;
  o.petsc_prefix = "";
  EXPECT_EQ(simulation::run_scene(MPI_COMM_WORLD, scene, o), simulation::kFinished);
  std::ifstream in(dir + "/summary.json");
  return nlohmann::json::parse(in);
}
}  // namespace

TEST(SolverOverlap, SameTrajectoryAsBlockJacobiToSolverTolerance) {
  const auto plain = run_with_overlap(0.0, "plain");
  const auto overlap = run_with_overlap(1.5, "overlap");
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) return;
  EXPECT_EQ(plain.at("steps").get<int>(), overlap.at("steps").get<int>());
  const double a = plain.at("eta_r").at("mean").get<double>(), b = overlap.at("eta_r").at("mean").get<double>();
  EXPECT_LT(std::abs(a - b) / std::abs(a), 1e-6) << a << " vs " << b;
  const double ra = plain.at("shear_rate").at("mean").get<double>();
  const double rb = overlap.at("shear_rate").at("mean").get<double>();
  EXPECT_LT(std::abs(ra - rb) / std::abs(ra), 1e-6) << ra << " vs " << rb;
}
