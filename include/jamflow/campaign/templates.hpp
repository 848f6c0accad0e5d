#pragma once
// Cluster job scripts from the templates in job-templates/ (docs/campaigns.md, "Job
// templates"): a points file with one line per point and a script whose array tasks run
// one point each (or one continuation chain each).
#include <map>
#include <string>
#include <vector>

#include "jamflow/campaign/spec.hpp"

namespace jamflow::campaign {

enum class EmitKind { slurm, pbs, mpirun };

/// "slurm" | "pbs" | "mpirun" -> EmitKind; throws CampaignError naming the argument.
EmitKind parse_emit_kind(const std::string& text);

/// Template file name ("slurm.sbatch.in") and the written script name ("<name>.sbatch").
std::string template_file_name(EmitKind kind);
std::string script_file_name(EmitKind kind, const std::string& campaign_name);

/// Number of array tasks: one per point, or one per continuation chain.
std::size_t task_count(const std::vector<Point>& points);

/// The points file: a '#' header, then per point
///   "<task> <folder> <previous folder or -> --set 'key=value' ..."
/// (shell words; the scripts read it with `read` and `eval`).
std::string points_file_text(const CampaignSpec& spec, const std::vector<Point>& points);

/// Replaces every @NAME@ of `variables` in `text`; throws CampaignError if a placeholder
/// @UPPER_CASE@ is left that `variables` does not define.
std::string substitute(const std::string& text, const std::map<std::string, std::string>& variables);

/// The placeholder values for one campaign (every name is documented in docs/campaigns.md).
std::map<std::string, std::string> template_variables(const CampaignSpec& spec, const std::vector<Point>& points,
                                                      EmitKind kind, const std::string& out_dir,
                                                      const std::string& jamflow_executable, int ranks_per_job);

/// Writes out_dir/points.txt, out_dir/<script> (mode 0755) and out_dir/<folder>/scene.toml
/// for every point (its resolved scene). Returns the script path. Throws CampaignError.
std::string emit_job(const CampaignSpec& spec, const std::vector<Point>& points,
                     const std::vector<config::Scene>& scenes, EmitKind kind, const std::string& out_dir,
                     const std::string& jamflow_executable, int ranks_per_job, const std::string& templates_dir);

}  // namespace jamflow::campaign
