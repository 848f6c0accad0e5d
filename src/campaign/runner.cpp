// Local campaign runner: worker pool, resume rules, status file (docs/campaigns.md).
#include "jamflow/campaign/runner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "jamflow/io/atomic_file.hpp"

extern char** environ;

namespace jamflow::campaign {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

bool file_exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

std::string read_flow_state(const std::string& dir) {
  std::ifstream in(fs::path(dir) / "summary.json");
  try {
    const auto j = nlohmann::json::parse(in);
    return j.value("state", std::string());
  } catch (const std::exception&) {
    return "";
  }
}

std::string format_duration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

/// Variables that Open MPI / PMIx put into the environment of a process it launched (or of
/// a singleton: `jamflow` itself may have initialised MPI). A child mpirun that inherits
/// them believes it is part of our job and fails, so they are not passed on.
bool is_launch_variable(const std::string& entry) {
  static const char* const prefixes[] = {"PMIX_",
                                         "OMPI_COMM_WORLD_",
                                         "OMPI_MCA_ess",
                                         "OMPI_MCA_orte_",
                                         "OMPI_MCA_pmix",
                                         "OMPI_APP_CTX_",
                                         "OMPI_COMMAND=",
                                         "OMPI_ARGV=",
                                         "OMPI_FIRST_RANKS=",
                                         "OMPI_UNIVERSE_SIZE=",
                                         "OMPI_NUM_APP_CTX=",
                                         "OMPI_FILE_LOCATION=",
                                         "OMPI_MCA_initial_wdir=",
                                         "OMPI_MCA_shmem_RUNTIME_QUERY_hint="};
  for (const char* p : prefixes)
    if (entry.rfind(p, 0) == 0) return true;
  return false;
}

/// The child's environment: ours without the launch variables, with
/// OMPI_MCA_mpi_yield_when_idle=1 so that oversubscribed ranks yield the core while they
/// wait (Open MPI's documented knob).
std::vector<std::string> child_environment() {
  std::vector<std::string> env;
  for (char** e = environ; e && *e; ++e) {
    const std::string entry(*e);
    if (entry.rfind("OMPI_MCA_mpi_yield_when_idle=", 0) == 0 || is_launch_variable(entry)) continue;
    env.push_back(entry);
  }
  env.emplace_back("OMPI_MCA_mpi_yield_when_idle=1");
  return env;
}

std::vector<char*> c_strings(std::vector<std::string>& v) {
  std::vector<char*> out;
  for (auto& s : v) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

/// Starts argv with stdin from /dev/null and stdout+stderr appended to log_path.
pid_t spawn(std::vector<std::string> argv, const std::string& log_path) {
  std::vector<std::string> env = child_environment();
  auto cargv = c_strings(argv);
  auto cenv = c_strings(env);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, cargv[0], &actions, nullptr, cargv.data(), cenv.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -rc;
  return pid;
}

int exit_code_of(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return 255;
}

std::string last_line_of(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

/// One runner per campaign folder (docs/campaigns.md, "Running"): two runners would start
/// the same pending point twice and write over each other's run folders. The lock is an
/// flock(2) on <out>/campaign.lock, held while the runner lives; the kernel releases it when
/// the process ends in any way (kill -9 included), so a stale lock cannot outlive its runner.
class CampaignLock {
 public:
  explicit CampaignLock(const std::string& out_dir) : path_((fs::path(out_dir) / "campaign.lock").string()) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw CampaignError("campaign: cannot open '" + path_ + "': " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const std::string holder = last_line_of(path_);
      ::close(fd_);
      throw CampaignError("campaign: '" + out_dir + "' is being run by another runner (" +
                          (holder.empty() ? std::string("see ") + path_ : holder) + "); wait for it to end or stop it");
    }
    const std::string me = "pid " + std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd_, 0) == 0 && ::write(fd_, me.data(), me.size()) < 0) {
      // The pid is only a hint for the message above; the lock itself holds without it.
    }
  }
  ~CampaignLock() { ::close(fd_); }  // closing releases the lock; the file stays (harmless)
  CampaignLock(const CampaignLock&) = delete;
  CampaignLock& operator=(const CampaignLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

struct Running {
  std::size_t point;
  pid_t pid;
  Clock::time_point started;
};

class Pool {
 public:
  Pool(const CampaignSpec& spec, const std::vector<Point>& points, const std::vector<config::Scene>& scenes,
       const RunnerOptions& opts)
      : spec_(spec), points_(points), scenes_(scenes), opts_(opts), out_(opts.progress ? *opts.progress : std::cout),
        status_(points.size()) {}

  RunReport run() {
    io::ensure_directory(spec_.out_dir);
    const CampaignLock lock(spec_.out_dir);
    load_previous_status();
    for (std::size_t i = 0; i < points_.size(); ++i) {
      const std::string dir = run_dir(spec_, points_[i]);
      if (start_mode(dir) == StartMode::skip) {
        status_[i].state = PointState::finished;
        status_[i].flow_state = read_flow_state(dir);
        ++already_finished_;
      }
    }
    start_ = last_progress_ = Clock::now();
    write_status();
    progress_line();
    while (true) {
      block_dependents();
      launch_ready();
      if (running_.empty()) break;
      if (!reap()) std::this_thread::sleep_for(std::chrono::duration<double>(opts_.poll_interval_s));
      if (Clock::now() - last_progress_ > std::chrono::duration<double>(opts_.progress_interval_s)) progress_line();
    }
    block_dependents();
    write_status();
    progress_line();
    RunReport report;
    report.points = status_;
    for (const auto& s : status_) {
      report.finished += s.state == PointState::finished;
      report.failed += s.state == PointState::failed;
      report.stopped += s.state == PointState::stopped;
      report.blocked += s.state == PointState::blocked;
    }
    return report;
  }

 private:
  /// Wall times and exit codes of points finished in an earlier invocation.
  void load_previous_status() {
    std::ifstream in(fs::path(spec_.out_dir) / "campaign_status.json");
    if (!in) return;
    try {
      const auto j = nlohmann::json::parse(in);
      std::map<std::string, nlohmann::json> by_folder;
      for (const auto& p : j.at("points")) by_folder[p.at("folder").get<std::string>()] = p;
      for (std::size_t i = 0; i < points_.size(); ++i) {
        auto it = by_folder.find(points_[i].folder);
        if (it == by_folder.end()) continue;
        status_[i].wall_seconds = it->second.value("wall_seconds", 0.0);
        if (it->second.contains("exit_code") && it->second["exit_code"].is_number_integer())
          status_[i].exit_code = it->second["exit_code"].get<int>();
      }
    } catch (const std::exception&) {
      // An unreadable status file only loses the old wall times; the folders decide.
    }
  }

  /// A continued point cannot start once its source did not finish.
  void block_dependents() {
    for (std::size_t i = 0; i < points_.size(); ++i) {
      if (status_[i].state != PointState::pending || !points_[i].previous) continue;
      const PointState prev = status_[*points_[i].previous].state;
      if (prev == PointState::failed || prev == PointState::stopped || prev == PointState::blocked) {
        status_[i].state = PointState::blocked;
        status_[i].message = "continuation source " + points_[*points_[i].previous].folder + " did not finish";
        write_status();
      }
    }
  }

  bool ready(std::size_t i) const {
    if (status_[i].state != PointState::pending) return false;
    return !points_[i].previous || status_[*points_[i].previous].state == PointState::finished;
  }

  void launch_ready() {
    for (std::size_t i = 0; i < points_.size() && static_cast<int>(running_.size()) < opts_.jobs; ++i)
      if (ready(i)) launch(i);
  }

  void launch(std::size_t i) {
    const std::string dir = run_dir(spec_, points_[i]);
    PointStatus& s = status_[i];
    io::ensure_directory(dir);
    StartMode mode = start_mode(dir);
    std::vector<std::string> flow_states;
    for (const auto& st : status_) flow_states.push_back(st.flow_state);
    const std::optional<std::size_t> source = continuation_source(spec_, points_, i, flow_states);
    s.continued_from = source ? points_[*source].folder : "";
    if (mode == StartMode::fresh) {
      io::write_file_atomically((fs::path(dir) / "scene.toml").string(), config::to_toml(scenes_[i]));
      if (source && !file_exists(final_configuration_path(run_dir(spec_, points_[*source])))) {
        finish_with(i, PointState::failed, "continuation source has no final_configuration.dat");
        return;
      }
    }
    const auto argv = point_command(spec_, points_, i, mode, opts_, source);
    const pid_t pid = spawn(argv, (fs::path(dir) / "run.log").string());
    ++s.attempts;
    if (pid < 0) {
      finish_with(i, PointState::failed, "cannot start " + argv[0] + ": " + std::strerror(-pid));
      return;
    }
    s.state = PointState::running;
    running_.push_back({i, pid, Clock::now()});
    write_status();
  }

  void finish_with(std::size_t i, PointState state, const std::string& message) {
    status_[i].state = state;
    status_[i].message = message;
    out_ << "campaign " << spec_.name << ": " << points_[i].folder << ": " << message << '\n';
    write_status();
  }

  /// Collects finished children; true if any finished.
  bool reap() {
    bool any = false;
    for (std::size_t k = 0; k < running_.size();) {
      int ws = 0;
      const pid_t r = ::waitpid(running_[k].pid, &ws, WNOHANG);
      if (r == 0 || (r < 0 && errno == EINTR)) {
        ++k;
        continue;
      }
      const Running done = running_[k];
      running_.erase(running_.begin() + static_cast<long>(k));
      any = true;
      const double wall = std::chrono::duration<double>(Clock::now() - done.started).count();
      settle(done.point, r < 0 ? 255 : exit_code_of(ws), wall);
    }
    return any;
  }

  void settle(std::size_t i, int code, double wall) {
    PointStatus& s = status_[i];
    const std::string dir = run_dir(spec_, points_[i]);
    s.exit_code = code;
    s.wall_seconds += wall;
    const std::string log = (fs::path(dir) / "run.log").string();
    if (code == kExitFinished && start_mode(dir) == StartMode::skip) {
      s.state = PointState::finished;
      s.flow_state = read_flow_state(dir);
      s.message.clear();
      ++finished_now_;
      write_status();
    } else if (code == kExitFinished) {
      finish_with(i, PointState::failed, "exit 0 but no summary.json");
    } else if (code == kExitWallLimit && s.attempts <= opts_.max_restarts && start_mode(dir) == StartMode::restart) {
      s.state = PointState::pending;  // restarted from its checkpoint by the next launch
      s.message = "stopped by its wall-clock limit; restarting";
      write_status();
    } else if (code == kExitWallLimit) {
      finish_with(i, PointState::stopped, "stopped by its wall-clock limit (exit 4); rerun the campaign to continue");
    } else {
      const std::string why = code == kExitBadInput    ? "bad input"
                              : code == kExitRunFailed ? "run failed"
                              : code > 128             ? "killed by signal " + std::to_string(code - 128)
                                                       : "error";
      const std::string last = last_line_of(log);
      finish_with(i, PointState::failed,
                  why + " (exit " + std::to_string(code) + ")" + (last.empty() ? "" : ": " + last) + " [" + log + "]");
    }
    progress_line();
  }

  void progress_line() {
    last_progress_ = Clock::now();
    std::size_t finished = 0, failed = 0, other = 0;
    for (const auto& s : status_) {
      finished += s.state == PointState::finished;
      failed += s.state == PointState::failed;
      other += s.state == PointState::stopped || s.state == PointState::blocked;
    }
    const double elapsed = std::chrono::duration<double>(last_progress_ - start_).count();
    const std::size_t left = points_.size() - finished - failed - other;
    std::string eta = "--";
    if (finished_now_ > 0)
      eta = format_duration(elapsed / static_cast<double>(finished_now_) * static_cast<double>(left));
    if (left == 0) eta = "0:00:00";
    out_ << "campaign " << spec_.name << ": " << finished << "/" << points_.size() << " done, " << running_.size()
         << " running, " << failed << " failed";
    if (other) out_ << ", " << other << " stopped/blocked";
    out_ << ", elapsed " << format_duration(elapsed) << ", ETA " << eta << std::endl;
  }

  void write_status() const {
    nlohmann::json j;
    j["campaign"] = spec_.name;
    j["campaign_file"] = spec_.campaign_file;
    j["total"] = points_.size();
    nlohmann::json list = nlohmann::json::array();
    std::map<std::string, int> counts;
    for (std::size_t i = 0; i < points_.size(); ++i) {
      const PointStatus& s = status_[i];
      ++counts[to_string(s.state)];
      nlohmann::json p;
      p["folder"] = points_[i].folder;
      p["state"] = to_string(s.state);
      p["exit_code"] = s.exit_code ? nlohmann::json(*s.exit_code) : nlohmann::json(nullptr);
      p["wall_seconds"] = s.wall_seconds;
      p["attempts"] = s.attempts;
      p["flow_state"] = s.flow_state;
      if (!s.continued_from.empty()) p["continued_from"] = s.continued_from;
      if (!s.message.empty()) p["message"] = s.message;
      list.push_back(p);
    }
    j["counts"] = counts;
    j["points"] = list;
    io::write_file_atomically((fs::path(spec_.out_dir) / "campaign_status.json").string(), j.dump(2) + "\n");
  }

  const CampaignSpec& spec_;
  const std::vector<Point>& points_;
  const std::vector<config::Scene>& scenes_;
  const RunnerOptions& opts_;
  std::ostream& out_;
  std::vector<PointStatus> status_;
  std::vector<Running> running_;
  std::size_t already_finished_ = 0, finished_now_ = 0;
  Clock::time_point start_, last_progress_;
};

}  // namespace

StartMode start_mode(const std::string& dir) {
  if (file_exists(fs::path(dir) / "summary.json")) return StartMode::skip;
  if (file_exists(fs::path(dir) / "checkpoint.h5")) return StartMode::restart;
  return StartMode::fresh;
}

std::string to_string(PointState s) {
  switch (s) {
    case PointState::pending: return "pending";
    case PointState::running: return "running";
    case PointState::finished: return "finished";
    case PointState::failed: return "failed";
    case PointState::stopped: return "stopped";
    default: return "blocked";
  }
}

std::string run_dir(const CampaignSpec& spec, const Point& point) {
  return (fs::path(spec.out_dir) / point.folder).string();
}

std::vector<std::string> point_command(const CampaignSpec& spec, const std::vector<Point>& points, std::size_t index,
                                       StartMode mode, const RunnerOptions& opts, std::optional<std::size_t> source) {
  std::vector<std::string> argv;
  if (!opts.mpirun.empty()) {
    argv.push_back(opts.mpirun);
    if (::geteuid() == 0) argv.push_back("--allow-run-as-root");
    argv.insert(argv.end(), {"--oversubscribe", "-np", std::to_string(opts.ranks_per_job)});
  }
  const Point& point = points.at(index);
  const std::string dir = run_dir(spec, point);
  argv.push_back(opts.jamflow_executable);
  argv.push_back("run");
  if (mode == StartMode::restart) {
    argv.insert(argv.end(), {"--restart", dir, "--quiet"});
    return argv;
  }
  argv.push_back((fs::path(dir) / "scene.toml").string());
  for (const auto& set : point.sets) argv.insert(argv.end(), {"--set", set});
  if (source) argv.insert(argv.end(), {"--continue-from", run_dir(spec, points.at(*source))});
  argv.insert(argv.end(), {"--out", dir, "--quiet"});
  if (!opts.petsc_options.empty()) {
    argv.push_back("--");
    argv.insert(argv.end(), opts.petsc_options.begin(), opts.petsc_options.end());
  }
  return argv;
}

RunReport run_points(const CampaignSpec& spec, const std::vector<Point>& points,
                     const std::vector<config::Scene>& scenes, const RunnerOptions& opts) {
  if (opts.jobs < 1)
    throw CampaignError("campaign: --jobs " + std::to_string(opts.jobs) + ": too small; allowed: >= 1");
  if (opts.ranks_per_job < 1)
    throw CampaignError("campaign: --ranks-per-job " + std::to_string(opts.ranks_per_job) +
                        ": too small; allowed: >= 1");
  if (opts.jamflow_executable.empty())
    throw CampaignError("campaign: jamflow executable: empty path; allowed: the path of jamflow");
  if (scenes.size() != points.size()) throw CampaignError("campaign: internal: one validated scene per point expected");
  Pool pool(spec, points, scenes, opts);
  return pool.run();
}

}  // namespace jamflow::campaign
