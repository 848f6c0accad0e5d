// Job-script rendering (docs/campaigns.md, "Job templates").
#include "jamflow/campaign/templates.hpp"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "jamflow/io/atomic_file.hpp"

namespace jamflow::campaign {
namespace fs = std::filesystem;

namespace {

std::string read_template(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CampaignError("campaign: cannot read template '" + path + "'; allowed: a file of job-templates/");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string kind_name(EmitKind kind) {
  switch (kind) {
    case EmitKind::slurm: return "slurm";
    case EmitKind::pbs: return "pbs";
    default: return "mpirun";
  }
}

std::string default_launcher(EmitKind kind, int ranks) {
  switch (kind) {
    case EmitKind::slurm: return "srun";  // srun takes the rank count from --ntasks
    case EmitKind::pbs: return "mpiexec -n " + std::to_string(ranks);
    default: return "mpirun --oversubscribe -np " + std::to_string(ranks);
  }
}

std::string directive(EmitKind kind, const std::string& slurm_flag, const std::string& pbs_flag,
                      const std::string& value) {
  if (value.empty() || kind == EmitKind::mpirun) return "";
  return kind == EmitKind::slurm ? "#SBATCH --" + slurm_flag + "=" + value : "#PBS " + pbs_flag + " " + value;
}

}  // namespace

EmitKind parse_emit_kind(const std::string& text) {
  if (text == "slurm") return EmitKind::slurm;
  if (text == "pbs") return EmitKind::pbs;
  if (text == "mpirun") return EmitKind::mpirun;
  throw CampaignError("campaign: --emit '" + text + "': unknown kind; allowed: slurm, pbs, mpirun");
}

std::string template_file_name(EmitKind kind) {
  switch (kind) {
    case EmitKind::slurm: return "slurm.sbatch.in";
    case EmitKind::pbs: return "pbs.pbs.in";
    default: return "mpirun.sh.in";
  }
}

std::string script_file_name(EmitKind kind, const std::string& campaign_name) {
  switch (kind) {
    case EmitKind::slurm: return campaign_name + ".sbatch";
    case EmitKind::pbs: return campaign_name + ".pbs";
    default: return "run_all.sh";
  }
}

std::size_t task_count(const std::vector<Point>& points) {
  std::set<std::size_t> chains;
  for (const auto& p : points) chains.insert(p.chain);
  return chains.size();
}

std::string points_file_text(const CampaignSpec& spec, const std::vector<Point>& points) {
  std::ostringstream s;
  s << "# jamflow campaign " << spec.name << ": " << points.size() << " points\n"
    << "# task folder previous [--set key=value]...\n";
  for (const auto& p : points) {
    s << p.chain << ' ' << p.folder << ' ' << (p.previous ? points.at(*p.previous).folder : "-");
    for (const auto& set : p.sets) s << " --set " << shell_quote(set);
    s << '\n';
  }
  return s.str();
}

std::string substitute(const std::string& text, const std::map<std::string, std::string>& variables) {
  std::string out = text;
  for (const auto& [name, value] : variables) {
    const std::string placeholder = "@" + name + "@";
    for (std::size_t at = out.find(placeholder); at != std::string::npos; at = out.find(placeholder, at + value.size()))
      out.replace(at, placeholder.size(), value);
  }
  std::smatch left;
  if (std::regex_search(out, left, std::regex("@[A-Z][A-Z_]*@")))
    throw CampaignError("campaign: template placeholder " + left.str() +
                        ": not defined; allowed: the variables of docs/campaigns.md");
  return out;
}

std::map<std::string, std::string> template_variables(const CampaignSpec& spec, const std::vector<Point>& points,
                                                      EmitKind kind, const std::string& out_dir,
                                                      const std::string& jamflow_executable, int ranks_per_job) {
  if (ranks_per_job < 1)
    throw CampaignError("campaign: --ranks-per-job " + std::to_string(ranks_per_job) + ": too small; allowed: >= 1");
  const ClusterSettings& c = spec.cluster;
  const std::string root = fs::absolute(out_dir).lexically_normal().string();
  const std::size_t tasks = task_count(points);
  std::string range = "0-" + std::to_string(tasks == 0 ? 0 : tasks - 1);
  if (kind == EmitKind::slurm && c.max_concurrent > 0) range += "%" + std::to_string(c.max_concurrent);
  std::string modules;
  for (const auto& m : c.modules) modules += "module load " + shell_quote(m) + "\n";
  const std::string partition = kind == EmitKind::pbs ? c.queue : c.partition;
  const int per_node = (ranks_per_job + c.nodes - 1) / c.nodes;
  std::map<std::string, std::string> v = {
      {"NAME", spec.name},
      {"KIND", kind_name(kind)},
      {"SCRIPT_NAME", script_file_name(kind, spec.name)},
      {"JAMFLOW", shell_quote(jamflow_executable)},
      {"POINTS_FILE", shell_quote((fs::path(root) / "points.txt").string())},
      {"RUN_ROOT", shell_quote(root)},
      {"NTASKS", std::to_string(ranks_per_job)},
      {"NODES", std::to_string(c.nodes)},
      {"TASKS_PER_NODE", std::to_string(per_node)},
      {"TIME", c.time},
      {"ARRAY_RANGE", range},
      {"NUM_TASKS", std::to_string(tasks)},
      {"NUM_POINTS", std::to_string(points.size())},
      {"PARTITION_LINE", directive(kind, "partition", "-q", partition)},
      {"ACCOUNT_LINE", directive(kind, "account", "-A", c.account)},
      {"MODULE_LINES", modules},
      {"LAUNCHER", c.launcher.empty() ? default_launcher(kind, ranks_per_job) : c.launcher},
      {"CONTINUE_FROM", to_string(spec.continue_from)},
  };
  return v;
}

std::string emit_job(const CampaignSpec& spec, const std::vector<Point>& points,
                     const std::vector<config::Scene>& scenes, EmitKind kind, const std::string& out_dir,
                     const std::string& jamflow_executable, int ranks_per_job, const std::string& templates_dir) {
  const std::string dir = spec.cluster.templates_dir.empty() ? templates_dir : spec.cluster.templates_dir;
  auto variables = template_variables(spec, points, kind, out_dir, jamflow_executable, ranks_per_job);
  // The shared run_point part is substituted first, so its own placeholders are filled too.
  std::string script = read_template((fs::path(dir) / template_file_name(kind)).string());
  const std::string shared = read_template((fs::path(dir) / "run_point.bash.in").string());
  const std::size_t at = script.find("@RUN_POINT@");
  if (at != std::string::npos) script.replace(at, std::string("@RUN_POINT@").size(), shared);
  script = substitute(script, variables);

  try {
    io::ensure_directory(out_dir);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::string folder = (fs::path(out_dir) / points[i].folder).string();
      io::ensure_directory(folder);
      io::write_file_atomically((fs::path(folder) / "scene.toml").string(), config::to_toml(scenes.at(i)));
    }
    io::write_file_atomically((fs::path(out_dir) / "points.txt").string(), points_file_text(spec, points));
    const std::string path = (fs::path(out_dir) / script_file_name(kind, spec.name)).string();
    io::write_file_atomically(path, script);
    ::chmod(path.c_str(), 0755);
    return path;
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const CampaignError*>(&e)) throw;
    throw CampaignError(std::string("campaign: --out: ") + e.what() + "; allowed: a writable folder");
  }
}

}  // namespace jamflow::campaign
