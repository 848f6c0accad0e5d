// The constitutive model's algebra against closed forms and independent finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include "jamflow/model/constitutive.hpp"

using namespace jamflow::model;

namespace {
FrictionalModel example_frictional(FrictionForm form = FrictionForm::stretched) {
  return FrictionalModel{0.645, 0.585, 0.9, 1.3, FrictionFraction{form, 0.3, 1.2}};
}
double central_difference(const std::function<double(double)>& g, double x, double h) {
  return (g(x + h) - g(x - h)) / (2.0 * h);
}
}  // namespace

TEST(ModelAlgebra, ScaledStressUsesSumOfContactForces) {
  // sigma0^RA = (F_A + F_R(0))/(6 pi a^2) = (1 + F_A) sigma0 (PRL Fig. 2 caption).
  EXPECT_DOUBLE_EQ(scaled_stress(1.3, 0.3), 1.0);
  EXPECT_DOUBLE_EQ(scaled_stress(2.0, 0.0), 2.0);
  EXPECT_DOUBLE_EQ(unscaled_stress(scaled_stress(5.0, 0.91), 0.91), 5.0);
  EXPECT_THROW(scaled_stress(1.0, -0.1), std::invalid_argument);
}

TEST(ModelAlgebra, RecastHerschelBulkleyIsExactForHalfExponent) {
  const HerschelBulkley hb{0.05, 1.7, 0.5};
  for (double rate : {1e-6, 1e-3, 0.1, 1.0, 30.0}) {
    const double sigma = 0.05 + 1.7 * std::sqrt(rate);  // PRL Eq. 1
    const double eta = hb.viscosity(sigma);             // PRL Eq. 2 branch
    // Round trip: sigma/eta_HB is the rate we started from.
    EXPECT_NEAR(sigma / eta, rate, 1e-10 * rate);
    EXPECT_NEAR(hb.stress(sigma / eta), sigma, 1e-12 * sigma);
  }
  EXPECT_TRUE(std::isinf(hb.viscosity(0.05)));
  EXPECT_TRUE(std::isinf(hb.viscosity(0.01)));
}

TEST(ModelAlgebra, GeneralExponentMatchesClosedForm) {
  const HerschelBulkley hb{0.02, 0.8, 0.37};
  const double sigma = 0.3;
  EXPECT_NEAR(hb.viscosity(sigma), sigma / std::pow((sigma - 0.02) / 0.8, 1.0 / 0.37), 1e-12);
  auto ln_eta = [&](double ln_s) { return std::log(hb.viscosity(std::exp(ln_s))); };
  EXPECT_NEAR(hb.log_slope(sigma), central_difference(ln_eta, std::log(sigma), 1e-5), 1e-6);
}

TEST(ModelAlgebra, FrictionFractionForms) {
  const FrictionFraction stretched{FrictionForm::stretched, 0.3, 1.2};
  const FrictionFraction wc{FrictionForm::wyart_cates, 0.3, 1.0};
  EXPECT_NEAR(stretched.value(0.3), std::exp(-1.0), 1e-14);
  EXPECT_NEAR(wc.value(0.3), 1.0 - std::exp(-1.0), 1e-14);
  EXPECT_NEAR(stretched.value(1e6), 1.0, 1e-6);
  EXPECT_NEAR(stretched.value(1e-3), 0.0, 1e-12);
  for (const auto* f : {&stretched, &wc}) {
    for (double s : {0.05, 0.3, 2.0}) {
      EXPECT_NEAR(f->derivative(s), central_difference([&](double x) { return f->value(x); }, s, 1e-6 * s), 1e-6);
    }
  }
  EXPECT_THROW(friction_form_from_string("linear"), std::invalid_argument);
}

TEST(ModelAlgebra, FrictionalViscosityDivergesAtPhiM) {
  const FrictionalModel m = example_frictional();
  for (double s : {0.01, 0.3, 100.0}) {
    const double phi_m = m.phi_m(s);
    for (double eps : {1e-2, 1e-3, 1e-4}) {
      // eta_C (phi_m - phi)^2 = alpha_m: the divergence is exactly a double pole.
      EXPECT_NEAR(m.viscosity(phi_m - eps, s) * eps * eps, m.alpha_m(s), 1e-9 * m.alpha_m(s));
    }
    EXPECT_TRUE(std::isinf(m.viscosity(phi_m, s)));
    EXPECT_TRUE(std::isinf(m.viscosity(phi_m + 0.01, s)));
  }
  // Limits: frictionless jamming at low stress, frictional at high stress.
  EXPECT_NEAR(m.phi_m(1e-4), 0.645, 1e-9);
  EXPECT_NEAR(m.phi_m(1e4), 0.585, 1e-4);
}

TEST(ModelAlgebra, LogSlopeAndRateDerivativeAgreeWithFiniteDifferences) {
  for (FrictionForm form : {FrictionForm::stretched, FrictionForm::wyart_cates}) {
    FlowModel model;
    model.frictional = example_frictional(form);
    model.hb = HerschelBulkley{0.03, 1.5, 0.5};
    const double phi = 0.57;
    for (double s : {0.04, 0.1, 0.3, 1.0, 5.0}) {
      auto rate = [&](double x) { return x / model.viscosity(phi, x); };
      const double fd = central_difference(rate, s, 1e-6 * s);
      EXPECT_NEAR(model.rate_derivative(phi, s), fd, 1e-6 * std::abs(rate(s) / s) + 1e-12);
      auto ln_eta = [&](double ln_s) { return std::log(model.viscosity(phi, std::exp(ln_s))); };
      EXPECT_NEAR(model.log_slope(phi, s), central_difference(ln_eta, std::log(s), 1e-6), 1e-5);
    }
  }
}

TEST(ModelAlgebra, SuperpositionIsSum) {
  FlowModel model;
  model.frictional = example_frictional();
  model.hb = HerschelBulkley{0.03, 1.5, 0.5};
  const double s = 0.2, phi = 0.55;
  EXPECT_DOUBLE_EQ(model.viscosity(phi, s), model.hb.viscosity(s) + model.frictional.viscosity(phi, s));
  model.has_hb = false;
  EXPECT_DOUBLE_EQ(model.viscosity(phi, s), model.frictional.viscosity(phi, s));
}

TEST(ModelAlgebra, BrownianExtension) {
  // sigma_on = 5 kT/a^3 + 0.01 F0/a^2 (PRL Suppl., Fig. S6).
  EXPECT_DOUBLE_EQ(brownian_onset_stress(1.0, 0.0), 5.0);
  EXPECT_DOUBLE_EQ(brownian_onset_stress(0.0, 100.0), 1.0);
  EXPECT_DOUBLE_EQ(brownian_onset_stress(0.2, 100.0), 2.0);
  const FlowModel m = brownian_model(example_frictional(), 1.2);
  // sigma_y = 0: eta_HB = K^2/x, i.e. x = K rate^(1/2).
  for (double x : {0.01, 0.1, 1.0}) {
    EXPECT_NEAR(m.hb.viscosity(x), 1.44 / x, 1e-12 / x);
    EXPECT_NEAR(m.viscosity(0.5, x), 1.44 / x + m.frictional.viscosity(0.5, x), 1e-9);
  }
  EXPECT_THROW(brownian_model(example_frictional(), -1.0), std::invalid_argument);
}

TEST(ModelAlgebra, ValidationNamesTheField) {
  try {
    HerschelBulkley{-0.1, 1.0, 0.5}.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sigma_y"), std::string::npos);
  }
  FrictionalModel bad = example_frictional();
  bad.alpha0 = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}
