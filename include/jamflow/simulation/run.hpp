#pragma once
// One simulation run from a scene to its outputs (docs/output-formats.md): the wiring of
// configuration, domain, solver, integrator, statistics, flow-state detection, checkpoints
// and files. Holds no physics of its own.
#include <mpi.h>

#include <memory>
#include <string>
#include <vector>

#include "jamflow/config/scene.hpp"
#include "jamflow/pairs/interaction_model.hpp"

namespace jamflow::simulation {

/// Exit codes of `jamflow run` (README.md, "Using it").
enum ExitCode : int { kFinished = 0, kBadInput = 2, kFailed = 3, kWallLimit = 4 };

struct RunOptions {
  std::string out_dir = "out";
  bool quiet = false;
  std::string version = "unknown";
  std::string petsc_prefix = "jamflow_";
  /// Force kinds run after the scene's own (pairs/kinds.hpp): how a program or test adds an
  /// interaction of its own without editing the engine (docs/interactions.md).
  pairs::ForceKinds extra_forces;
};

/// Collective. Runs the scene into options.out_dir. Returns an ExitCode; diagnoses on
/// rank 0's stderr.
int run_scene(MPI_Comm comm, const config::Scene& scene, const RunOptions& options);

/// Collective. Continues the run in `dir` from dir/checkpoint.h5 (scene in dir/scene.toml).
int restart_run(MPI_Comm comm, const std::string& dir, const RunOptions& options);

}  // namespace jamflow::simulation
