#pragma once
// Campaign files (docs/campaigns.md): a base scene, sweep axes over scene keys, fixed
// overrides and options. Their cartesian product gives the points; every point has a
// folder name derived only from its parameter values, so the same campaign always maps to
// the same folders (which is what makes resuming an interrupted campaign possible).
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "jamflow/config/scene.hpp"
#include "jamflow/input_error.hpp"

namespace jamflow::campaign {

/// A bad campaign file or a point that does not validate. what() is one line:
///   "campaign: <where>: <problem>; allowed: <what is allowed>"
/// A kind of InputError (exit 2 from the command line).
class CampaignError : public InputError {
 public:
  using InputError::InputError;
};

/// One value of a sweep axis.
struct SweepValue {
  std::string toml;              ///< the value as TOML text, as passed in "--set key=<toml>"
  std::string label;             ///< its text in folder names (%g for numbers)
  std::optional<double> number;  ///< numeric value (integers and floats), for ordering
};

/// One swept scene key ("shear.stress") and its values, in the order given.
struct Axis {
  std::string key;    ///< "section.key", a documented scene key
  std::string alias;  ///< short name used in folder names (alias_for_key)
  std::vector<SweepValue> values;
};

/// Settings that only the emitted cluster job scripts use ([cluster] table).
struct ClusterSettings {
  int nodes = 1;
  std::string time = "24:00:00";     ///< wall-clock limit per array task
  std::string partition;             ///< "" = site default (no directive written)
  std::string account;               ///< "" = none
  std::string queue;                 ///< PBS queue; "" = none
  std::vector<std::string> modules;  ///< "module load" arguments, one line each
  std::string launcher;              ///< "" = srun (slurm) / mpiexec -n R (pbs) / mpirun -np R
  int max_concurrent = 0;            ///< slurm "%N" array throttle; 0 = none
  std::string templates_dir;         ///< "" = the job-templates/ folder of the source tree
};

/// Where a continued point starts (options.continue_from, docs/campaigns.md section 3).
enum class ContinueFrom {
  previous,      ///< the final configuration of the next lower stress, whatever its state
  last_flowing,  ///< that of the highest lower stress that ended "flowing"; none: the scene's own
};

/// A parsed campaign file.
struct CampaignSpec {
  std::string name;
  std::string campaign_file;       ///< absolute path
  std::string base_scene;          ///< absolute path of the base scene file
  std::string out_dir;             ///< absolute; default <campaign dir>/runs/<name>
  std::vector<Axis> axes;          ///< in canonical order (axis_order), shear.stress last
  std::vector<std::string> fixed;  ///< "section.key=value" overrides for every point
  bool continuation = false;
  ContinueFrom continue_from = ContinueFrom::previous;
  ClusterSettings cluster;
};

/// One point of the campaign.
struct Point {
  std::size_t index = 0;                 ///< position in points(), 0-based
  std::string folder;                    ///< e.g. "phi0.56_FA0.3_N500_seed1_stress10"
  std::vector<std::string> sets;         ///< the axis overrides "section.key=value"
  std::vector<std::size_t> value_index;  ///< chosen value of each axis
  std::optional<std::size_t> previous;   ///< continuation: the point it starts from
  std::size_t chain = 0;                 ///< continuation chain (= index without continuation)
};

/// The point that point `index` continues from, given the flow states ("state" of
/// summary.json) of the finished points: its predecessor, or with last_flowing the nearest
/// point down its chain that ended "flowing". nullopt: it starts from its own scene's
/// configuration (no predecessor, or none of them flowed). Only the chain below `index` is read.
std::optional<std::size_t> continuation_source(const CampaignSpec& spec, const std::vector<Point>& points,
                                               std::size_t index, const std::vector<std::string>& flow_states);

/// The options.continue_from value as written in campaign files ("previous", "last_flowing").
std::string to_string(ContinueFrom c);

/// Parses a campaign file. Throws CampaignError (also for a base scene that cannot be read).
CampaignSpec load_campaign(const std::string& path);

/// As load_campaign, from text; `campaign_file` names the file for messages and for
/// resolving relative paths (it need not exist).
CampaignSpec campaign_from_string(const std::string& text, const std::string& campaign_file);

/// The folder-name alias of a scene key (docs/campaigns.md, alias table): "phi" for
/// particles.volume_fraction, ..., and the bare key name for keys without an alias.
std::string alias_for_key(const std::string& key);

/// The cartesian product of the axes, last axis fastest. With continuation the points of a
/// chain (all axes but shear.stress equal) are consecutive and ordered by |stress|.
std::vector<Point> expand_points(const CampaignSpec& spec);

/// Builds and validates every point's resolved scene (base scene + fixed + axis overrides)
/// before anything runs; throws CampaignError naming the point's folder and the scene
/// message. With continuation, particles.configuration of a continued point is left as
/// the base value here (its file does not exist yet).
std::vector<config::Scene> validate_points(const CampaignSpec& spec, const std::vector<Point>& points);

/// All overrides for a point in the order they are applied: fixed first, then the axes.
std::vector<std::string> point_overrides(const CampaignSpec& spec, const Point& point);

/// Where a finished point leaves its final configuration (the continuation contract:
/// the engine writes DIR/final_configuration.dat, LF_DEM format, at the end of a run).
std::string final_configuration_path(const std::string& run_dir);

/// Quotes a word for a POSIX shell (single quotes where needed).
std::string shell_quote(const std::string& word);

}  // namespace jamflow::campaign
