#pragma once
// The fit tests' one check of a fitted parameter against the truth it was generated from.
#include <gtest/gtest.h>

#include <cmath>

#include "jamflow/model/fitting.hpp"
#include "jamflow/model/nlls.hpp"

namespace jamflow::model::testing {

/// A fitted parameter has an error bar and lies within n_sigma of it from the truth.
inline void expect_within(const Param& p, double truth, double n_sigma, const char* name) {
  EXPECT_GT(p.stderr_, 0.0) << name;
  EXPECT_LE(std::abs(p.value - truth), n_sigma * p.stderr_)
      << name << " = " << p.value << " +- " << p.stderr_ << ", truth " << truth;
}

/// Every parameter of a frictional fit (jamming fractions, prefactors, f(sigma)) lies within
/// n_sigma of its error bar from the truth.
inline void expect_frictional_within(const FrictionalFit& fr, const FrictionalModel& truth, double n_sigma) {
  expect_within(fr.phi_J0, truth.phi_J0, n_sigma, "phi_J0");
  expect_within(fr.phi_Jmu, truth.phi_Jmu, n_sigma, "phi_Jmu");
  expect_within(fr.alpha0, truth.alpha0, n_sigma, "alpha0");
  expect_within(fr.alpha_mu, truth.alpha_mu, n_sigma, "alpha_mu");
  expect_within(fr.f.sigma_star, truth.f.sigma_star, n_sigma, "sigma_star");
  expect_within(fr.f.beta, truth.f.beta, n_sigma, "beta");
}

}  // namespace jamflow::model::testing
