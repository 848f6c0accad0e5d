// campaign_command: validation, emit / dry run / local run, then collect, fit and plots.
#include "jamflow/campaign/campaign.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <set>
#include <sstream>

#include "jamflow/io/atomic_file.hpp"
#include "jamflow/model/commands.hpp"

extern char** environ;

namespace jamflow::campaign {
namespace fs = std::filesystem;

namespace {

std::string join(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : " ") + shell_quote(w);
  return s;
}

std::string mode_name(StartMode m) {
  return m == StartMode::skip ? "finished" : m == StartMode::restart ? "restart" : "run";
}

void print_plan(const CampaignSpec& spec, const std::vector<Point>& points, const RunnerOptions& ro,
                std::ostream& out) {
  out << "campaign " << spec.name << ": " << points.size() << " points, out " << spec.out_dir << '\n';
  for (std::size_t i = 0; i < points.size(); ++i) {
    const StartMode mode = start_mode(run_dir(spec, points[i]));
    out << points[i].folder << "  [" << mode_name(mode) << "]";
    if (points[i].previous) {
      out << "  after " << points[points[i].previous.value()].folder;
      if (spec.continue_from == ContinueFrom::last_flowing) out << " (from the last flowing point below)";
    }
    if (mode != StartMode::skip) out << "  " << join(point_command(spec, points, i, mode, ro, points[i].previous));
    out << '\n';
  }
}

/// Runs a post-processing program, output appended to log; true on exit status 0.
bool run_tool(std::vector<std::string> argv, const std::string& log) {
  std::vector<std::string> env;
  for (char** e = environ; e && *e; ++e) env.emplace_back(*e);
  env.emplace_back("MPLBACKEND=Agg");  // plots are written to files, no display
  std::vector<char*> cargv, cenv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  for (auto& e : env) cenv.push_back(e.data());
  cenv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid;
  const int rc = posix_spawnp(&pid, cargv[0], &actions, nullptr, cargv.data(), cenv.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return false;
  int ws = 0;
  while (::waitpid(pid, &ws, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(ws) && WEXITSTATUS(ws) == 0;
}

std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// The figures of docs/model.md section 6 that a campaign table supports.
bool make_plots(const CampaignOptions& o, const std::vector<config::Scene>& scenes, const std::string& out_dir,
                bool have_fit, std::ostream& out) {
  const std::string python = o.python.empty() ? JAMFLOW_PYTHON_DEFAULT : o.python;
  const fs::path tools = o.tools_dir.empty() ? data_dir("tools") : o.tools_dir;
  if (tools.empty()) {
    out << "campaign: plots: jamflow's tools/ folder not found next to the executable"
           " (" JAMFLOW_DATA_RELDIR "/tools); set JAMFLOW_DATA_DIR\n";
    return false;
  }
  const fs::path plots = fs::path(out_dir) / "plots";
  io::ensure_directory(plots.string());
  const std::string table = (fs::path(out_dir) / "table.csv").string();
  const std::string fit = (fs::path(out_dir) / "fit" / "fit.json").string();
  const std::string log = (plots / "plots.log").string();
  std::set<double> phis, attractions;
  for (const auto& s : scenes) {
    phis.insert(s.particles.volume_fraction);
    attractions.insert(s.declared.at("attraction.contact_force"));
  }
  std::vector<std::vector<std::string>> jobs;
  auto tool = [&](const char* script) { return (tools / script).string(); };
  std::vector<std::string> flow = {python,    tool("plot_flow_curves.py"),
                                   "--table", table,
                                   "--x",     "stress",
                                   "--out",   (plots / "flow_curves_stress.png").string()};
  if (have_fit) flow.insert(flow.end(), {"--predictions", (fs::path(out_dir) / "fit" / "predictions.csv").string()});
  jobs.push_back(flow);
  jobs.push_back(
      {python, tool("plot_viscosity_rate.py"), "--table", table, "--out", (plots / "viscosity_rate.png").string()});
  jobs.push_back({python, tool("plot_n2_rate.py"), "--table", table, "--out", (plots / "n2_rate.png").string()});
  if (have_fit) {
    for (double fa : attractions) {
      if (fa > 0)
        jobs.push_back({python, tool("plot_hb_parameters.py"), "--fit", fit, "--FA", g(fa), "--out",
                        (plots / ("hb_parameters_FA" + g(fa) + ".png")).string()});
      for (double phi : phis)
        jobs.push_back({python, tool("plot_contributions.py"), "--table", table, "--fit", fit, "--phi", g(phi), "--FA",
                        g(fa), "--out", (plots / ("contributions_phi" + g(phi) + "_FA" + g(fa) + ".png")).string()});
    }
  }
  bool ok = true;
  for (const auto& j : jobs) {
    if (!run_tool(j, log)) {
      out << "campaign: plot failed: " << join(j) << " (see " << log << ")\n";
      ok = false;
    }
  }
  return ok;
}

/// collect (finished points) -> <out>/table.csv; then fit and plots when asked.
int post_process(const CampaignOptions& o, const CampaignSpec& spec, const std::vector<Point>& points,
                 const std::vector<config::Scene>& scenes, bool all_finished, std::ostream& out, std::ostream& err) {
  std::vector<std::string> dirs;
  for (const auto& p : points)
    if (start_mode(run_dir(spec, p)) == StartMode::skip) dirs.push_back(run_dir(spec, p));
  if (dirs.empty()) return 0;
  std::ostringstream table;
  if (model::collect_command(dirs, table) != 0) {
    err << "campaign: collect failed for " << spec.out_dir << '\n';
    return 3;
  }
  const std::string table_path = (fs::path(spec.out_dir) / "table.csv").string();
  io::write_file_atomically(table_path, table.str());
  out << "campaign " << spec.name << ": table " << table_path << " (" << dirs.size() << " points)\n";
  bool have_fit = false;
  if (o.fit && all_finished) {
    const std::string fit_dir = (fs::path(spec.out_dir) / "fit").string();
    if (model::fit_command(table_path, fit_dir, model::FitOptions{}) != 0) {
      err << "campaign: fit of " << table_path << " failed\n";
      return 3;
    }
    have_fit = true;
    out << "campaign " << spec.name << ": fit " << fit_dir << '\n';
  } else if (o.fit) {
    out << "campaign " << spec.name << ": fit skipped: not every point finished\n";
  }
  if (o.plots && !make_plots(o, scenes, spec.out_dir, have_fit, err)) return 3;
  return 0;
}

}  // namespace

std::string data_dir(const std::string& sub) {
  std::error_code ec;
  if (const char* env = std::getenv("JAMFLOW_DATA_DIR"); env && *env) {
    const fs::path dir = fs::path(env) / sub;
    return fs::is_directory(dir, ec) ? dir.string() : std::string();
  }
  const fs::path exe = fs::canonical("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path dir = (exe.parent_path() / JAMFLOW_DATA_RELDIR / sub).lexically_normal();
  return fs::is_directory(dir, ec) ? dir.string() : std::string();
}

int campaign_command(const CampaignOptions& o) {
  std::ostream& out = o.out ? *o.out : std::cout;
  std::ostream& err = o.err ? *o.err : std::cerr;
  try {
    const CampaignSpec spec = load_campaign(o.campaign_file);
    const std::vector<Point> points = expand_points(spec);
    const std::vector<config::Scene> scenes = validate_points(spec, points);
    RunnerOptions ro;
    ro.jamflow_executable = o.jamflow_executable;
    ro.jobs = o.jobs;
    ro.ranks_per_job = o.ranks_per_job;
    ro.mpirun = o.mpirun;
    ro.petsc_options = o.petsc_options;
    ro.progress_interval_s = o.progress_interval_s;
    ro.progress = &out;
    if (o.jobs < 1) throw CampaignError("campaign: --jobs " + std::to_string(o.jobs) + ": too small; allowed: >= 1");
    if (o.ranks_per_job < 1)
      throw CampaignError("campaign: --ranks-per-job " + std::to_string(o.ranks_per_job) +
                          ": too small; allowed: >= 1");

    if (!o.emit.empty()) {
      const EmitKind kind = parse_emit_kind(o.emit);
      if (o.emit_out.empty()) throw CampaignError("campaign: --out: missing; allowed: a folder for the job files");
      const std::string templates = o.templates_dir.empty() ? data_dir("job-templates") : o.templates_dir;
      if (templates.empty() && spec.cluster.templates_dir.empty())
        throw CampaignError(
            "campaign: --emit: jamflow's job-templates/ folder not found next to the executable"
            " (" JAMFLOW_DATA_RELDIR "/job-templates); set JAMFLOW_DATA_DIR or [cluster] templates");
      const std::string script = emit_job(spec, points, scenes, kind, o.emit_out, o.jamflow_executable, o.ranks_per_job,
                                          templates);
      out << "campaign " << spec.name << ": " << points.size() << " points in " << task_count(points)
          << " tasks; wrote " << script << " and " << (fs::path(o.emit_out) / "points.txt").string() << '\n';
      return 0;
    }
    if (o.dry_run) {
      print_plan(spec, points, ro, out);
      return 0;
    }
    const RunReport report = run_points(spec, points, scenes, ro);
    const bool all = report.finished == points.size();
    const int post = post_process(o, spec, points, scenes, all, out, err);
    if (report.failed || report.blocked || post) return 3;
    if (report.stopped) return 4;
    return 0;
  } catch (const CampaignError& e) {
    err << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    err << "campaign: " << e.what() << '\n';
    return 3;
  }
}

}  // namespace jamflow::campaign
