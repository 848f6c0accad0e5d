#pragma once
// Checkpoints: everything needed to continue a run as if it had not stopped (positions,
// contact history, strain/shift, time, step, stiffness, output clocks, flow-state window,
// and the column owner table), in one HDF5 file written atomically (tmp + rename).
#include <mpi.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "jamflow/dynamics/integrator.hpp"

namespace jamflow::simulation {

/// What accumulates between two rheology rows (a wall-clock checkpoint can fall between).
struct Interval {
  double max_overlap = 0.0, dt_sum = 0.0;
  long long steps = 0, cg = 0;
  void add_step(double step_max_overlap, double dt, int cg_iterations) {
    max_overlap = std::max(max_overlap, step_max_overlap);
    dt_sum += dt;
    cg += cg_iterations;
    ++steps;
  }
  double mean_dt() const { return steps > 0 ? dt_sum / steps : 0.0; }
};

/// Steps and largest overlap since adaptive kn last adapted (docs/flow-states.md,
/// "Contact stiffness").
struct AdaptationWindow {
  double max_overlap = 0.0;
  long long steps = 0;
  void add_step(double step_max_overlap) {
    max_overlap = std::max(max_overlap, step_max_overlap);
    ++steps;
  }
};

struct Clocks {
  double next_output = 0.0, next_snapshot = 0.0, next_checkpoint = 0.0;
  long long snapshot_index = 0;
  Interval interval;
  /// Equal to `interval`'s overlap and steps unless a slow run adapted between rows.
  AdaptationWindow since_adaptation;
  /// What the run cost before the current segment (a segment: a fresh start or a restart, up to
  /// its last checkpoint): wall seconds and segments, summed over the checkpoints' history
  /// (summary.json wall_seconds_total, docs/output-formats.md). -1: not known, the run was
  /// continued from a checkpoint written before these were recorded.
  double earlier_wall_seconds = 0.0;
  long long earlier_segments = 0;
};

struct Checkpoint {
  Configuration configuration;                 ///< positions by gid, box, strain
  std::vector<pairs::ContactRecord> contacts;  ///< every contact once
  std::vector<int> owners;                     ///< column owner table
  int ranks = 1;
  double time = 0.0, kn = 0.0;
  double dt_error_cap = std::numeric_limits<double>::infinity();  ///< SimulationState::dt_error_cap
  double strain_start = 0.0;                                      ///< box strain when the run started
  long long step = 0;
  Clocks clocks;
  std::vector<double> flow_state;  ///< FlowStateDetector::serialise()
};

/// Collective. Via path + ".tmp" and rename: a failed or interrupted write leaves the previous
/// file under `path`. `before_write`: the writer's test seam (io::H5Writer).
void write_checkpoint(MPI_Comm comm, const std::string& path, const dynamics::SimulationState& state,
                      const parallel::ColumnDecomposition& decomposition, double kn, const Clocks& clocks,
                      const std::vector<double>& flow_state, double strain_start,
                      std::function<void()> before_write = {});
/// Collective; every rank gets the whole checkpoint.
Checkpoint read_checkpoint(MPI_Comm comm, const std::string& path);

/// Collective: the whole configuration (positions by gid) on every rank.
Configuration gather_configuration(MPI_Comm comm, const ParticleStore& store, const LeesEdwards& le);

}  // namespace jamflow::simulation
