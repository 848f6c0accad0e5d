#include "fault_injection.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace jamflow::simulation {

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, sep)) out.push_back(part);
  return out;
}

long long to_integer(const std::string& text, const std::string& spec) {
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || v < 0)
    throw std::invalid_argument(spec + ": '" + text + "' is not an integer >= 0");
  return v;
}

/// fill@K: write zeros to DIR/test_disk_filler until the filesystem is full (ENOSPC). Only on
/// a small filesystem (a test's tmpfs), never on a real disk.
void fill_filesystem(const std::string& dir, const std::string& spec) {
  constexpr unsigned long long kLargest = 64ull << 20;
  struct statvfs fs {};
  if (::statvfs(dir.c_str(), &fs) != 0)
    throw std::runtime_error(spec + ": cannot inspect the filesystem of '" + dir + "': " + std::strerror(errno));
  if (static_cast<unsigned long long>(fs.f_blocks) * fs.f_frsize > kLargest)
    throw std::runtime_error(spec + ": refusing to fill the filesystem of '" + dir +
                             "': larger than 64 MiB, not a test filesystem");
  const std::string path = dir + "/test_disk_filler";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0600);
  if (fd < 0) throw std::runtime_error(spec + ": cannot create '" + path + "': " + std::strerror(errno));
  std::vector<char> zeros(4096, 0);
  while (::write(fd, zeros.data(), zeros.size()) > 0) {
  }
  const int why = errno;
  ::close(fd);
  if (why != ENOSPC) throw std::runtime_error(spec + ": filling '" + path + "' ended with: " + std::strerror(why));
}

}  // namespace

void apply_test_file_size_limit() {
  const char* value = std::getenv("JAMFLOW_TEST_FILE_SIZE_LIMIT");
  if (value == nullptr || *value == '\0') return;
  const auto bytes = static_cast<rlim_t>(to_integer(value, std::string("JAMFLOW_TEST_FILE_SIZE_LIMIT=") + value));
  ::signal(SIGXFSZ, SIG_IGN);
  const rlimit limit{bytes, bytes};
  if (::setrlimit(RLIMIT_FSIZE, &limit) != 0)
    throw std::invalid_argument(std::string("JAMFLOW_TEST_FILE_SIZE_LIMIT=") + value + ": setrlimit failed");
}

std::optional<FaultInjector> FaultInjector::from_environment(int rank, const std::string& out_dir) {
  const char* spec = std::getenv("JAMFLOW_INJECT_FAULT");
  if (spec == nullptr || *spec == '\0') return std::nullopt;
  return parse(spec, rank, out_dir);
}

FaultInjector FaultInjector::parse(const std::string& spec, int rank, const std::string& out_dir) {
  const auto f = split(spec, ':');
  const std::string usage = "JAMFLOW_INJECT_FAULT='" + spec +
                            "': expected STAGE:RANK:STEP[:ACTION] (STAGE pairs, assembly, solve, output or "
                            "checkpoint; STEP a step or #N; ACTION throw, early, kill@K, fill@K or nan)";
  if (f.size() < 3 || f.size() > 4) throw std::invalid_argument(usage);
  FaultInjector fi;
  fi.spec_ = spec;
  fi.out_dir_ = out_dir;
  bool known = false;
  for (auto s : {parallel::Stage::pairs, parallel::Stage::assembly, parallel::Stage::solve, parallel::Stage::output,
                 parallel::Stage::checkpoint})
    if (f[0] == parallel::to_string(s)) {
      fi.stage_ = s;
      known = true;
    }
  if (!known) throw std::invalid_argument(usage);
  const std::string where = "JAMFLOW_INJECT_FAULT='" + spec + "'";
  fi.mine_ = to_integer(f[1], where) == rank;
  fi.by_occurrence_ = !f[2].empty() && f[2][0] == '#';
  fi.when_ = to_integer(fi.by_occurrence_ ? f[2].substr(1) : f[2], where);
  const std::string action = f.size() == 4 ? f[3] : "throw";
  if (action == "throw") {
    fi.action_ = Action::throw_late;
  } else if (action == "early") {
    fi.action_ = Action::throw_early;
  } else if (action.rfind("kill@", 0) == 0 || action.rfind("fill@", 0) == 0) {
    fi.action_ = action[0] == 'k' ? Action::kill : Action::fill;
    fi.kill_at_ = static_cast<int>(to_integer(action.substr(5), where));
    if (fi.stage_ != parallel::Stage::output && fi.stage_ != parallel::Stage::checkpoint)
      throw std::invalid_argument(usage + ": " + action.substr(0, 4) + "@K only in the output or checkpoint stage");
  } else if (action == "nan") {
    fi.action_ = Action::nan;
    if (fi.stage_ != parallel::Stage::assembly && fi.stage_ != parallel::Stage::solve)
      throw std::invalid_argument(usage + ": nan only in the assembly or solve stage");
  } else {
    throw std::invalid_argument(usage);
  }
  return fi;
}

void FaultInjector::at(parallel::Stage s, bool at_start) {
  if (!mine_ || fired_ || s != stage_) return;
  if (at_start) {
    ++occurrences_;
    due_ = by_occurrence_ ? occurrences_ == when_ : step_ >= when_;
  }
  if (!due_) return;
  const bool now = (action_ == Action::throw_early && at_start) || (action_ == Action::throw_late && !at_start);
  if (!now) return;
  fired_ = true;
  throw std::runtime_error("injected fault (JAMFLOW_INJECT_FAULT=" + spec_ + ")");
}

std::function<void()> FaultInjector::write_hook(parallel::Stage s) {
  if (!mine_ || fired_ || s != stage_ || !due_ || (action_ != Action::kill && action_ != Action::fill)) return {};
  fired_ = true;
  auto calls = std::make_shared<int>(0);
  const int k = kill_at_;
  if (action_ == Action::kill)
    return [calls, k] {
      if (++*calls == k) ::kill(::getpid(), SIGKILL);
    };
  return [calls, k, dir = out_dir_, spec = "JAMFLOW_INJECT_FAULT=" + spec_] {
    if (++*calls == k) fill_filesystem(dir, spec);
  };
}

bool FaultInjector::nan_due(parallel::Stage s) {
  if (!mine_ || fired_ || s != stage_ || !due_ || action_ != Action::nan) return false;
  fired_ = true;
  return true;
}

}  // namespace jamflow::simulation
