// The local runner against fake_jamflow.sh (a test double of the `jamflow run` contract):
// worker-pool limit, exit codes, restarts, resume after interruption, continuation order,
// status file and the collected table.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>

#include <cstdlib>
#include <map>

#include <nlohmann/json.hpp>

#include "campaign/campaign_test_support.hpp"
#include "jamflow/campaign/campaign.hpp"

using namespace jamflow::campaign;
using namespace jamflow::campaign::testing;
namespace fs = std::filesystem;

namespace {

struct LogLine {
  std::string event, folder, mode, args;
};

std::vector<LogLine> read_log(const fs::path& file) {
  std::vector<LogLine> out;
  std::istringstream in(read_text(file));
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream w(line);
    LogLine l;
    w >> l.event >> l.folder >> l.mode;
    std::getline(w, l.args);
    out.push_back(l);
  }
  return out;
}

/// Largest number of fake runs alive at the same time, from the start/end order of the log.
int max_concurrency(const std::vector<LogLine>& log) {
  int now = 0, most = 0;
  for (const auto& l : log) {
    now += l.event == "start" ? 1 : -1;
    most = std::max(most, now);
  }
  return most;
}

int count(const std::vector<LogLine>& log, const std::string& event, const std::string& folder,
          const std::string& mode = "") {
  int n = 0;
  for (const auto& l : log) n += l.event == event && l.folder == folder && (mode.empty() || l.mode == mode);
  return n;
}

/// Environment for the fake engine, set for the duration of one test.
class FakeEnv {
 public:
  explicit FakeEnv(const fs::path& log, const char* sleep = "0.2") {
    ::setenv("FAKE_JAMFLOW_LOG", log.c_str(), 1);
    ::setenv("FAKE_JAMFLOW_SLEEP", sleep, 1);
    ::unsetenv("FAKE_JAMFLOW_FAIL");
    ::unsetenv("FAKE_JAMFLOW_STOP");
    ::unsetenv("FAKE_JAMFLOW_JAM");
  }
  ~FakeEnv() {
    for (const char* v :
         {"FAKE_JAMFLOW_LOG", "FAKE_JAMFLOW_SLEEP", "FAKE_JAMFLOW_FAIL", "FAKE_JAMFLOW_STOP", "FAKE_JAMFLOW_JAM"})
      ::unsetenv(v);
  }
};

CampaignOptions options_for(const fs::path& campaign, int jobs, std::ostringstream& out) {
  CampaignOptions o;
  o.campaign_file = campaign.string();
  o.jobs = jobs;
  o.jamflow_executable = FAKE_JAMFLOW;
  o.mpirun = "";  // the fake is one process; the mpirun line is tested separately
  o.out = &out;
  o.err = &out;
  return o;
}

nlohmann::json status_of(const fs::path& runs) {
  return nlohmann::json::parse(read_text(runs / "campaign_status.json"));
}

std::map<std::string, nlohmann::json> by_folder(const nlohmann::json& status) {
  std::map<std::string, nlohmann::json> m;
  for (const auto& p : status["points"]) m[p["folder"].get<std::string>()] = p;
  return m;
}

const char* kGrid = R"(
[sweep]
"particles.volume_fraction" = [0.56, 0.58]
"shear.stress" = [0.1, 1, 10]
)";

}  // namespace

TEST(CampaignRunner, PoolOfJobsRunsEveryPointAndCollects) {
  const auto dir = scratch_dir("pool");
  const auto campaign = write_campaign(dir, "pool", kGrid);
  FakeEnv env(dir / "fake.log");
  std::ostringstream out;
  ASSERT_EQ(campaign_command(options_for(campaign, 2, out)), 0) << out.str();
  const auto log = read_log(dir / "fake.log");
  EXPECT_EQ(log.size(), 12u);
  EXPECT_EQ(max_concurrency(log), 2);  // six 0.2 s runs, two slots
  const auto status = status_of(dir / "runs");
  EXPECT_EQ(status["total"], 6);
  for (const auto& p : status["points"]) {
    EXPECT_EQ(p["state"], "finished");
    EXPECT_EQ(p["exit_code"], 0);
    EXPECT_EQ(p["flow_state"], "flowing");
    EXPECT_GE(p["wall_seconds"].get<double>(), 0.2);
    EXPECT_TRUE(fs::exists(dir / "runs" / p["folder"].get<std::string>() / "scene.toml"));
  }
  // table.csv: one row per point, with the point's own phi and stress.
  std::istringstream table(read_text(dir / "runs" / "table.csv"));
  std::string header, row;
  std::getline(table, header);
  EXPECT_EQ(header.rfind("phi,F_A,N,stress,", 0), 0u) << header;
  std::multiset<std::pair<double, double>> rows;
  while (std::getline(table, row)) {
    std::vector<std::string> cells;
    std::istringstream r(row);
    for (std::string cell; std::getline(r, cell, ',');) cells.push_back(cell);
    ASSERT_GE(cells.size(), 4u) << row;
    rows.insert({std::stod(cells[0]), std::stod(cells[3])});
  }
  const std::multiset<std::pair<double, double>> expected = {{0.56, 0.1}, {0.56, 1}, {0.56, 10},
                                                             {0.58, 0.1}, {0.58, 1}, {0.58, 10}};
  EXPECT_EQ(rows, expected);
  EXPECT_NE(out.str().find("6/6 done, 0 running, 0 failed"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("ETA"), std::string::npos);
}

TEST(CampaignRunner, FailuresStopsAndResume) {
  const auto dir = scratch_dir("resume");
  const auto campaign = write_campaign(dir, "resume", kGrid);
  FakeEnv env(dir / "fake.log", "0.05");
  ::setenv("FAKE_JAMFLOW_FAIL", "phi0.58_stress10", 1);
  ::setenv("FAKE_JAMFLOW_STOP", "phi0.56_stress10", 1);
  std::ostringstream out;
  auto o = options_for(campaign, 3, out);
  EXPECT_EQ(campaign_command(o), 3) << out.str();
  auto status = by_folder(status_of(dir / "runs"));
  EXPECT_EQ(status["phi0.58_stress10"]["state"], "failed");
  EXPECT_EQ(status["phi0.58_stress10"]["exit_code"], 3);
  EXPECT_NE(status["phi0.58_stress10"]["message"].get<std::string>().find("diverged"), std::string::npos);
  // Exit 4 with a checkpoint: restarted at once from the checkpoint, then finished.
  EXPECT_EQ(status["phi0.56_stress10"]["state"], "finished");
  EXPECT_EQ(status["phi0.56_stress10"]["attempts"], 2);
  auto log = read_log(dir / "fake.log");
  EXPECT_EQ(count(log, "start", "phi0.56_stress10", "fresh"), 1);
  EXPECT_EQ(count(log, "start", "phi0.56_stress10", "restart"), 1);
  EXPECT_EQ(read_text(dir / "runs" / "table.csv").find("phi0.58_stress10"), std::string::npos);

  // Second invocation: only the failed point runs again (it has neither file: fresh).
  ::unsetenv("FAKE_JAMFLOW_FAIL");
  EXPECT_EQ(campaign_command(o), 0) << out.str();
  log = read_log(dir / "fake.log");
  EXPECT_EQ(count(log, "start", "phi0.58_stress10", "fresh"), 2);
  for (const char* f : {"phi0.56_stress0.1", "phi0.56_stress1", "phi0.58_stress0.1", "phi0.58_stress1"})
    EXPECT_EQ(count(log, "start", f), 1) << f << " rerun";
  status = by_folder(status_of(dir / "runs"));
  EXPECT_EQ(status["phi0.56_stress0.1"]["exit_code"], 0);  // kept from the first invocation
  EXPECT_GT(status["phi0.56_stress0.1"]["wall_seconds"].get<double>(), 0.0);
}

TEST(CampaignRunner, StoppedPointsWithoutRestartsAreResumedNextTime) {
  const auto dir = scratch_dir("stopped");
  const auto campaign = write_campaign(dir, "stopped", "[sweep]\n\"shear.stress\" = [1, 2]\n");
  FakeEnv env(dir / "fake.log", "0.05");
  ::setenv("FAKE_JAMFLOW_STOP", "stress2", 1);
  // Interrupted campaign: stress2 was killed after its checkpoint; a stale status file.
  write_text(dir / "runs" / "stress2" / "checkpoint.h5", "x");
  write_text(dir / "runs" / "stress2" / "fake_sets", "shear.stress=2\n");
  write_text(dir / "runs" / "campaign_status.json", "{ not json");
  std::ostringstream out;
  EXPECT_EQ(campaign_command(options_for(campaign, 2, out)), 0) << out.str();
  const auto log = read_log(dir / "fake.log");
  EXPECT_EQ(count(log, "start", "stress2", "restart"), 1);
  EXPECT_EQ(count(log, "start", "stress2", "fresh"), 0);
  EXPECT_EQ(count(log, "start", "stress1", "fresh"), 1);
}

TEST(CampaignRunner, ContinuationRunsEachChainUpwardFromTheFinalConfiguration) {
  const auto dir = scratch_dir("continuation");
  const auto campaign = write_campaign(dir, "cont", R"(
[sweep]
"particles.volume_fraction" = [0.56, 0.58]
"shear.stress" = [10, 1, 0.1]
[options]
continuation = true
)");
  FakeEnv env(dir / "fake.log", "0.05");
  ::setenv("FAKE_JAMFLOW_FAIL", "phi0.58_stress1", 1);
  std::ostringstream out;
  EXPECT_EQ(campaign_command(options_for(campaign, 4, out)), 3) << out.str();
  const auto log = read_log(dir / "fake.log");
  EXPECT_LE(max_concurrency(log), 2);  // two chains, each one point at a time
  // Within a chain a point starts only after its lower-stress neighbour ended, from its file.
  std::map<std::string, std::size_t> start, end;
  for (std::size_t i = 0; i < log.size(); ++i) (log[i].event == "start" ? start : end)[log[i].folder] = i;
  EXPECT_LT(end.at("phi0.56_stress0.1"), start.at("phi0.56_stress1"));
  EXPECT_LT(end.at("phi0.56_stress1"), start.at("phi0.56_stress10"));
  const std::string previous = (dir / "runs" / "phi0.56_stress1").string();
  bool found = false;
  for (const auto& l : log)
    if (l.event == "start" && l.folder == "phi0.56_stress10")
      found = l.args.find("--continue-from " + previous) != std::string::npos;
  EXPECT_TRUE(found);
  // The failed point blocks the rest of its chain.
  auto status = by_folder(status_of(dir / "runs"));
  EXPECT_EQ(status["phi0.58_stress1"]["state"], "failed");
  EXPECT_EQ(status["phi0.58_stress10"]["state"], "blocked");
  EXPECT_EQ(start.count("phi0.58_stress10"), 0u);
}

// The continue-from source of each started point, from the fake engine's log ("" = own scene).
std::map<std::string, std::string> continued_from(const std::vector<LogLine>& log) {
  std::map<std::string, std::string> from;
  for (const auto& l : log) {
    if (l.event != "start") continue;
    const auto at = l.args.find("--continue-from ");
    from[l.folder] = at == std::string::npos ? "" : fs::path(l.args.substr(at + 16)).filename().string();
  }
  return from;
}

TEST(CampaignRunner, LastFlowingContinuationStepsOverAnArrestedPoint) {
  const auto dir = scratch_dir("last_flowing");
  const auto campaign = write_campaign(dir, "lastflow", R"(
[sweep]
"shear.stress" = [0.1, 1, 2, 5]
[options]
continuation = true
continue_from = "last_flowing"
)");
  FakeEnv env(dir / "fake.log", "0.05");
  ::setenv("FAKE_JAMFLOW_JAM", "stress1", 1);
  std::ostringstream out;
  EXPECT_EQ(campaign_command(options_for(campaign, 2, out)), 0) << out.str();
  const auto from = continued_from(read_log(dir / "fake.log"));
  EXPECT_EQ(from.at("stress0.1"), "");
  EXPECT_EQ(from.at("stress1"), "stress0.1");
  EXPECT_EQ(from.at("stress2"), "stress0.1");  // not the jammed stress1
  EXPECT_EQ(from.at("stress5"), "stress2");
  auto status = by_folder(status_of(dir / "runs"));
  EXPECT_EQ(status["stress1"]["flow_state"], "shear_jammed");
  EXPECT_EQ(status["stress2"]["continued_from"], "stress0.1");
}

TEST(CampaignRunner, DryRunPrintsThePlanAndRunsNothing) {
  const auto dir = scratch_dir("dry");
  const auto campaign = write_campaign(dir, "dry", kGrid);
  FakeEnv env(dir / "fake.log");
  std::ostringstream out;
  auto o = options_for(campaign, 2, out);
  o.dry_run = true;
  o.mpirun = "mpirun";
  o.ranks_per_job = 4;
  EXPECT_EQ(campaign_command(o), 0);
  EXPECT_FALSE(fs::exists(dir / "fake.log"));
  EXPECT_FALSE(fs::exists(dir / "runs"));
  EXPECT_NE(out.str().find("phi0.56_stress0.1  [run]  mpirun"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("--oversubscribe -np 4 " + std::string(FAKE_JAMFLOW) + " run"), std::string::npos);
}

TEST(CampaignRunner, BadInputIsExitTwoBeforeAnythingRuns) {
  const auto dir = scratch_dir("badinput");
  const auto campaign = write_campaign(dir, "bad", "[sweep]\n\"shear.stress\" = [1, 0]\n");
  FakeEnv env(dir / "fake.log");
  std::ostringstream out;
  EXPECT_EQ(campaign_command(options_for(campaign, 1, out)), 2);
  EXPECT_NE(out.str().find("stress0"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("shear.stress"), std::string::npos) << out.str();
  EXPECT_FALSE(fs::exists(dir / "fake.log"));
  auto o = options_for(campaign, 0, out);
  EXPECT_EQ(campaign_command(o), 2);
}

TEST(CampaignRunner, ASecondRunnerOfTheSameCampaignIsRefused) {
  // docs/campaigns.md, "Running": one runner per campaign folder. Another runner's lock is an
  // flock on runs/campaign.lock from another open file description, as this one is.
  const auto dir = scratch_dir("lock");
  const auto campaign = write_campaign(dir, "lock", "[sweep]\n\"shear.stress\" = [1, 2]\n");
  FakeEnv env(dir / "fake.log", "0");
  fs::create_directories(dir / "runs");
  const int other = ::open((dir / "runs" / "campaign.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(other, 0);
  ASSERT_EQ(::flock(other, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(::write(other, "pid 4242\n", 9), 9);
  std::ostringstream out;
  EXPECT_EQ(campaign_command(options_for(campaign, 1, out)), 2);
  EXPECT_NE(out.str().find("being run by another runner (pid 4242)"), std::string::npos) << out.str();
  const std::string said = out.str();
  EXPECT_EQ(std::count(said.begin(), said.end(), '\n'), 1) << said;
  EXPECT_FALSE(fs::exists(dir / "fake.log"));  // nothing ran
  ::close(other);                              // that runner ended: the lock is free
  std::ostringstream again;
  EXPECT_EQ(campaign_command(options_for(campaign, 1, again)), 0) << again.str();
  EXPECT_EQ(count(read_log(dir / "fake.log"), "start", "stress1"), 1);
}

TEST(CampaignRunner, ThroughMpirun) {
  const auto dir = scratch_dir("mpirun");
  const auto campaign = write_campaign(dir, "mpi", "[sweep]\n\"shear.stress\" = [1, 2]\n");
  FakeEnv env(dir / "fake.log", "0");
  std::ostringstream out;
  auto o = options_for(campaign, 2, out);
  o.mpirun = "mpirun";
  EXPECT_EQ(campaign_command(o), 0) << out.str() << read_text(dir / "runs" / "stress1" / "run.log");
  EXPECT_EQ(read_log(dir / "fake.log").size(), 4u);
}
