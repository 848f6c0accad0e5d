// Flow-state detection and steady-state statistics on synthetic histories with known answers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "jamflow/simulation/flow_state.hpp"
#include "jamflow/simulation/statistics.hpp"

using namespace jamflow::simulation;

namespace {
FlowStateCriteria defaults() { return FlowStateCriteria{}; }  // 0.01, 0.01, 50, 50, 0.5
}  // namespace

TEST(FlowState, SteadyFlowIsNeverArrested) {
  const double sigma = 2.0, rate = sigma / 1000.0;  // eta_r = 1000 < rest_time/rest_strain = 5000
  FlowStateDetector d(defaults(), sigma);
  for (double t = 0; t < 1000; t += 0.5) d.record(t, rate * t, rate);
  EXPECT_FALSE(d.arrested(0.0).has_value());
}

TEST(FlowState, DecayingRateIsArrestedOnceTheWindowHasPassed) {
  const double sigma = 0.05, window = 50.0 / sigma;  // 1000 time units
  FlowStateCriteria c = defaults();
  c.creep_ratio = 0.0;  // the window test alone (the creep test calls this decay early: below)
  FlowStateDetector d(c, sigma);
  double strain = 0.0, t = 0.0;
  const double r0 = 1e-3;
  bool arrested_early = false;
  for (; t < 3 * window; t += 1.0) {
    const double r = r0 * std::exp(-t / 20.0);
    strain += r * 1.0;
    d.record(t, strain, r);
    if (t < window && d.arrested(0.0)) arrested_early = true;
  }
  EXPECT_FALSE(arrested_early) << "no verdict before one full window";
  auto v = d.arrested(0.0);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(*v, FlowState::unyielded);  // low stress
}

template <class Rate>
std::vector<FlowState> verdicts_along(const FlowStateCriteria& c, double sigma, double t_end, Rate rate_at);

// --- The creep-decay test (docs/flow-states.md, "arrested, decaying creep") ---

// Time and strain of the first verdict on a strain history gamma(t) sampled every dt, with
// the largest non-affine speed speed(t); t < 0 when there is none before t_end.
template <class Strain, class Speed>
std::pair<double, double> first_verdict(const FlowStateCriteria& c, double sigma, double t_end, double dt, Strain gamma,
                                        Speed speed, std::string* rule = nullptr) {
  FlowStateDetector d(c, sigma);
  for (double t = 0.0; t < t_end; t += dt) {
    const double g = gamma(t), r = (gamma(t + dt) - g) / dt;
    d.record(t, g, r, speed(t));
    if (d.arrested(0.0)) {
      if (rule) *rule = d.arrest_rule();
      return {t, g};
    }
  }
  return {-1.0, 0.0};
}

// Geometric creep, gamma = A (1 - exp(-t/tau)) with A = 0.03 and tau = 20, at 0.001 sigma0
// (a window of 50,000 time units): the gains of every interval shrink by exp(-L/tau) and the
// largest speed with them, so it is unyielded after a few tau, not a window, and the strain
// still to come at the verdict is below rest_strain.
TEST(FlowState, GeometricCreepIsUnyieldedLongBeforeTheWindow) {
  const double A = 0.03, tau = 20.0, sigma = 0.001;
  auto gamma = [&](double t) { return A * (1.0 - std::exp(-t / tau)); };
  auto speed = [&](double t) { return 0.01 * std::exp(-t / tau); };
  std::string rule;
  const auto [t, g] = first_verdict(defaults(), sigma, 5000.0, 0.5, gamma, speed, &rule);
  ASSERT_GT(t, 0.0);
  EXPECT_EQ(rule, "creep");
  EXPECT_LT(t, 15.0 * tau);
  EXPECT_LT(A - g, defaults().rest_strain);
  FlowStateCriteria off = defaults();
  off.creep_ratio = 0.0;
  EXPECT_LT(first_verdict(off, sigma, 5000.0, 0.5, gamma, speed).first, 0.0) << "the window test alone needs 50,000";
}

// A particle still speeding up somewhere (the largest speed of the last interval above that
// of the first) is not coming to rest, however the strain looks.
TEST(FlowState, GeometricCreepWithARisingLargestSpeedIsNotCalled) {
  const double A = 0.03, tau = 20.0, sigma = 0.001;
  auto gamma = [&](double t) { return A * (1.0 - std::exp(-t / tau)); };
  auto rising = [&](double t) { return 1e-3 * (1.0 + t / 10.0); };
  EXPECT_LT(first_verdict(defaults(), sigma, 2000.0, 0.5, gamma, rising).first, 0.0);
}

// Creep that never stops is never called by the creep test: Andrade creep B t^(1/3) and
// logarithmic creep B ln(1 + t/t0), from the run's start and from an onset in mid-run (its
// second gain ratio is at least log(3/2)/log(2) = 0.585 > creep_ratio, whatever the onset).
// Their gains exceed rest_strain over the window, so the window test has no verdict either.
TEST(FlowState, PowerLawAndLogarithmicCreepAreNeverCalledByTheCreepTest) {
  const double sigma = 0.01;  // window 5000
  const double B = 0.05;
  auto none = [](double) { return 0.0; };
  auto andrade = [&](double t) { return B * std::cbrt(t); };
  auto logarithmic = [&](double t) { return B * std::log1p(t / 0.5); };
  auto late_andrade = [&](double t) { return t < 300.0 ? 1e-5 * t : 3e-3 + B * std::cbrt(t - 300.0); };
  for (double dt : {0.1, 0.7}) {
    EXPECT_LT(first_verdict(defaults(), sigma, 4900.0, dt, andrade, none).first, 0.0) << dt;
    EXPECT_LT(first_verdict(defaults(), sigma, 4900.0, dt, logarithmic, none).first, 0.0) << dt;
    EXPECT_LT(first_verdict(defaults(), sigma, 4900.0, dt, late_andrade, none).first, 0.0) << dt;
  }
}

// Steady flow with strong noise (the rate redrawn every `hold` time units from a log-normal
// of width 1, i.e. a 2.7x spread: intermittent flow near jamming), at high and low stress:
// never arrested, by any test, over thousands of intervals of every rung.
TEST(FlowState, NoisySteadyFlowIsNeverArrested) {
  struct Case {
    double sigma, rate, hold, t_end;
  };
  for (const Case k : {Case{10.0, 0.013, 0.5, 600.0}, Case{10.0, 0.013, 3.0, 1500.0}, Case{0.1, 8e-4, 5.0, 8000.0},
                       Case{3.0, 0.005, 1.0, 1500.0}}) {
    std::uint64_t x = 12345;  // xorshift: a fixed, platform-independent sequence
    auto uniform = [&x] {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
      return (static_cast<double>(x >> 11) + 0.5) / 9007199254740992.0;
    };
    FlowStateDetector d(defaults(), k.sigma);
    double strain = 0.0, rate = k.rate, next_draw = 0.0;
    bool called = false;
    for (double t = 0.0; t < k.t_end; t += 0.05) {
      if (t >= next_draw) {
        const double z = std::sqrt(-2.0 * std::log(uniform())) * std::cos(6.283185307179586 * uniform());
        rate = k.rate * std::exp(z - 0.5);
        next_draw += k.hold;
      }
      strain += rate * 0.05;
      d.record(t, strain, rate, 10.0 * rate);
      if (d.arrested(0.9)) called = true;
    }
    EXPECT_FALSE(called) << "sigma " << k.sigma << " hold " << k.hold;
  }
}

// A stall that decelerates exponentially (tau 3) from the flowing rate 0.012 to a creep at
// 0.0008 with noise, for 30 time units, then flows again (the shape of phi 0.56, F_A 0.3,
// 10 sigma0; bench/results/flow_curves_phi056_s7/): flowing.
TEST(FlowState, DeceleratingStallThatFlowsAgainIsNotAnArrest) {
  const double sigma = 10.0;
  auto rate = [](double t) {
    if (t < 20.0 || t > 60.0) return 0.012;
    const double wobble = 1.0 + 0.5 * std::sin(1.3 * t);
    return std::max(0.012 * std::exp(-(t - 20.0) / 3.0), 0.0008 * wobble);
  };
  EXPECT_TRUE(verdicts_along(defaults(), sigma, 150.0, rate).empty());
}

// Strain saturating exponentially, gamma = A (1 - exp(-t/tau)) with tau = window/3: over the
// window it still gains more than rest_strain (no apparent-viscosity verdict), but its
// half-windows decay by exp(-1.5) twice in a row and the strain to come, A e^{-t/tau}, is small.
TEST(FlowState, ExponentiallySaturatingStrainIsArrestedBeforeTheViscosityWindowWould) {
  FlowStateCriteria c = defaults();
  c.rest_time = 10.0;
  const double sigma = 0.1, window = c.rest_time / sigma, tau = window / 3.0, A = 0.3;
  auto run_until = [&](FlowStateCriteria crit, double t_end) {
    FlowStateDetector d(crit, sigma);
    for (double t = 0; t <= t_end; t += 0.5) d.record(t, A * (1 - std::exp(-t / tau)), A / tau * std::exp(-t / tau));
    return d.arrested(0.0);
  };
  // At 2 windows the last window gained A (e^{-3} - e^{-6}) = 0.014 > rest_strain: the window
  // test alone has no verdict yet; the saturation test has one (half-windows 0.052, 0.0116,
  // 0.0026: ratio 0.22 twice, strain to come 0.0007).
  const double t = 2.0 * window;
  ASSERT_GT(A * (std::exp(-(t - window) / tau) - std::exp(-t / tau)), c.rest_strain);
  auto v = run_until(c, t);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(*v, FlowState::unyielded);
  FlowStateCriteria off = c;
  off.saturation_ratio = 0.0;
  EXPECT_FALSE(run_until(off, t).has_value());
  // Not in the first 2 windows, however saturated the start looks.
  EXPECT_FALSE(run_until(c, 1.95 * window).has_value());
}

// Intermittent flow near jamming (seen at phi = 0.58, F_A = 0, 3 sigma0): steady flow, then the
// rate drops 3.5x for half a window. One decaying half-window is not an approach to rest:
// with only the last two half-windows compared (ratio 0.29, strain to come 0.005 <
// rest_strain) this was called arrested. A real decay that follows is still caught.
TEST(FlowState, OneSlowHalfWindowInSteadyFlowIsNotAnArrest) {
  const double sigma = 3.0, window = 50.0 / sigma, r0 = 0.005;
  FlowStateDetector d(defaults(), sigma);
  double strain = 0.0, t = 0.0;
  const double dt = 0.05, slow_from = 5.0 * window;
  bool called = false;
  for (; t < slow_from + 0.5 * window; t += dt) {
    const double r = t < slow_from ? r0 : r0 / 3.5;
    strain += r * dt;
    d.record(t, strain, r);
    if (d.arrested(0.6)) called = true;
  }
  EXPECT_FALSE(called);
  // Then the rate decays for good: an arrest within a few windows.
  for (double t1 = t; t < t1 + 4.0 * window; t += dt) {
    const double r = r0 / 3.5 * std::exp(-(t - t1) / (0.15 * window));
    strain += r * dt;
    d.record(t, strain, r);
  }
  ASSERT_TRUE(d.arrested(0.6).has_value());
}

// Without attraction there is no yield stress: an arrest at low stress is jamming.
TEST(FlowState, ArrestWithoutAttractionIsShearJammed) {
  FlowStateCriteria c = defaults();
  c.attraction = false;
  const double sigma = 3.0;  // below jam_stress
  FlowStateDetector d(c, sigma);
  for (double t = 0; t < 100; t += 0.05) d.record(t, 0.2 * (1 - std::exp(-t)), 0.2 * std::exp(-t));
  ASSERT_TRUE(d.arrested(0.1).has_value());
  EXPECT_EQ(*d.arrested(0.1), FlowState::shear_jammed);
  FlowStateDetector e(defaults(), sigma);  // the same history with attraction: unyielded
  for (double t = 0; t < 100; t += 0.05) e.record(t, 0.2 * (1 - std::exp(-t)), 0.2 * std::exp(-t));
  EXPECT_EQ(*e.arrested(0.1), FlowState::unyielded);
}

// Andrade (power-law) creep gamma = B t^{1/3} never stops: its half-window gains approach
// each other, so it must never be called saturating, however long it runs.
TEST(FlowState, PowerLawCreepIsNeverCalledSaturating) {
  FlowStateCriteria c = defaults();
  c.rest_time = 10.0;
  const double sigma = 0.1, window = c.rest_time / sigma;
  const double B = 0.1 / std::cbrt(window);  // strain over [4W, 5W] = 0.012 > rest_strain
  FlowStateDetector d(c, sigma);
  bool ever = false;
  for (double t = 0.5; t <= 5 * window; t += 0.5) {
    d.record(t, B * std::cbrt(t), B / 3.0 / std::cbrt(t * t));
    if (d.arrested(0.0)) ever = true;
  }
  EXPECT_FALSE(ever);
}

// An arrested attractive network jiggles: the instantaneous rate flips sign at 2e-4 (twice
// the rate limit rest_strain/window = 1e-4) while the strain only oscillates by 1e-4 around a
// fixed value. It is arrested: the verdict uses the strain, not the instantaneous rate.
TEST(FlowState, JigglingNetworkWithoutNetStrainIsArrested) {
  FlowStateCriteria c = defaults();
  c.rest_time = 10.0;
  const double sigma = 0.1;
  FlowStateDetector d(c, sigma);
  d.record(0.0, 0.0, 5e-3);
  for (double t = 0.1; t <= 220.0; t += 0.1) {
    const double wiggle = 1e-4 * std::sin(2.0 * t);
    d.record(t, 0.046 + wiggle, 2e-4 * std::cos(2.0 * t) > 0 ? 2e-4 : -2e-4);
  }
  auto v = d.arrested(0.0);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(*v, FlowState::unyielded);
}

TEST(FlowState, HighStressArrestWithFrictionalNetworkIsShearJammed) {
  const double sigma = 50.0;
  FlowStateDetector d(defaults(), sigma);
  for (double t = 0; t < 150; t += 0.01) d.record(t, 0.5 * (1 - std::exp(-t)), 0.5 * std::exp(-t) * (t < 5 ? 1 : 1e-3));
  ASSERT_TRUE(d.arrested(0.9).has_value());
  EXPECT_EQ(*d.arrested(0.9), FlowState::shear_jammed);
  EXPECT_EQ(*d.arrested(0.1), FlowState::unyielded);  // no frictional network
}

// The verdicts met on the way through a run at `sigma` with the given rate history over
// [0, t_end) (frictional network: f = 0.9).
template <class Rate>
std::vector<FlowState> verdicts_along(const FlowStateCriteria& c, double sigma, double t_end, Rate rate_at) {
  FlowStateDetector d(c, sigma);
  double strain = 0.0;
  std::vector<FlowState> seen;
  for (double t = 0.0; t < t_end; t += 0.01) {
    const double rate = rate_at(t);
    strain += rate * 0.01;
    d.record(t, strain, rate);
    if (auto v = d.arrested(0.9)) seen.push_back(*v);
  }
  return seen;
}

bool called_shear_jammed(const std::vector<FlowState>& seen) {
  return std::find(seen.begin(), seen.end(), FlowState::shear_jammed) != seen.end();
}

// After a jump to high stress a flowing suspension can stall for a few time units while its
// contact network forms, then flow again: a stall shorter than min_rest_time is no arrest,
// although it is longer than rest_time stress times (2.5 time units at 20 sigma0).
TEST(FlowState, ShortStallAtHighStressIsNotAnArrest) {
  const double sigma = 20.0, steady_rate = sigma / 550.0;
  auto stall = [&](double t) { return (t > 1.0 && t < 5.0) ? 1e-4 : steady_rate; };  // a 4-unit stall
  EXPECT_TRUE(verdicts_along(defaults(), sigma, 40.0, stall).empty());
  FlowStateCriteria bare = defaults();
  bare.min_rest_time = 0.0;  // the bare 2.5-unit window calls the stall a jam
  EXPECT_TRUE(called_shear_jammed(verdicts_along(bare, sigma, 40.0, stall)));
}

// Near the frictional jamming fraction a flowing suspension can creep for tens of time units
// at high stress: phi 0.56, F_A 0.3, 10 sigma0 flowed at a rate of about 0.012, crept at
// 0.0008-0.003 for about 30 time units, then flowed again (bench/results/flow_curves_phi056_s7/).
// The floor of 10 time units called that a jam; the default floor of 50 does not.
TEST(FlowState, ThirtyUnitCreepNearJammingIsNotAnArrest) {
  const double sigma = 10.0;
  auto creep = [](double t) { return (t > 20.0 && t < 50.0) ? 0.0008 : 0.012; };
  EXPECT_TRUE(verdicts_along(defaults(), sigma, 150.0, creep).empty());
  FlowStateCriteria old = defaults();
  old.min_rest_time = 10.0;
  EXPECT_TRUE(called_shear_jammed(verdicts_along(old, sigma, 150.0, creep)));
}

// A run continued from a checkpoint in mid-creep reaches the creep verdict at the same time
// as one that ran through; a checkpoint of the older format (window samples only) restores
// its window and starts the creep ladder afresh.
TEST(FlowState, RestoredCreepHistoryGivesTheSameVerdictTime) {
  const double A = 0.03, tau = 20.0, sigma = 0.001, dt = 0.5;
  auto gamma = [&](double t) { return A * (1.0 - std::exp(-t / tau)); };
  auto run = [&](double restore_at, bool old_format) {
    FlowStateDetector a(defaults(), sigma);
    for (double t = 0.0; t < 5000.0; t += dt) {
      if (std::abs(t - restore_at) < 0.25 * dt) {
        std::vector<double> saved = a.serialise();
        if (old_format) {  // format 1: {have_initial, initial_rate, last_rate, last_time, last_strain, first_time,
                           // samples}
          const std::size_t n = static_cast<std::size_t>(saved[6]);
          std::vector<double> v1(saved.begin(), saved.begin() + 6);
          v1[0] = saved[0] - 2.0;
          v1.insert(v1.end(), saved.begin() + 7, saved.begin() + 7 + 2 * static_cast<std::ptrdiff_t>(n));
          saved = v1;
        }
        FlowStateDetector b(defaults(), sigma);
        b.restore(saved);
        a = b;
      }
      a.record(t, gamma(t), A / tau * std::exp(-t / tau), 0.01 * std::exp(-t / tau));
      if (a.arrested(0.0)) return t;
    }
    return -1.0;
  };
  const double through = run(-1.0, false);
  ASSERT_GT(through, 0.0);
  EXPECT_DOUBLE_EQ(run(60.0, false), through);
  const double old = run(60.0, true);
  EXPECT_GE(old, through);
  EXPECT_GT(old, 0.0);
}

TEST(FlowState, SerialiseRestoreGivesTheSameVerdicts) {
  FlowStateDetector a(defaults(), 1.0), b(defaults(), 1.0);
  for (double t = 0; t < 200; t += 0.7) a.record(t, 0.1 * (1 - std::exp(-t / 10)), 0.01 * std::exp(-t / 10));
  b.restore(a.serialise());
  EXPECT_EQ(a.arrested(0.0).has_value(), b.arrested(0.0).has_value());
  a.record(201, 0.1, 1e-9);
  b.record(201, 0.1, 1e-9);
  EXPECT_EQ(a.serialise(), b.serialise());
}

TEST(Statistics, BlockAveragesAndErrorsMatchAHandComputation) {
  // Rows every 0.1 strain; time advances so that the block rates are known exactly.
  std::vector<RheologyRow> rows;
  const double rates[] = {1.0, 2.0, 1.0, 2.0};  // one rate per block after the transient
  RheologyRow r;
  r.stress = 4.0;
  r.eta_parts.assign(4, 0.0);  // hydrodynamic, contact, repulsion, attraction
  rows.push_back(r);           // strain 0
  // transient: 2 rows up to strain 0.2 (transient 1/3 of 0.6)
  for (int k = 1; k <= 2; ++k) {
    r.strain = 0.1 * k;
    r.time += 0.1;
    r.rate = 1.0;
    r.N2 = -100;  // must not enter the averages
    rows.push_back(r);
  }
  for (int b = 0; b < 4; ++b) {
    r.strain += 0.1;
    r.time += 0.1 / rates[b];
    r.rate = rates[b];
    r.N2 = -1.0 - b;
    r.eta_parts[1] = 3.0 / rates[b];  // contact stress 3 in this block
    rows.push_back(r);
  }
  SteadyState s = steady_state(rows, 1.0 / 3.0, 4);
  EXPECT_EQ(s.rows_used, 4);
  EXPECT_EQ(s.blocks, 2);  // at most rows/2 blocks
  // Two blocks of two rows: rates (0.2/(0.1+0.05)) = 4/3 each; eta = 4/(4/3) = 3.
  EXPECT_NEAR(s.rate.mean, 4.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.rate.stderr, 0.0, 1e-12);
  EXPECT_NEAR(s.eta_r.mean, 3.0, 1e-12);
  // N2 block means -1.5 and -3.5: mean -2.5, stderr = std/sqrt(2) = sqrt(2)/sqrt(2) = 1.
  EXPECT_NEAR(s.N2.mean, -2.5, 1e-12);
  EXPECT_NEAR(s.N2.stderr, 1.0, 1e-12);
  // contact stress 3 per block, rate 4/3: eta_contact = 9/4.
  ASSERT_EQ(s.eta_parts.size(), 4u);
  EXPECT_NEAR(s.eta_parts[1].mean, 9.0 / 4.0, 1e-12);
  EXPECT_NEAR(s.eta_parts[0].mean, 0.0, 1e-12);
}

namespace {
/// Rows every 0.01 strain at a constant stress 1: the rate of row k is rate(k), the time
/// advances by 0.01/rate, so each block's eta_r is 1/(its time-averaged rate).
template <class Rate>
std::vector<RheologyRow> rows_with_rate(int n, Rate rate) {
  std::vector<RheologyRow> rows(1);
  rows[0].stress = 1.0;
  for (int k = 1; k <= n; ++k) {
    RheologyRow r = rows.back();
    r.rate = rate(k);
    r.strain += 0.01;
    r.time += 0.01 / r.rate;
    rows.push_back(r);
  }
  return rows;
}
}  // namespace

TEST(TargetError, ReachedOnlyAfterTheMinimumStrainAndWhenTheBlockErrorIsSmallEnough) {
  // Rate alternating 1 +- 0.02 row by row: every 10-row block averages it out, so eta_r's
  // block error is tiny; the stop waits for min_strain all the same.
  const auto steady = rows_with_rate(200, [](int k) { return k % 2 ? 1.02 : 0.98; });
  TargetError t{0.01, 1.5, 0.2, 10};
  EXPECT_TRUE(target_error_reached(steady, t));  // strain 2.0 >= 1.5
  t.min_strain = 2.5;
  EXPECT_FALSE(target_error_reached(steady, t));
  t.min_strain = 0.0;
  t.relative_error = 0.0;  // off
  EXPECT_FALSE(target_error_reached(steady, t));
}

TEST(TargetError, NotReachedWhileTheBlocksDisagreeMoreThanTheTarget) {
  // Blocks of 16 rows (160 rows after a 20 % transient of 200, 10 blocks) at rates 1 and 2
  // alternately: block eta_r 1 and 0.5, mean 0.75, sample standard deviation
  // 0.25 sqrt(10/9), standard error 0.25/3, a relative error of 1/9.
  const auto noisy = rows_with_rate(200, [](int k) { return ((k - 41) / 16) % 2 ? 2.0 : 1.0; });
  const SteadyState ss = steady_state(noisy, 0.2, 10);
  ASSERT_EQ(ss.blocks, 10);
  const double relative = ss.eta_r.stderr / ss.eta_r.mean;
  EXPECT_NEAR(relative, 1.0 / 9.0, 1e-9);
  EXPECT_FALSE(target_error_reached(noisy, TargetError{0.9 * relative, 0.0, 0.2, 10}));
  EXPECT_TRUE(target_error_reached(noisy, TargetError{1.1 * relative, 0.0, 0.2, 10}));
}

TEST(TargetError, NeverReachedWithFewerBlocksThanAsked) {
  // 12 rows after the transient hold at most 6 blocks of 2 rows: no stop on 10 blocks.
  const auto short_run = rows_with_rate(15, [](int) { return 1.0; });
  EXPECT_FALSE(target_error_reached(short_run, TargetError{0.5, 0.0, 0.2, 10}));
  EXPECT_TRUE(target_error_reached(short_run, TargetError{0.5, 0.0, 0.2, 6}));
}
