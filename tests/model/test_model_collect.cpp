// collect on fixture run folders: every table cell equals the value in that run's summary.json.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "jamflow/model/commands.hpp"
#include "jamflow/model/flow_table.hpp"

using namespace jamflow::model;

namespace {
const std::string kRuns = std::string(JAMFLOW_SOURCE_DIR) + "/tests/fixtures/model/runs/";

nlohmann::json load(const std::string& run) {
  std::ifstream in(kRuns + run + "/summary.json");
  return nlohmann::json::parse(in);
}

double mean_or_nan(const nlohmann::json& j, const char* key) {
  return j.contains(key) ? j[key]["mean"].get<double>() : std::nan("");
}

void expect_same(double table, double json, const char* column) {
  if (std::isnan(json)) {
    EXPECT_TRUE(std::isnan(table)) << column;
  } else {
    EXPECT_NEAR(table, json, 1e-9 * std::abs(json)) << column;
  }
}
}  // namespace

TEST(ModelCollect, TableMatchesSummaries) {
  const std::vector<std::string> runs = {"phi056_FA03_s1", "phi056_FA03_s0.01", "phi058_FA0_s50"};
  std::vector<std::string> dirs;
  for (const auto& r : runs) dirs.push_back(kRuns + r);
  std::ostringstream out;
  ASSERT_EQ(collect_command(dirs, out), 0);

  // Header is exactly the documented column list.
  std::istringstream text(out.str());
  std::string header;
  std::getline(text, header);
  EXPECT_EQ(header,
            "phi,F_A,N,stress,shear_rate,shear_rate_err,eta_r,eta_r_err,N1,N1_err,N2,N2_err,"
            "frictional_fraction,frictional_fraction_err,eta_hydro,eta_contact,eta_repulsion,"
            "eta_attraction,state,run_dir");

  std::istringstream again(out.str());
  const std::vector<FlowPoint> table = read_flow_table(again, "collected");
  ASSERT_EQ(table.size(), 3u);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    SCOPED_TRACE(runs[i]);
    const nlohmann::json j = load(runs[i]);
    const FlowPoint& p = table[i];
    EXPECT_EQ(p.state, j["state"].get<std::string>());
    EXPECT_EQ(p.run_dir, dirs[i]);
    expect_same(p.phi, j["scene"]["particles"]["volume_fraction"], "phi");
    expect_same(p.N, j["scene"]["particles"]["count"], "N");
    const double fa = j["scene"].contains("attraction") ? j["scene"]["attraction"]["contact_force"].get<double>() : 0.0;
    expect_same(p.F_A, fa, "F_A");
    expect_same(p.stress, j["stress"], "stress");
    expect_same(p.shear_rate, mean_or_nan(j, "shear_rate"), "shear_rate");
    expect_same(p.eta_r, mean_or_nan(j, "eta_r"), "eta_r");
    expect_same(p.N2, mean_or_nan(j, "N2"), "N2");
    expect_same(p.frictional_fraction, mean_or_nan(j, "frictional_fraction"), "frictional_fraction");
    if (j.contains("eta_r")) expect_same(p.eta_r_err, j["eta_r"]["stderr"], "eta_r_err");
    if (j.contains("eta_contributions")) {
      expect_same(p.contribution("contact"), j["eta_contributions"]["contact"]["mean"], "eta_contact");
      expect_same(p.contribution("attraction"), j["eta_contributions"]["attraction"]["mean"], "eta_attraction");
    } else {
      EXPECT_TRUE(std::isnan(p.contribution("contact")));
    }
  }
}

TEST(ModelCollect, RefusesBadSummaries) {
  std::ostringstream out;
  // Bad input, as `jamflow run` counts it: exit 2 (docs/testing.md, "Failure classes").
  EXPECT_EQ(collect_command({kRuns + "bad_missing_stress"}, out), kExitBadInput);
  EXPECT_EQ(collect_command({kRuns + "does_not_exist"}, out), kExitBadInput);
  EXPECT_EQ(collect_command({}, out), kExitBadInput);
  try {
    read_run_summary(kRuns + "bad_missing_stress");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'stress'"), std::string::npos) << e.what();
  }
}
