// Errors of correlated means (docs/flow-states.md, "Correlated errors") against the analytic
// integrated autocorrelation time of AR(1) series, and the target-error stop on rows whose
// blocks are too short for their correlations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "jamflow/simulation/autocorrelation.hpp"
#include "jamflow/simulation/statistics.hpp"

using namespace jamflow::simulation;

namespace {
/// Standard normal deviates by Box-Muller from mt19937_64, so the series are the same with
/// every standard library (std::normal_distribution is implementation-defined).
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : gen_(seed) {}
  double operator()() {
    const double u1 = (static_cast<double>(gen_() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = (static_cast<double>(gen_() >> 11) + 0.5) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 gen_;
};

/// x_k = a x_{k-1} + e_k, stationary start: variance 1/(1 - a^2), and
/// tau_int = (1 + a) / (2 (1 - a)) exactly.
std::vector<double> ar1(double a, std::size_t n, std::uint64_t seed) {
  Normal normal(seed);
  std::vector<double> x(n);
  x[0] = normal() / std::sqrt(1.0 - a * a);
  for (std::size_t k = 1; k < n; ++k) x[k] = a * x[k - 1] + normal();
  return x;
}

double ar1_tau(double a) { return (1.0 + a) / (2.0 * (1.0 - a)); }
}  // namespace

TEST(CorrelatedMean, WhiteNoiseHasHalfASampleAndTheNaiveError) {
  const auto x = ar1(0.0, 100000, 1);
  const CorrelatedMean c = correlated_mean(x);
  EXPECT_NEAR(c.tau_int, 0.5, 0.03);
  EXPECT_NEAR(c.stderr, 1.0 / std::sqrt(100000.0), 0.05 / std::sqrt(100000.0));
}

TEST(CorrelatedMean, Ar1SeriesGiveTheAnalyticAutocorrelationTimeAndError) {
  for (double a : {0.5, 0.9, 0.97}) {
    const std::size_t n = 400000;
    const CorrelatedMean c = correlated_mean(ar1(a, n, 2));
    EXPECT_NEAR(c.tau_int, ar1_tau(a), 0.05 * ar1_tau(a)) << "a = " << a;
    const double exact = std::sqrt(2.0 * ar1_tau(a) / (1.0 - a * a) / static_cast<double>(n));
    EXPECT_NEAR(c.stderr, exact, 0.05 * exact) << "a = " << a;
    EXPECT_GE(c.window, 5.0 * c.tau_int - 1.0);  // Sokal's window reached, not the end
  }
}

TEST(CorrelatedMean, ShortOrConstantSeriesCountAsUncorrelated) {
  EXPECT_DOUBLE_EQ(correlated_mean({1.0, 2.0, 3.0}).tau_int, 0.5);
  const CorrelatedMean c = correlated_mean(std::vector<double>(50, 2.0));
  EXPECT_DOUBLE_EQ(c.mean, 2.0);
  EXPECT_DOUBLE_EQ(c.stderr, 0.0);
}

namespace {
/// Rows every 0.01 strain at stress 1 whose time per strain is 1 + amplitude x_k: then
/// eta_r = <time per strain> and its true relative error is amplitude x the error of <x>.
std::vector<RheologyRow> rows_from(const std::vector<double>& x, double amplitude) {
  std::vector<RheologyRow> rows(1);
  rows[0].stress = 1.0;
  for (double v : x) {
    RheologyRow r = rows.back();
    const double time_per_strain = 1.0 + amplitude * v;
    r.strain += 0.01;
    r.time += 0.01 * time_per_strain;
    r.rate = 1.0 / time_per_strain;
    rows.push_back(r);
  }
  return rows;
}
}  // namespace

TEST(TargetError, BlocksShorterThanTheCorrelationsDoNotStopARunEarly) {
  // 200 runs of 400 rows of an AR(1) time per strain with tau_int = 19.5 rows, cut into 10
  // blocks of 32 rows (1.6 tau_int): the block error underestimates the true error
  // amplitude sqrt(2 tau_int / ((1 - a^2) n)) (analytic), the correlated one does not.
  // With so few rows per tau_int (n / tau_int = 20) the correlated estimate is itself low
  // by about a fifth (the truncated window and the noisy tail of rho), the block error by
  // about a third. With the target at 0.8 of the true error, count how often the block error
  // alone, and the rule of target_error_reached, would stop.
  const double a = 0.95, amplitude = 0.01;
  const std::size_t n = 400;
  const double true_error = amplitude * std::sqrt(2.0 * ar1_tau(a) / (1.0 - a * a) / n);
  const TargetError target{0.8 * true_error, 0.0, 0.0, 10};
  int stops_by_blocks = 0, stops = 0;
  double mean_block = 0.0, mean_correlated = 0.0;
  const int runs = 200;
  for (int s = 0; s < runs; ++s) {
    const auto rows = rows_from(ar1(a, n, 100 + s), amplitude);
    const SteadyState ss = steady_state(rows, 0.0, 10);
    ASSERT_EQ(ss.blocks, 10);
    const double block = ss.eta_r.stderr / ss.eta_r.mean;
    mean_block += block / runs;
    mean_correlated += ss.eta_r_stderr_correlated / ss.eta_r.mean / runs;
    stops_by_blocks += block <= target.relative_error;
    stops += target_error_reached(rows, target);
  }
  // Measured: blocks 0.71, correlated 0.83 of the true error; stops 146 and 108 of 200.
  EXPECT_LT(mean_block, 0.75 * true_error);
  EXPECT_NEAR(mean_correlated, true_error, 0.2 * true_error);
  EXPECT_GT(mean_correlated, mean_block * 1.1);
  EXPECT_LT(stops, 0.8 * stops_by_blocks);
  std::printf("true %.4g, mean block error %.4g, mean correlated error %.4g; stops %d by blocks, %d by the rule\n",
              true_error, mean_block, mean_correlated, stops_by_blocks, stops);
}

TEST(Statistics, DecorrelationStrainIsTwiceTauTimesTheRowSpacing) {
  const double a = 0.9;
  const auto rows = rows_from(ar1(a, 200000, 3), 0.01);
  const SteadyState ss = steady_state(rows, 0.0, 10);
  EXPECT_NEAR(ss.decorrelation_strain, 2.0 * ar1_tau(a) * 0.01, 0.1 * 2.0 * ar1_tau(a) * 0.01);
}
