// Flow-state diagram from a known parameter set; DST line checked by independent finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include "jamflow/model/diagram.hpp"

using namespace jamflow::model;

namespace {

// F_A = 0.3 parameter set: sigma_y = c (phi_ym - phi)^-p, K = cK (phi_ym - phi)^-pK.
AttractionModel example_model() {
  AttractionModel m;
  m.F_A = 0.3;
  m.has_hb = true;
  m.n = 0.5;
  m.frictional = FrictionalModel{0.645, 0.585, 0.9, 1.3, FrictionFraction{FrictionForm::stretched, 0.3, 1.2}};
  m.sigma_y.form = PhiInterpolation::divergence;
  m.sigma_y.c = {0.002, 0};
  m.sigma_y.phi_div = {0.635, 0};
  m.sigma_y.p = {1.0, 0};
  m.K.form = PhiInterpolation::divergence;
  m.K.c = {0.5, 0};
  m.K.phi_div = {0.635, 0};
  m.K.p = {0.5, 0};
  return m;
}

double rate(const FlowModel& model, double phi, double s) { return s / model.viscosity(phi, s); }

// Does the rate decrease anywhere on a fine grid of the flowing range? (independent of the
// analytic derivative used by the code)
bool rate_decreases_somewhere(const FlowModel& model, double phi) {
  double previous = -1.0;
  for (int i = 0; i <= 20000; ++i) {
    const double s = 1e-4 * std::pow(1e8, i / 20000.0);
    const double eta = model.viscosity(phi, s);
    if (!std::isfinite(eta)) {
      if (previous >= 0.0)
        break;
      else
        continue;
    }
    const double r = s / eta;
    if (previous >= 0.0 && r < previous) return true;
    previous = r;
  }
  return false;
}

}  // namespace

TEST(ModelDiagram, LinesAndSpecialFractionsForFA03) {
  const AttractionModel model = example_model();
  DiagramOptions options;
  const StateDiagram d = compute_state_diagram(model, options);

  EXPECT_LT(d.phi_y_m, d.phi_J0);
  EXPECT_DOUBLE_EQ(d.phi_y_m, 0.635);
  EXPECT_GT(d.phi_flow_max, d.phi_Jmu);
  EXPECT_LE(d.phi_flow_max, d.phi_y_m);

  // The yield line diverges at phi_y^m: sigma_y grows without bound as phi -> phi_y^m.
  ASSERT_FALSE(d.yield_line.empty());
  EXPECT_GT(model.sigma_y.value(0.635 - 1e-6) / model.sigma_y.value(0.635 - 1e-2), 1e3);
  EXPECT_TRUE(std::isinf(model.sigma_y.value(0.635)));
  for (std::size_t i = 1; i < d.yield_line.size(); ++i) {
    EXPECT_GT(d.yield_line[i].second, d.yield_line[i - 1].second);  // monotone in phi
  }

  // The jamming line goes from phi_J^0 at low stress to phi_J^mu at high stress.
  EXPECT_NEAR(d.jamming_line.front().second, 0.645, 1e-6);
  EXPECT_NEAR(d.jamming_line.back().second, 0.585, 1e-4);

  // At phi_flow_max the window closes: sigma_y equals sigma_sj there.
  const double sj = shear_jamming_stress(model.frictional, d.phi_flow_max, options);
  EXPECT_NEAR(model.sigma_y.value(d.phi_flow_max) / sj, 1.0, 1e-6);

  // phi_C: no decreasing rate just below, a decreasing rate just above (fine-grid check).
  ASSERT_TRUE(std::isfinite(d.phi_C));
  EXPECT_LT(d.phi_C, d.phi_Jmu);
  EXPECT_FALSE(rate_decreases_somewhere(model.at(d.phi_C - 2e-3), d.phi_C - 2e-3));
  EXPECT_TRUE(rate_decreases_somewhere(model.at(d.phi_C + 2e-3), d.phi_C + 2e-3));
}

TEST(ModelDiagram, DstLineIsWhereRateDerivativeVanishes) {
  const AttractionModel model = example_model();
  DiagramOptions options;
  const StateDiagram d = compute_state_diagram(model, options);
  ASSERT_FALSE(d.dst_line.empty());
  int checked = 0;
  for (const DstLinePoint& p : d.dst_line) {
    const FlowModel flow = model.at(p.phi);
    for (double s : {p.sigma_hat_low, p.sigma_hat_high}) {
      if (!std::isfinite(s)) continue;
      // Central finite difference of rate(sigma), compared with the local scale rate/sigma.
      const double h = 1e-6 * s;
      const double fd = (rate(flow, p.phi, s + h) - rate(flow, p.phi, s - h)) / (2 * h);
      EXPECT_LT(std::abs(fd) / (rate(flow, p.phi, s) / s), 1e-4) << "phi " << p.phi << " s " << s;
      // And it is an extremum: the sign of the derivative flips across it.
      const double before = rate(flow, p.phi, s * 0.99) - rate(flow, p.phi, s * 0.98);
      const double after = rate(flow, p.phi, s * 1.02) - rate(flow, p.phi, s * 1.01);
      EXPECT_LT(before * after, 0.0);
      ++checked;
    }
  }
  EXPECT_GT(checked, 5);
}

TEST(ModelDiagram, ClassifiesSimulatedPoints) {
  std::vector<FlowPoint> rows;
  auto add = [&](double phi, double stress, double eta, const char* state = "flowing") {
    FlowPoint p;
    p.phi = phi;
    p.F_A = 0.3;
    p.stress = stress;
    p.eta_r = eta;
    p.state = state;
    rows.push_back(p);
  };
  // Slopes d ln eta/d ln sigma: -1 (thinning), 0.5 (CST), 1.2 (DST), 0 (thickened plateau).
  add(0.56, 0.01, 1, "unyielded");
  add(0.56, 0.1, 1000);
  add(0.56, 1.0, 100);
  add(0.56, 10.0, 100 * std::pow(10.0, 0.5));
  add(0.56, 100.0, 100 * std::pow(10.0, 0.5) * std::pow(10.0, 1.2));
  add(0.56, 1000.0, 100 * std::pow(10.0, 0.5) * std::pow(10.0, 1.2));
  add(0.56, 10000.0, 100 * std::pow(10.0, 0.5) * std::pow(10.0, 1.2));
  const auto c = classify_points(rows, 0.585, DiagramOptions{});
  ASSERT_EQ(c.size(), 7u);
  EXPECT_EQ(c[0].cls, "unyielded");
  EXPECT_EQ(c[1].cls, "shear_thinning");  // one-sided slope -1
  EXPECT_EQ(c[5].cls, "thickened");
  EXPECT_EQ(c[6].cls, "thickened");
  // Point 3: central slope over points 2..4 = (0.5 + 1.2)/2 = 0.85 -> CST; point 4 = 0.6 -> CST
  EXPECT_EQ(c[3].cls, "cst");
  EXPECT_NEAR(c[3].slope, 0.85, 1e-12);

  // A DST jump into a shear-jammed state at phi > phi_J^mu.
  rows.clear();
  add(0.60, 0.1, 1000);
  add(0.60, 1.0, 100);
  add(0.60, 2.0, 100 * std::pow(2.0, 3.0));
  add(0.60, 4.0, 100 * std::pow(4.0, 3.0));
  add(0.60, 8.0, 1, "shear_jammed");
  const auto j = classify_points(rows, 0.585, DiagramOptions{});
  EXPECT_EQ(j[3].cls, "dst_jammed");
  EXPECT_EQ(j[4].cls, "shear_jammed");
}

TEST(ModelDiagram, RejectsBadOptions) {
  DiagramOptions bad;
  bad.sigma_hat_min = -1.0;
  EXPECT_THROW(compute_state_diagram(example_model(), bad), std::invalid_argument);
}
