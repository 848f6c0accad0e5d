#pragma once
// Local campaign runner (docs/campaigns.md, "Runner"): a pool of J concurrent
// `mpirun -np R jamflow run ...` processes over the points of a campaign, with resume
// rules that depend only on the files in each point's folder.
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "jamflow/campaign/spec.hpp"

namespace jamflow::campaign {

/// The engine's exit codes (the `jamflow run` contract).
inline constexpr int kExitFinished = 0;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitRunFailed = 3;
inline constexpr int kExitWallLimit = 4;

struct RunnerOptions {
  std::string jamflow_executable;  ///< absolute path of `jamflow`
  int jobs = 1;                    ///< concurrent points, >= 1
  int ranks_per_job = 1;           ///< MPI ranks per point, >= 1
  /// MPI launcher; "" runs the executable directly (one process, e.g. for tests).
  std::string mpirun = "mpirun";
  std::vector<std::string> petsc_options;  ///< passed after "--" to fresh runs
  int max_restarts = 10;                   ///< restarts per point after exit 4, in one invocation
  double progress_interval_s = 30.0;       ///< a progress line at least this often (and per event)
  double poll_interval_s = 0.05;           ///< how often finished children are looked for
  std::ostream* progress = nullptr;        ///< progress lines; nullptr = std::cout
};

/// How a point's folder says it must be started.
enum class StartMode { skip, restart, fresh };
/// skip: DIR/summary.json exists; restart: DIR/checkpoint.h5 exists; fresh: neither.
StartMode start_mode(const std::string& run_dir);

enum class PointState { pending, running, finished, failed, stopped, blocked };
std::string to_string(PointState s);

struct PointStatus {
  PointState state = PointState::pending;
  std::optional<int> exit_code;  ///< last exit code (128 + n for signal n)
  double wall_seconds = 0.0;     ///< summed over the attempts of this and earlier invocations
  int attempts = 0;              ///< launches in this invocation
  std::string flow_state;        ///< "state" of summary.json once finished
  std::string continued_from;    ///< folder it started from (continuation), "" = its scene
  std::string message;           ///< why it failed / is blocked
};

struct RunReport {
  std::size_t finished = 0, failed = 0, stopped = 0, blocked = 0;
  std::vector<PointStatus> points;
};

/// The argument vector that runs `point` now (launcher included), given its start mode and
/// the point it continues from (continuation_source; nullopt: from its own scene).
std::vector<std::string> point_command(const CampaignSpec& spec, const std::vector<Point>& points, std::size_t index,
                                       StartMode mode, const RunnerOptions& opts, std::optional<std::size_t> source);

/// Folder of a point: <spec.out_dir>/<folder>.
std::string run_dir(const CampaignSpec& spec, const Point& point);

/// Runs every unfinished point (writing its scene.toml first), keeps
/// <out>/campaign_status.json current, and returns when nothing is left to start.
/// Throws CampaignError for bad options.
RunReport run_points(const CampaignSpec& spec, const std::vector<Point>& points,
                     const std::vector<config::Scene>& scenes, const RunnerOptions& opts);

}  // namespace jamflow::campaign
