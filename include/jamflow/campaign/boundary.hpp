#pragma once
// `jamflow boundary SCENE.toml ...` (docs/boundary.md): locates the yield stress and the
// shear-jamming stress of a scene by bracketing and bisection in log stress
// (boundary_search.hpp), each probe one `jamflow run` launched by the campaign runner
// (runner.hpp) into OUT/probes/<stress>_seed<k>/, resumable, the answer in OUT/boundary.json.
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

namespace jamflow::campaign {

struct BoundaryOptions {
  std::string scene_file;     ///< the base scene
  std::string out_dir;        ///< --out DIR (required)
  std::string find = "both";  ///< --find yield|jam|both
  /// --from S_lo --to S_hi (required: NaN = not given; 0 < from < to)
  double from = std::numeric_limits<double>::quiet_NaN(), to = std::numeric_limits<double>::quiet_NaN();
  double ratio = 1.5;                      ///< --ratio R: stop when hi/lo <= R (> 1)
  int max_runs = 60;                       ///< --max-runs N: runs (stresses x seeds) at most
  std::vector<std::int64_t> seeds;         ///< --seeds k...; empty: the scene's particles.seed
  std::vector<std::string> sets;           ///< --set section.key=value, for every probe
  int jobs = 1;                            ///< --jobs J: concurrent probes
  int ranks_per_job = 1;                   ///< --ranks-per-job R
  bool continuation = true;                ///< false (--no-continuation): every probe from its scene
  bool quiet = false;                      ///< --quiet: nothing on stdout
  std::string jamflow_executable;          ///< the engine: /proc/self/exe, or --engine PATH (tests)
  std::string mpirun = "mpirun";           ///< "" = no launcher (tests)
  std::vector<std::string> petsc_options;  ///< after "--", passed to every fresh probe
  std::ostream* out = nullptr;             ///< probe and result lines; nullptr = std::cout
  std::ostream* err = nullptr;             ///< one-line errors; nullptr = std::cerr
};

/// Exit status: 0 the search ended (every boundary asked for has an interval, or is reported
/// out of range, or --max-runs stopped it: boundary.json says which); 2 bad scene or option
/// (one line on err, nothing run); 3 a probe failed (boundary.json keeps what was found).
int boundary_command(const BoundaryOptions& options);

}  // namespace jamflow::campaign
