// `jamflow boundary` (boundary_command) against fake_jamflow.sh, whose end state is a known
// function of stress: unyielded below 0.37, flowing up to 12.5, shear_jammed above. The
// intervals must hold those stresses at the requested ratio, with the bisection's number of
// runs; a second invocation runs nothing; continuation, seeds, failures and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <memory>

#include <nlohmann/json.hpp>

#include "campaign/campaign_test_support.hpp"
#include "jamflow/campaign/boundary.hpp"

using namespace jamflow::campaign;
using namespace jamflow::campaign::testing;
namespace fs = std::filesystem;

namespace {

/// The fake engine's state function, and its log, for the duration of one test.
class FakeWindow {
 public:
  explicit FakeWindow(const fs::path& log) {
    ::setenv("FAKE_JAMFLOW_LOG", log.c_str(), 1);
    ::setenv("FAKE_JAMFLOW_SLEEP", "0", 1);
    ::setenv("FAKE_JAMFLOW_UNYIELDED_BELOW", "0.37", 1);
    ::setenv("FAKE_JAMFLOW_JAMMED_ABOVE", "12.5", 1);
  }
  ~FakeWindow() {
    for (const char* v : {"FAKE_JAMFLOW_LOG", "FAKE_JAMFLOW_SLEEP", "FAKE_JAMFLOW_UNYIELDED_BELOW",
                          "FAKE_JAMFLOW_JAMMED_ABOVE", "FAKE_JAMFLOW_SEED2_UNYIELDED_BELOW", "FAKE_JAMFLOW_FAIL"})
      ::unsetenv(v);
  }
};

struct Case {
  fs::path dir, scene, out;
  std::ostringstream stdout_text, stderr_text;
};

BoundaryOptions options_for(Case& c) {
  BoundaryOptions o;
  o.scene_file = c.scene.string();
  o.out_dir = c.out.string();
  o.from = 0.1;
  o.to = 100;
  o.jamflow_executable = FAKE_JAMFLOW;
  o.mpirun = "";  // the fake is one process; the mpirun line is the runner's (test_campaign_runner)
  o.out = &c.stdout_text;
  o.err = &c.stderr_text;
  return o;
}

std::unique_ptr<Case> make_case(const std::string& name) {
  auto c = std::make_unique<Case>();
  c->dir = scratch_dir("boundary_" + name);
  c->scene = c->dir / "scene.toml";
  write_text(c->scene, base_scene_text());
  c->out = c->dir / "out";
  return c;
}

nlohmann::json report_of(const Case& c) { return nlohmann::json::parse(read_text(c.out / "boundary.json")); }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

int starts_in(const fs::path& log) {
  int n = 0;
  for (const auto& line : lines_of(read_text(log))) n += line.rfind("start ", 0) == 0;
  return n;
}

std::string start_line(const fs::path& log, const std::string& folder) {
  for (const auto& line : lines_of(read_text(log)))
    if (line.rfind("start " + folder + " ", 0) == 0) return line;
  return "";
}

void expect_holds(const nlohmann::json& b, double boundary, double ratio) {
  ASSERT_EQ(b["status"], "converged") << b.dump();
  const double lo = b["interval"][0], hi = b["interval"][1];
  EXPECT_LT(lo, boundary);
  EXPECT_GE(hi, boundary);
  EXPECT_LE(hi / lo, ratio);
}

}  // namespace

TEST(BoundaryCommand, FindsBothBoundariesAndResumesWithoutRunning) {
  auto c = make_case("both");
  FakeWindow fake(c->dir / "fake.log");
  ASSERT_EQ(boundary_command(options_for(*c)), 0) << c->stderr_text.str();
  auto r = report_of(*c);
  EXPECT_EQ(r["status"], "done");
  expect_holds(r["yield"], 0.37, 1.5);
  expect_holds(r["jam"], 12.5, 1.5);
  // Both ends, one bracketing probe (3.16 flows), four halvings on each side.
  EXPECT_EQ(r["runs"], 11);
  EXPECT_EQ(r["runs_this_invocation"], 11);
  EXPECT_EQ(r["yield"]["runs"], 7);
  EXPECT_EQ(r["jam"]["runs"], 7);
  EXPECT_EQ(r["yield"]["seeds"], 1);
  EXPECT_TRUE(r["monotone"].get<bool>());
  EXPECT_EQ(starts_in(c->dir / "fake.log"), 11);
  EXPECT_TRUE(fs::exists(c->out / "probes" / "0.1_seed1" / "summary.json"));
  EXPECT_TRUE(fs::exists(c->out / "probes" / "3.16_seed1" / "summary.json"));
  const auto out = lines_of(c->stdout_text.str());
  int probe_lines = 0;
  for (const auto& l : out) probe_lines += l.rfind("boundary: probe ", 0) == 0;
  EXPECT_EQ(probe_lines, 11) << c->stdout_text.str();
  EXPECT_NE(c->stdout_text.str().find("boundary: probe 3.16 seed 1: flowing (ran, 0.0 s)"), std::string::npos)
      << c->stdout_text.str();
  EXPECT_NE(c->stdout_text.str().find("boundary: yield stress in [0.365, 0.453]"), std::string::npos)
      << c->stdout_text.str();

  // Again: every probe is found finished, nothing runs, the same answer.
  Case& again = *c;
  again.stdout_text.str("");
  ASSERT_EQ(boundary_command(options_for(again)), 0) << again.stderr_text.str();
  EXPECT_EQ(starts_in(c->dir / "fake.log"), 11);
  const auto r2 = report_of(*c);
  EXPECT_EQ(r2["runs_this_invocation"], 0);
  EXPECT_EQ(r2["yield"]["interval"], r["yield"]["interval"]);
  EXPECT_EQ(r2["jam"]["interval"], r["jam"]["interval"]);
  EXPECT_NE(again.stdout_text.str().find("(reused)"), std::string::npos);
  EXPECT_EQ(again.stdout_text.str().find("(ran"), std::string::npos);
  for (const auto& p : r2["probes"]) EXPECT_EQ(p["wall_seconds"], 0) << p.dump();  // from summary.json
}

TEST(BoundaryCommand, FlowingProbesContinueFromTheNearestLowerFlowingOne) {
  auto c = make_case("continuation");
  FakeWindow fake(c->dir / "fake.log");
  ASSERT_EQ(boundary_command(options_for(*c)), 0) << c->stderr_text.str();
  const fs::path log = c->dir / "fake.log";
  // The ends and the bracketing probe start from the scene; so do the yield probes (nothing
  // below them flowed); the jam probes continue upward from the highest flowing stress below.
  for (const char* first : {"0.1_seed1", "100_seed1", "3.16_seed1", "0.562_seed1", "0.365_seed1"})
    EXPECT_EQ(start_line(log, first).find("--continue-from"), std::string::npos) << start_line(log, first);
  EXPECT_NE(start_line(log, "17.8_seed1").find("--continue-from " + (c->out / "probes" / "3.16_seed1").string()),
            std::string::npos)
      << start_line(log, "17.8_seed1");
  EXPECT_NE(start_line(log, "11.6_seed1").find("--continue-from " + (c->out / "probes" / "7.5_seed1").string()),
            std::string::npos)
      << read_text(log);
  // A named report: ranging over a member of the temporary read freed memory (ASan,
  // bench/results/sanitizer_fast_suite/).
  const auto report = report_of(*c);
  for (const auto& p : report["probes"])
    if (p["folder"] == "probes/17.8_seed1") {
      EXPECT_EQ(p["continued_from"], "probes/3.16_seed1");
    }

  // --no-continuation: every probe from its scene.
  auto fresh = make_case("fresh");
  FakeWindow fake2(fresh->dir / "fake.log");
  BoundaryOptions o = options_for(*fresh);
  o.continuation = false;
  ASSERT_EQ(boundary_command(o), 0);
  EXPECT_EQ(read_text(fresh->dir / "fake.log").find("--continue-from"), std::string::npos);
}

TEST(BoundaryCommand, SeveralSeedsFlowByMajority) {
  auto c = make_case("seeds");
  FakeWindow fake(c->dir / "fake.log");
  ::setenv("FAKE_JAMFLOW_SEED2_UNYIELDED_BELOW", "1.0", 1);  // seed 2 yields later
  BoundaryOptions o = options_for(*c);
  o.seeds = {1, 2, 3};
  o.find = "yield";
  o.jobs = 2;
  ASSERT_EQ(boundary_command(o), 0) << c->stderr_text.str();
  const auto r = report_of(*c);
  expect_holds(r["yield"], 0.37, 1.5);
  EXPECT_FALSE(r.contains("jam"));
  EXPECT_EQ(r["yield"]["seeds"], 3);
  EXPECT_EQ(r["runs"], 21);  // 7 stresses x 3 seeds
  EXPECT_EQ(r["yield"]["runs"], 21);
  // Per-seed states are reported: at 0.453 seeds 1 and 3 flowed and seed 2 did not.
  bool seen = false;
  for (const auto& s : r["stresses"])
    if (s["stress"] == 0.453) {
      seen = true;
      EXPECT_TRUE(s["flows"].get<bool>());
      EXPECT_FALSE(s["unanimous"].get<bool>());
      EXPECT_EQ(s["states"]["2"], "unyielded");
      EXPECT_EQ(s["states"]["1"], "flowing");
    }
  EXPECT_TRUE(seen) << r["stresses"].dump();
  EXPECT_TRUE(fs::exists(c->out / "probes" / "0.453_seed2" / "summary.json"));
}

TEST(BoundaryCommand, AFailedProbeExits3AndKeepsWhatWasFound) {
  auto c = make_case("fail");
  FakeWindow fake(c->dir / "fake.log");
  ::setenv("FAKE_JAMFLOW_FAIL", "3.16_seed1", 1);
  ASSERT_EQ(boundary_command(options_for(*c)), 3);
  const auto err = lines_of(c->stderr_text.str());
  ASSERT_EQ(err.size(), 1u) << c->stderr_text.str();
  EXPECT_NE(err[0].find("boundary: probe 3.16_seed1: run failed (exit 3)"), std::string::npos) << err[0];
  const auto r = report_of(*c);
  EXPECT_EQ(r["status"], "failed");
  EXPECT_EQ(r["runs"], 3);
  EXPECT_EQ(r["failures"].size(), 1u);
  // Fixed and run again: the two finished ends are reused, the search completes.
  ::unsetenv("FAKE_JAMFLOW_FAIL");
  ASSERT_EQ(boundary_command(options_for(*c)), 0) << c->stderr_text.str();
  EXPECT_EQ(report_of(*c)["runs_this_invocation"], 9);
}

TEST(BoundaryCommand, BadInputIsOneLineAndExit2BeforeAnyRun) {
  auto c = make_case("bad");
  FakeWindow fake(c->dir / "fake.log");
  write_text(c->dir / "rate.toml", "[particles]\ncount = 100\n[shear]\ncontrol = \"rate\"\nrate = 1.0\n");
  struct Bad {
    std::function<void(BoundaryOptions&)> change;
    std::string expected;
  };
  const std::vector<Bad> cases = {
      {[](BoundaryOptions& o) { o.ratio = 1.0; }, "--ratio 1: too small"},
      {[](BoundaryOptions& o) { o.from = 0; }, "--from 0"},
      {[](BoundaryOptions& o) { o.from = std::nan(""); }, "--from: missing"},
      {[](BoundaryOptions& o) { o.to = 0.05; }, "--to 0.05: not above --from 0.1"},
      {[](BoundaryOptions& o) { o.find = "sideways"; }, "--find sideways: unknown; allowed: yield, jam, both"},
      {[](BoundaryOptions& o) {
         o.seeds = {1, 1};
       },
       "--seeds 1: given twice"},
      {[](BoundaryOptions& o) {
         o.max_runs = 3;
         o.seeds = {1, 2};
       },
       "--max-runs 3"},
      {[](BoundaryOptions& o) { o.sets = {"particles.volume_fraction=0.9"}; }, "particles.volume_fraction"},
      {[](BoundaryOptions& o) { o.to = 1e7; }, "--to 10000000: scene: shear.stress"},
      {[&](BoundaryOptions& o) { o.scene_file = (c->dir / "missing.toml").string(); }, "cannot read"},
      {[&](BoundaryOptions& o) { o.scene_file = (c->dir / "rate.toml").string(); }, "shear.control"},
      {[](BoundaryOptions& o) { o.out_dir.clear(); }, "--out: missing"},
      {[](BoundaryOptions& o) { o.jobs = 0; }, "--jobs 0"},
      {[](BoundaryOptions& o) { o.jamflow_executable = "/nonexistent/jamflow"; }, "no such file"},
  };
  for (const auto& bad : cases) {
    c->stderr_text.str("");
    BoundaryOptions o = options_for(*c);
    bad.change(o);
    EXPECT_EQ(boundary_command(o), 2) << bad.expected;
    const auto err = lines_of(c->stderr_text.str());
    ASSERT_EQ(err.size(), 1u) << c->stderr_text.str();
    EXPECT_EQ(err[0].rfind("boundary: ", 0), 0u) << err[0];
    EXPECT_NE(err[0].find(bad.expected), std::string::npos) << err[0];
  }
  EXPECT_FALSE(fs::exists(c->dir / "fake.log"));
  EXPECT_FALSE(fs::exists(c->out / "probes"));

  // A folder that holds another scene's search is not reused for this one.
  ASSERT_EQ(boundary_command(options_for(*c)), 0);
  c->stderr_text.str("");
  BoundaryOptions other = options_for(*c);
  other.sets = {"particles.volume_fraction=0.58"};
  EXPECT_EQ(boundary_command(other), 2);
  EXPECT_NE(c->stderr_text.str().find("holds the search of another scene"), std::string::npos) << c->stderr_text.str();
}
