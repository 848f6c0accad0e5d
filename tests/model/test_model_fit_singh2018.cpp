// The singh2018 frictional procedure (docs/model.md, section 2, "Frictional procedures"):
// synthetic flow curves from known phi_J^0, phi_J^mu, alpha^0, alpha^mu, sigma*, beta plus noise
// are recovered within the error bars; the limit-row rule; refusals; fit.json -> jamflow diagram.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "expect_param.hpp"
#include "jamflow/model/commands.hpp"
#include "jamflow/model/fit_json.hpp"
#include "jamflow/model/fitting.hpp"
#include "synthetic.hpp"

using namespace jamflow::model;
namespace fs = std::filesystem;
using jamflow::model::testing::expect_frictional_within;
using jamflow::model::testing::expect_within;
using jamflow::model::testing::log_space;
using jamflow::model::testing::synthetic_row;
using jamflow::model::testing::synthetic_table;
using jamflow::model::testing::TruthSet;

namespace {

// Engine-like parameters (bench/results/fit_FA0/README.md, "The fit done the paper's way").
FrictionalModel engine_like_truth() {
  return FrictionalModel{0.64, 0.585, 0.18, 0.65, FrictionFraction{FrictionForm::stretched, 1.5, 1.0}};
}

// F_A = 0 flow curves at five phi below phi_J^mu, 0.01-10^4 sigma0 (f from ~0 to ~1), relative
// noise `noise` on eta_r and absolute 0.01 on the frictional fraction (fixed seed).
std::vector<FlowPoint> noncohesive_table(const FrictionalModel& truth, unsigned seed = 2018, double noise = 0.02) {
  std::mt19937 rng(seed);
  FlowModel model;
  model.has_hb = false;
  model.frictional = truth;
  std::vector<FlowPoint> rows;
  for (double phi : {0.50, 0.53, 0.55, 0.57, 0.58}) {
    for (int i = 0; i < 19; ++i) {
      rows.push_back(synthetic_row(model, phi, 0.0, log_space(0.01, 1e4, i, 19), rng, noise, 0.01));
    }
  }
  return rows;
}

FitOptions singh2018() {
  FitOptions options;
  options.procedure = FrictionalProcedure::singh2018;
  return options;
}

FlowPoint row(double phi, double stress, double eta, const char* state = kStateFlowing) {
  FlowPoint p;
  p.phi = phi;
  p.stress = stress;
  p.eta_r = eta;
  p.eta_r_err = 0.02 * eta;
  p.state = state;
  return p;
}

}  // namespace

TEST(ModelFitSingh2018, RecoversKnownParameters) {
  const FrictionalModel truth = engine_like_truth();
  const FitReport report = fit_table(noncohesive_table(truth), singh2018());
  ASSERT_TRUE(report.frictional.has_value());
  const FrictionalFit& fr = *report.frictional;
  EXPECT_EQ(fr.procedure, FrictionalProcedure::singh2018);
  expect_frictional_within(fr, truth, 3.0);
  ASSERT_TRUE(fr.frictionless_limit && fr.frictional_limit);
  EXPECT_EQ(fr.frictionless_limit->phi.size(), 5u);  // every curve reaches both limits
  EXPECT_EQ(fr.frictional_limit->phi.size(), 5u);
  EXPECT_EQ(fr.points, 95u);
  EXPECT_EQ(fr.dof, 95u - 4u);
  EXPECT_LT(fr.chi2 / fr.dof, 2.0);  // the model with the fitted f describes its own data
}

TEST(ModelFitSingh2018, RecoversTheTruthSetOfTheOtherTests) {
  // synthetic.hpp's parameters (sigma* = 0.3, beta = 1.2, 0.01-100 sigma0), with its F_A = 0.3 curves.
  const TruthSet truth;
  const FitReport report = fit_table(synthetic_table(truth), singh2018());
  const FrictionalFit& fr = *report.frictional;
  expect_frictional_within(fr, truth.frictional, 3.0);
  EXPECT_EQ(report.herschel_bulkley.size(), 5u);  // the HB fits run on top of it as before
}

TEST(ModelFitSingh2018, IgnoresAMeasuredFractionThatSaturatesBelowOne) {
  // The engine's measured fraction saturates at 0.74 (bench/results/fit_FA0/): f_measured =
  // 0.74 f_model here. The jamflow procedure extrapolates phi_J^mu to f = 1 and misses it; the
  // singh2018 procedure does not read the column at all.
  const FrictionalModel truth = engine_like_truth();
  const std::vector<FlowPoint> exact = noncohesive_table(truth);
  std::vector<FlowPoint> saturating = exact;
  for (FlowPoint& p : saturating) p.frictional_fraction *= 0.74;

  const FrictionalFit paper = *fit_table(saturating, singh2018()).frictional;
  const FrictionalFit same = *fit_table(exact, singh2018()).frictional;
  EXPECT_DOUBLE_EQ(paper.phi_Jmu.value, same.phi_Jmu.value);
  EXPECT_DOUBLE_EQ(paper.f.sigma_star.value, same.f.sigma_star.value);
  expect_within(paper.phi_Jmu, truth.phi_Jmu, 3.0, "phi_Jmu (singh2018)");

  const FrictionalFit measured = *fit_table(saturating, FitOptions{}).frictional;
  EXPECT_EQ(measured.procedure, FrictionalProcedure::jamflow);
  EXPECT_GT(std::abs(measured.phi_Jmu.value - truth.phi_Jmu), 5.0 * measured.phi_Jmu.stderr_)
      << "jamflow phi_J^mu = " << measured.phi_Jmu.value << " +- " << measured.phi_Jmu.stderr_;
}

TEST(ModelFitSingh2018, LimitRowRule) {
  const std::vector<FlowPoint> table = {
      row(0.50, 0.3, 10),
      row(0.50, 10, 40),  // top stress 10 < 0.3 x 100
      row(0.54, 0.3, 20),
      row(0.54, 1, 44),
      row(0.54, 100, 340),  // both limits
      row(0.56, 0.1, 33),
      row(0.56, 100, 1100),  // both limits
      row(0.58, 0.3, 56),
      row(0.58, 3, 820),  // jams above: no frictional row
      row(0.58, 10, NAN, kStateShearJammed),
      row(0.59, 1, 300),  // one flowing row: neither
  };
  const JammingLimitRows limits = select_jamming_limit_rows(table, 0.3);
  ASSERT_EQ(limits.frictionless.size(), 4u);
  EXPECT_DOUBLE_EQ(limits.frictionless[0].stress, 0.3);
  EXPECT_DOUBLE_EQ(limits.frictionless[2].stress, 0.1);
  ASSERT_EQ(limits.frictional.size(), 2u);
  EXPECT_DOUBLE_EQ(limits.frictional[0].phi, 0.54);
  EXPECT_DOUBLE_EQ(limits.frictional[1].phi, 0.56);
  // A lower ratio lets phi 0.50's 10 sigma0 in.
  EXPECT_EQ(select_jamming_limit_rows(table, 0.05).frictional.size(), 3u);
}

TEST(ModelFitSingh2018, PlateauIsTheViscosityMinimumAndTheRepulsiveBranchIsLeftOut) {
  // Below the plateau the repulsion thins the suspension (docs/model.md, "the repulsive branch"):
  // phi 0.56 falls from 88 to a plateau of 26 as in docs/reproduction/.
  const std::vector<FlowPoint> table = {
      row(0.52, 0.1, 16.7),
      row(0.52, 0.3, 16.2),  // within 3 stderr of the minimum: plateau, kept
      row(0.52, 1, 26.8),
      row(0.52, 100, 125),
      row(0.56, 0.01, 88),
      row(0.56, 0.03, 45),
      row(0.56, 0.1, 32),  // repulsive branch
      row(0.56, 0.3, 26.3),
      row(0.56, 1, 56),
      row(0.56, 100, 910),
      row(0.60, 0.03, 417),
      row(0.60, 0.01, NAN, kStateShearJammed),  // one flowing row: no branch
  };
  const JammingLimitRows limits = select_jamming_limit_rows(table, 0.3);
  ASSERT_EQ(limits.frictionless.size(), 2u);
  EXPECT_DOUBLE_EQ(limits.frictionless[0].stress, 0.3);
  EXPECT_DOUBLE_EQ(limits.frictionless[1].stress, 0.3);
  EXPECT_EQ(limits.frictional.size(), 2u);
  ASSERT_EQ(limits.branch.size(), 7u);  // 4 at phi 0.52, 3 at phi 0.56 (0.3, 1, 100)
  for (const FlowPoint& p : limits.branch) EXPECT_FALSE(p.phi == 0.56 && p.stress < 0.3) << p.stress;
}

TEST(ModelFitSingh2018, ConvergesWithARepulsiveBranchAndARowAboveTheLowestStressLimit) {
  // The reproduction table's shape, in which the fit had stalled: repulsive thinning below each
  // plateau (lowest-stress rows alone would put phi_J^0 near 0.59) and a single flowing row at
  // phi 0.60. The known parameters still come back within 3 stderr.
  const FrictionalModel truth = engine_like_truth();
  std::vector<FlowPoint> table = noncohesive_table(truth);
  for (double phi : {0.50, 0.53, 0.55, 0.57, 0.58}) {
    const double plateau = truth.viscosity(phi, 0.01);
    for (double stress : {1e-4, 3e-4, 1e-3}) table.push_back(row(phi, stress, plateau * (1.0 + 3e-3 / stress)));
  }
  table.push_back(row(0.60, 0.03, 417));
  const FrictionalFit fr = *fit_table(table, singh2018()).frictional;
  expect_frictional_within(fr, truth, 3.0);
  EXPECT_EQ(fr.points, 95u);  // the 15 repulsive rows and the phi 0.60 row are not fitted
}

TEST(ModelFitSingh2018, LimitLineIsExactOnExactData) {
  const double phi_J = 0.585, alpha = 0.7;
  std::vector<FlowPoint> rows;
  for (double phi : {0.50, 0.54, 0.56}) rows.push_back(row(phi, 100, alpha / std::pow(phi_J - phi, 2)));
  const JammingLimitFit fit = fit_jamming_limit(rows, "frictional");
  EXPECT_NEAR(fit.phi_J.value, phi_J, 1e-12);
  EXPECT_NEAR(fit.alpha.value, alpha, 1e-10);
  EXPECT_GT(fit.phi_J.stderr_, 0.0);  // from the 2 % error bars
  EXPECT_EQ(fit.dof, 1u);
  EXPECT_NEAR(fit.chi2, 0.0, 1e-12);

  std::vector<FlowPoint> rising = {row(0.50, 100, 1000), row(0.54, 100, 300), row(0.56, 100, 100)};
  // viscosity falling with phi: no jamming point
  EXPECT_THROW(fit_jamming_limit(rising, "frictional"), std::invalid_argument);
  try {
    fit_jamming_limit({rows[0]}, "frictional");
    FAIL() << "expected refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("frictional limit"), std::string::npos) << e.what();
  }
}

TEST(ModelFitSingh2018, RefusesATableWithoutAFrictionalLimit) {
  // Only phi 0.56 reaches high stress: the frictional line has one volume fraction.
  const std::vector<FlowPoint> table = {row(0.54, 0.3, 20), row(0.54, 3, 80), row(0.56, 0.1, 33), row(0.56, 1, 68),
                                        row(0.56, 100, 1100)};
  try {
    fit_table(table, singh2018());
    FAIL() << "expected refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("frictional limit"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(fit_table(synthetic_table(TruthSet{}), FitOptions{}));
  FitOptions bad = singh2018();
  bad.limit_stress_ratio = 0.0;
  EXPECT_THROW(fit_table(synthetic_table(TruthSet{}), bad), std::invalid_argument);
}

TEST(ModelFitSingh2018, FitJsonLoadsInTheDiagram) {
  const fs::path dir = fs::path(::testing::TempDir()) / "jamflow_fit_singh2018";
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    std::ofstream table(dir / "table.csv");
    write_flow_table(synthetic_table(TruthSet{}), table);
  }
  ASSERT_EQ(fit_command((dir / "table.csv").string(), (dir / "fit").string(), singh2018()), 0);

  std::ifstream in(dir / "fit" / "fit.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["options"]["procedure"], "singh2018");
  EXPECT_EQ(j["frictional"]["procedure"], "singh2018");
  EXPECT_EQ(j["frictional"]["f"]["fitted_to"], "eta_r");
  EXPECT_EQ(j["frictional"]["limits"]["frictional"]["points"], 5);
  const FitReport read = fit_report_from_json(j);
  EXPECT_EQ(read.options.procedure, FrictionalProcedure::singh2018);
  ASSERT_TRUE(read.frictional.has_value());
  EXPECT_EQ(read.frictional->procedure, FrictionalProcedure::singh2018);
  const double phi_Jmu = j["frictional"]["phi_J_mu"]["value"].get<double>();
  EXPECT_DOUBLE_EQ(read.frictional->phi_Jmu.value, phi_Jmu);

  DiagramOptions options;
  options.table_csv = (dir / "table.csv").string();
  ASSERT_EQ(diagram_command((dir / "fit" / "fit.json").string(), 0.3, (dir / "diagram").string(), options), 0);
  std::ifstream diagram_in(dir / "diagram" / "diagram.json");
  const nlohmann::json diagram = nlohmann::json::parse(diagram_in);
  EXPECT_DOUBLE_EQ(diagram["phi_J_mu"].get<double>(), phi_Jmu);
  EXPECT_TRUE(fs::exists(dir / "diagram" / "points.csv"));

  // A fit.json from before the option (no "procedure" keys) still reads as jamflow.
  nlohmann::json old = j;
  old["options"].erase("procedure");
  old["frictional"].erase("procedure");
  EXPECT_EQ(fit_report_from_json(old).options.procedure, FrictionalProcedure::jamflow);
  EXPECT_EQ(fit_report_from_json(old).frictional->procedure, FrictionalProcedure::jamflow);
}
