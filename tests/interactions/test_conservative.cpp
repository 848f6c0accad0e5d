// Repulsion (method 4.1, with the published LF_DEM check of method section 11), van der Waals
// attraction (Singh et al. PRL 2019), the force-profile table and the xF stress helpers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "jamflow/interactions/conservative.hpp"
#include "jamflow/interactions/force_profile.hpp"

namespace ji = jamflow::interactions;
using jamflow::Vec3;

TEST(Repulsion, PublishedLfdemCheckValue) {
  // Method 11: pair (0,65) of the LF_DEM check, two unit spheres at h = 0.07741, lambda = 0.05,
  // |F_R| = 0.106315 [r] = (1/2) exp(-0.07741/0.05).
  const double f = ji::repulsion_magnitude(1.0, 1.0, 0.07741, 0.05);
  EXPECT_NEAR(f, 0.5 * std::exp(-0.07741 / 0.05), 1e-15);
  EXPECT_NEAR(f, 0.106315, 5e-7);
}

TEST(Repulsion, ConstantAtOverlapAndDirectedAwayFromJ) {
  const double a_red = 1.0 * 1.4 / 2.4;
  EXPECT_DOUBLE_EQ(ji::repulsion_magnitude(1.0, 1.4, 0.0, 0.02), a_red);
  EXPECT_DOUBLE_EQ(ji::repulsion_magnitude(1.0, 1.4, -0.05, 0.02), a_red);
  const Vec3 f = ji::repulsion_force_on_i(1.0, 1.4, 0.01, 0.02, {0, 1, 0});
  EXPECT_NEAR(f.y, -a_red * std::exp(-0.5), 1e-15);
  EXPECT_THROW(ji::repulsion_magnitude(1.0, 1.0, 0.1, 0.0), std::invalid_argument);
}

TEST(Attraction, ContactValueAndPaperProfile) {
  const ji::AttractionParams p{0.3, 0.1, 0.5};
  for (double aj : {1.0, 1.4}) {
    const double ai = 1.0, a_red = ai * aj / (ai + aj);
    EXPECT_NEAR(ji::attraction_magnitude(ai, aj, 0.0, p), 0.3 * a_red, 1e-15);
    EXPECT_NEAR(ji::attraction_magnitude(ai, aj, -0.02, p), 0.3 * a_red, 1e-15);
    // Away from the cut-off the shifted form is an affine map of the paper's A abar/(12(h^2+H^2)).
    const double abar = 2.0 * a_red, H = 0.1 * abar, hc = 0.5 * abar;
    const double A = ji::hamaker_constant(ai, aj, p);
    auto paper = [&](double h) { return A * abar / (12.0 * (h * h + H * H)); };
    EXPECT_NEAR(paper(0.0), 0.3 * a_red, 1e-15);  // A set by F_A(0)/F_R(0) = contact_force
    for (double h : {0.01, 0.05, 0.2}) {
      const double expected = (paper(h) - paper(hc)) / (paper(0.0) - paper(hc)) * paper(0.0);
      EXPECT_NEAR(ji::attraction_magnitude(ai, aj, h, p), expected, 1e-14) << h;
    }
  }
}

TEST(Attraction, ContinuousAtCutoffAndMonotone) {
  const ji::AttractionParams p{0.91, 0.1, 0.5};
  const double ai = 1.0, aj = 1.4, hc = 0.5 * 2.0 * ai * aj / (ai + aj);
  EXPECT_NEAR(ji::attraction_magnitude(ai, aj, hc * (1 - 1e-9), p), 0.0, 1e-9);
  EXPECT_EQ(ji::attraction_magnitude(ai, aj, hc, p), 0.0);
  EXPECT_EQ(ji::attraction_magnitude(ai, aj, 2 * hc, p), 0.0);
  double previous = ji::attraction_magnitude(ai, aj, 0.0, p);
  for (int k = 1; k <= 1000; ++k) {
    const double f = ji::attraction_magnitude(ai, aj, hc * k / 1000.0, p);
    ASSERT_LE(f, previous) << k;
    ASSERT_GE(f, 0.0);
    previous = f;
  }
  const Vec3 fi = ji::attraction_force_on_i(ai, aj, 0.01, p, {1, 0, 0});
  EXPECT_GT(fi.x, 0.0);  // pulls i towards j
}

TEST(Attraction, OffWhenContactForceZeroAndValidation) {
  EXPECT_EQ(ji::attraction_magnitude(1.0, 1.0, 0.0, ji::AttractionParams{0.0, 0.1, 0.5}), 0.0);
  EXPECT_THROW(ji::validate(ji::AttractionParams{-0.1, 0.1, 0.5}), std::invalid_argument);
  EXPECT_THROW(ji::validate(ji::AttractionParams{0.3, 0.0, 0.5}), std::invalid_argument);
  EXPECT_THROW(ji::validate(ji::AttractionParams{0.3, 0.1, 0.0}), std::invalid_argument);
}

// The tabulated total force changes sign where exp(-h/lambda) equals the shifted attraction
// divided by a_red; that root is found here by bisection on the formula written independently.
TEST(ForceProfile, TotalCrossesZeroAtAnalyticBalance) {
  const ji::AttractionParams p{0.3, 0.1, 0.5};
  const double lambda = 0.05;  // unit spheres: abar_h = 1, H = 0.1, h_c = 0.5
  auto balance = [&](double h) {
    const double g = 0.01 / (h * h + 0.01), gc = 0.01 / (0.25 + 0.01);
    return std::exp(-h / lambda) - 0.3 * (g - gc) / (1 - gc);
  };
  double lo = 1e-6, hi = 0.4;
  ASSERT_GT(balance(lo), 0.0);
  ASSERT_LT(balance(hi), 0.0);
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (balance(mid) > 0 ? lo : hi) = mid;
  }
  const double root = 0.5 * (lo + hi);
  const auto rows = ji::tabulate_force_profile(1.0, 1.0, lambda, p, 0.0, 0.6, 601);
  ASSERT_EQ(rows.size(), 601u);
  int crossings = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    if (rows[k - 1].total > 0.0 && rows[k].total <= 0.0) {
      ++crossings;
      EXPECT_LE(rows[k - 1].h, root);
      EXPECT_GE(rows[k].h, root);
    }
    EXPECT_NEAR(rows[k].total, rows[k].repulsion - rows[k].attraction, 1e-15);
  }
  EXPECT_EQ(crossings, 1);
  std::ostringstream csv;
  ji::write_force_profile_csv(csv, rows);
  const std::string text = csv.str();
  EXPECT_EQ(text.rfind("h,F_R,F_A,F_total\n", 0), 0u);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 602);
  EXPECT_THROW(ji::tabulate_force_profile(1.0, 1.0, lambda, p, 0.1, 0.1, 10), std::invalid_argument);
}

TEST(PairStress, RepulsionGivesPositivePressure) {
  const Vec3 n{0, 1, 0}, r = 2.05 * n;
  const auto s = ji::pair_force_stress(r, ji::repulsion_force_on_i(1.0, 1.0, 0.05, 0.05, n));
  EXPECT_LT(s.yy, 0.0);  // negative normal stress = positive particle pressure
  EXPECT_NEAR(s.yy, -2.05 * 0.5 * std::exp(-1.0), 1e-15);
}
