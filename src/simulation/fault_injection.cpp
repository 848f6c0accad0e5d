#include "fault_injection.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdlib>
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

std::optional<FaultInjector> FaultInjector::from_environment(int rank) {
  const char* spec = std::getenv("JAMFLOW_INJECT_FAULT");
  if (spec == nullptr || *spec == '\0') return std::nullopt;
  return parse(spec, rank);
}

FaultInjector FaultInjector::parse(const std::string& spec, int rank) {
  const auto f = split(spec, ':');
  const std::string usage = "JAMFLOW_INJECT_FAULT='" + spec +
                            "': expected STAGE:RANK:STEP[:ACTION] (STAGE pairs, assembly, solve, output or "
                            "checkpoint; STEP a step or #N; ACTION throw, early or kill@K)";
  if (f.size() < 3 || f.size() > 4) throw std::invalid_argument(usage);
  FaultInjector fi;
  fi.spec_ = spec;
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
  } else if (action.rfind("kill@", 0) == 0) {
    fi.action_ = Action::kill;
    fi.kill_at_ = static_cast<int>(to_integer(action.substr(5), where));
    if (fi.stage_ != parallel::Stage::output && fi.stage_ != parallel::Stage::checkpoint)
      throw std::invalid_argument(usage + ": kill@K only in the output or checkpoint stage");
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
  if (!mine_ || fired_ || s != stage_ || !due_ || action_ != Action::kill) return {};
  fired_ = true;
  auto calls = std::make_shared<int>(0);
  const int k = kill_at_;
  return [calls, k] {
    if (++*calls == k) ::kill(::getpid(), SIGKILL);
  };
}

}  // namespace jamflow::simulation
