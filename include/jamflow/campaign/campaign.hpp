#pragma once
// `jamflow campaign CAMPAIGN.toml ...` (docs/campaigns.md): validate every point, then either
// write cluster job scripts (--emit), list the plan (--dry-run), or run the points locally
// and post-process them (collect -> table.csv, and with --fit / --plots the fit and plots).
#include <iosfwd>
#include <string>
#include <vector>

#include "jamflow/campaign/runner.hpp"
#include "jamflow/campaign/spec.hpp"
#include "jamflow/campaign/templates.hpp"

namespace jamflow::campaign {

struct CampaignOptions {
  std::string campaign_file;
  int jobs = 1;                            ///< --jobs J
  int ranks_per_job = 1;                   ///< --ranks-per-job R
  bool fit = false;                        ///< --fit: jamflow fit of table.csv into <out>/fit
  bool plots = false;                      ///< --plots: the tools/plot_*.py figures into <out>/plots
  bool dry_run = false;                    ///< --dry-run: validate and print the plan only
  std::string emit;                        ///< --emit slurm|pbs|mpirun ("" = run locally)
  std::string emit_out;                    ///< --out DIR for --emit
  std::string jamflow_executable;          ///< the CLI fills it from /proc/self/exe
  std::vector<std::string> petsc_options;  ///< after "--", passed to every fresh run
  std::string mpirun = "mpirun";           ///< "" = no launcher (tests)
  std::string python;                      ///< "" = the build's JAMFLOW_PYTHON (/usr/bin/python3)
  std::string tools_dir;                   ///< "" = data_dir("tools")
  std::string templates_dir;               ///< "" = data_dir("job-templates")
  double progress_interval_s = 30.0;
  std::ostream* out = nullptr;  ///< progress and plan; nullptr = std::cout
  std::ostream* err = nullptr;  ///< one-line errors; nullptr = std::cerr
};

/// The folder `sub` (tools, job-templates) of jamflow's data: $JAMFLOW_DATA_DIR/sub when that
/// variable is set, else <folder of the running executable>/../share/jamflow/sub, the installed
/// layout (GNUInstallDirs bin/ and share/jamflow/; the build tree mirrors it for build/src/cli).
/// No source-tree path is compiled in. "" when the folder does not exist.
std::string data_dir(const std::string& sub);

/// Exit status: 0 every point finished (and post-processing worked); 2 bad campaign file,
/// point or option (nothing was run); 3 a point failed or was blocked, or collect / fit /
/// plots failed; 4 points stopped by their wall-clock limit remain (rerun to continue).
int campaign_command(const CampaignOptions& options);

}  // namespace jamflow::campaign
