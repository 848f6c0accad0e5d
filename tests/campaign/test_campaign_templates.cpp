// Rendered job scripts: syntax (bash -n), every point exactly once, and the scripts' own
// resume/continuation logic run against the fake engine.
#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <regex>
#include <set>

#include "campaign/campaign_test_support.hpp"
#include "jamflow/campaign/campaign.hpp"
#include "jamflow/simulation/model_from_scene.hpp"

using namespace jamflow::campaign;
using namespace jamflow::campaign::testing;
namespace fs = std::filesystem;

namespace {

const char* kRealSize = R"(
[sweep]
"particles.volume_fraction" = [0.56, 0.58]
"attraction.contact_force" = [0, 0.1, 0.3, 1, 3]
"shear.stress" = { log_from = 0.01, log_to = 100, points = 12 }
"particles.count" = [500, 2000]
[cluster]
nodes = 2
time = "12:00:00"
partition = "compute"
account = "proj42"
modules = ["openmpi/4.1", "petsc/3.18"]
)";

struct PointsLine {
  std::size_t task;
  std::string folder, previous, rest;
};

std::vector<PointsLine> parse_points(const fs::path& file) {
  std::vector<PointsLine> lines;
  std::istringstream in(read_text(file));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    PointsLine p;
    words >> p.task >> p.folder >> p.previous;
    std::getline(words, p.rest);
    lines.push_back(p);
  }
  return lines;
}

int sh(const std::string& command) {
  const int rc = std::system(command.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 255;
}

int emit(const fs::path& campaign, const std::string& kind, const fs::path& out, std::string* text = nullptr) {
  CampaignOptions o;
  o.campaign_file = campaign.string();
  o.emit = kind;
  o.emit_out = out.string();
  o.ranks_per_job = 8;
  o.jamflow_executable = FAKE_JAMFLOW;
  o.templates_dir = JAMFLOW_TEMPLATES_DIR;
  std::ostringstream s, e;
  o.out = &s;
  o.err = &e;
  const int rc = campaign_command(o);
  if (text) *text = s.str() + e.str();
  return rc;
}

}  // namespace

class RealSizeCampaign : public ::testing::TestWithParam<std::string> {};

TEST_P(RealSizeCampaign, ScriptIsValidBashAndCarriesEveryPointOnce) {
  const std::string kind = GetParam();
  const auto dir = scratch_dir("emit_" + kind);
  const auto campaign = write_campaign(dir, "big", kRealSize);
  const auto out = dir / "job";
  std::string msg;
  ASSERT_EQ(emit(campaign, kind, out, &msg), 0) << msg;
  const std::string script_name = kind == "slurm" ? "big.sbatch" : kind == "pbs" ? "big.pbs" : "run_all.sh";
  const fs::path script = out / script_name;
  ASSERT_TRUE(fs::exists(script));
  EXPECT_EQ(sh("bash -n '" + script.string() + "'"), 0);
  const std::string text = read_text(script);
  EXPECT_FALSE(std::regex_search(text, std::regex("@[A-Z][A-Z_]*@"))) << "placeholder left";

  const auto spec = load_campaign(campaign.string());
  const auto points = expand_points(spec);
  ASSERT_EQ(points.size(), 240u);
  const auto lines = parse_points(out / "points.txt");
  ASSERT_EQ(lines.size(), 240u);
  std::set<std::string> expected, seen;
  std::set<std::size_t> tasks;
  for (const auto& p : points) expected.insert(p.folder);
  for (const auto& l : lines) {
    EXPECT_TRUE(seen.insert(l.folder).second) << l.folder << " twice";
    EXPECT_TRUE(tasks.insert(l.task).second) << "task " << l.task << " twice";
    EXPECT_EQ(l.previous, "-");
    // The folder's scene.toml is that point's resolved scene.
    const auto scene = jamflow::simulation::load_scene((out / l.folder / "scene.toml").string());
    EXPECT_NE(l.rest.find("--set particles.count=" + std::to_string(scene.particles.count)), std::string::npos);
  }
  EXPECT_EQ(seen, expected);
  EXPECT_EQ(*tasks.begin(), 0u);
  EXPECT_EQ(*tasks.rbegin(), 239u);

  if (kind == "slurm") {
    EXPECT_NE(text.find("#SBATCH --array=0-239\n"), std::string::npos);
    EXPECT_NE(text.find("#SBATCH --ntasks=8\n"), std::string::npos);
    EXPECT_NE(text.find("#SBATCH --nodes=2\n"), std::string::npos);
    EXPECT_NE(text.find("#SBATCH --time=12:00:00\n"), std::string::npos);
    EXPECT_NE(text.find("#SBATCH --partition=compute\n"), std::string::npos);
    EXPECT_NE(text.find("#SBATCH --account=proj42\n"), std::string::npos);
  } else if (kind == "pbs") {
    EXPECT_NE(text.find("#PBS -J 0-239\n"), std::string::npos);
    EXPECT_NE(text.find("#PBS -l select=2:ncpus=4:mpiprocs=4\n"), std::string::npos);
    EXPECT_NE(text.find("#PBS -l walltime=12:00:00\n"), std::string::npos);
    EXPECT_NE(text.find("#PBS -A proj42\n"), std::string::npos);
  } else {
    EXPECT_NE(text.find("seq 0 $((240 - 1))"), std::string::npos);
  }
  if (kind != "mpirun") {
    EXPECT_NE(text.find("module load openmpi/4.1\nmodule load petsc/3.18\n"), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(Kinds, RealSizeCampaign, ::testing::Values("slurm", "pbs", "mpirun"));

TEST(JobTemplates, ContinuationGivesOneTaskPerChain) {
  const auto dir = scratch_dir("emit_chains");
  const auto campaign = write_campaign(dir, "chains", std::string(kRealSize) + "[options]\ncontinuation = true\n");
  ASSERT_EQ(emit(campaign, "slurm", dir / "job"), 0);
  const auto lines = parse_points(dir / "job" / "points.txt");
  ASSERT_EQ(lines.size(), 240u);
  std::map<std::size_t, std::vector<PointsLine>> chains;
  for (const auto& l : lines) chains[l.task].push_back(l);
  EXPECT_EQ(chains.size(), 20u);
  for (const auto& [task, chain] : chains) {
    ASSERT_EQ(chain.size(), 12u);
    EXPECT_EQ(chain[0].previous, "-");
    for (std::size_t k = 1; k < chain.size(); ++k) EXPECT_EQ(chain[k].previous, chain[k - 1].folder);
  }
  EXPECT_NE(read_text(dir / "job" / "chains.sbatch").find("#SBATCH --array=0-19\n"), std::string::npos);
}

TEST(JobTemplates, RenderedScriptsRunTheFakeEngineWithResumeAndContinuation) {
  const auto dir = scratch_dir("emit_run");
  const auto campaign = write_campaign(dir, "small", R"(
[sweep]
"particles.volume_fraction" = [0.56, 0.58]
"shear.stress" = [1, 0.1]
[options]
continuation = true
[cluster]
launcher = "env"
)");
  const auto job = dir / "job";
  ASSERT_EQ(emit(campaign, "mpirun", job), 0);
  ASSERT_EQ(emit(campaign, "slurm", job), 0);
  const std::string log = (dir / "fake.log").string();
  const std::string env = "FAKE_JAMFLOW_SLEEP=0 FAKE_JAMFLOW_LOG='" + log + "' ";
  // One Slurm array task: only chain 1 (phi 0.58) runs, stress 0.1 before stress 1.
  ASSERT_EQ(sh(env + "SLURM_ARRAY_TASK_ID=1 bash '" + (job / "small.sbatch").string() + "' > /dev/null"), 0);
  EXPECT_FALSE(fs::exists(job / "phi0.56_stress0.1" / "summary.json"));
  EXPECT_TRUE(fs::exists(job / "phi0.58_stress0.1" / "summary.json"));
  EXPECT_TRUE(fs::exists(job / "phi0.58_stress1" / "summary.json"));
  const std::string chain_log = read_text(log);
  const std::string previous = (job / "phi0.58_stress0.1").string();
  EXPECT_NE(chain_log.find("start phi0.58_stress1 fresh particles.volume_fraction=0.58 shear.stress=1 "
                           "--continue-from " +
                           previous),
            std::string::npos)
      << chain_log;
  // The sequential script then runs the rest and skips what is finished.
  ASSERT_EQ(sh(env + "bash '" + (job / "run_all.sh").string() + "' > /dev/null"), 0);
  for (const char* f : {"phi0.56_stress0.1", "phi0.56_stress1", "phi0.58_stress0.1", "phi0.58_stress1"})
    EXPECT_TRUE(fs::exists(job / f / "summary.json")) << f;
  const std::string all = read_text(log);
  EXPECT_EQ(all.find("start phi0.58", chain_log.size()), std::string::npos) << "finished points rerun";
  // A killed point (checkpoint, no summary) is restarted, not rerun.
  fs::remove(job / "phi0.56_stress1" / "summary.json");
  write_text(job / "phi0.56_stress1" / "checkpoint.h5", "x");
  ASSERT_EQ(sh(env + "bash '" + (job / "run_all.sh").string() + "' > /dev/null"), 0);
  EXPECT_NE(read_text(log).find("start phi0.56_stress1 restart"), std::string::npos);
  // A failing point makes the script fail with the engine's code.
  fs::remove(job / "phi0.56_stress1" / "summary.json");
  EXPECT_EQ(sh("FAKE_JAMFLOW_FAIL=phi0.56_stress1 " + env + "bash '" + (job / "run_all.sh").string() +
               "' > /dev/null 2>&1"),
            3);
}

TEST(JobTemplates, LastFlowingContinuationStepsOverAnArrestedPoint) {
  const auto dir = scratch_dir("emit_last_flowing");
  const auto campaign = write_campaign(dir, "lastflow", R"(
[sweep]
"shear.stress" = [0.1, 1, 2]
[options]
continuation = true
continue_from = "last_flowing"
[cluster]
launcher = "env"
)");
  const auto job = dir / "job";
  ASSERT_EQ(emit(campaign, "mpirun", job), 0);
  const std::string log = (dir / "fake.log").string();
  ASSERT_EQ(sh("FAKE_JAMFLOW_JAM=stress1 FAKE_JAMFLOW_SLEEP=0 FAKE_JAMFLOW_LOG='" + log + "' bash '" +
               (job / "run_all.sh").string() + "' > /dev/null"),
            0);
  const std::string text = read_text(log);
  EXPECT_NE(text.find("start stress1 fresh shear.stress=1 --continue-from " + (job / "stress0.1").string() + "\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("start stress2 fresh shear.stress=2 --continue-from " + (job / "stress0.1").string() + "\n"),
            std::string::npos)
      << text;  // over the jammed stress1
}

TEST(JobTemplates, SubstituteRefusesUnknownPlaceholders) {
  EXPECT_EQ(substitute("a @X@ b @X@", {{"X", "1"}}), "a 1 b 1");
  try {
    substitute("@X@ @Y_Z@", {{"X", "1"}});
    FAIL();
  } catch (const CampaignError& e) {
    EXPECT_NE(std::string(e.what()).find("@Y_Z@"), std::string::npos);
  }
  EXPECT_THROW(parse_emit_kind("lsf"), CampaignError);
}
