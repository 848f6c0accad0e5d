// The boundary search as a pure function (boundary_search.hpp): driven by known state
// functions of stress, its intervals must hold the true boundaries at the requested ratio,
// within the bisection's count of probes; out-of-range, budget and non-monotone cases must be
// reported as such; and replaying the answers must replay the requests (resumability).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <set>

#include "jamflow/campaign/boundary_search.hpp"

using namespace jamflow::campaign;

namespace {

/// unyielded below `yield`, flowing up to `jam`, shear_jammed above: the expected picture.
struct Window {
  double yield, jam;
  FlowState operator()(double s) const {
    if (s < yield) return FlowState::unyielded;
    return s > jam ? FlowState::shear_jammed : FlowState::flowing;
  }
};

StressVerdict one_seed(FlowState s) {
  StressVerdict v;
  v.add(s);
  return v;
}

SearchSettings settings(double from, double to, double ratio, Find find = Find::both) {
  SearchSettings s;
  s.from = from;
  s.to = to;
  s.ratio = ratio;
  s.find = find;
  return s;
}

/// Bisection steps that shrink a log-interval of ratio r0 to at most `ratio`, plus one for the
/// rounding of the midpoints to 3 significant digits.
std::size_t bisection_bound(double r0, double ratio) {
  return static_cast<std::size_t>(std::ceil(std::log2(std::log(r0) / std::log(ratio)))) + 1;
}

}  // namespace

TEST(BoundarySearch, MonotoneStatesGiveIntervalsThatHoldTheBoundaries) {
  for (double yield : {0.0123, 0.37, 1.0, 3.3})
    for (double jam : {5.0, 12.5, 80.0})
      for (double ratio : {1.05, 1.2, 1.5, 2.0}) {
        const Window w{yield, jam};
        std::map<double, StressVerdict> known;
        const SearchPlan p = run_search(
            settings(0.01, 100, ratio), [&](double s) { return one_seed(w(s)); }, &known);
        SCOPED_TRACE("yield " + std::to_string(yield) + " jam " + std::to_string(jam) + " ratio " +
                     std::to_string(ratio));
        ASSERT_TRUE(p.yield && p.jam);
        EXPECT_TRUE(p.anomalies.empty());
        // unyielded at lo, flowing at hi: lo < yield <= hi; flowing at lo, jammed at hi: lo <= jam < hi.
        EXPECT_LT(*p.yield->lo, yield);
        EXPECT_GE(*p.yield->hi, yield);
        EXPECT_LE(*p.jam->lo, jam);
        EXPECT_GT(*p.jam->hi, jam);
        EXPECT_LE(*p.yield->hi / *p.yield->lo, ratio);
        EXPECT_LE(*p.jam->hi / *p.jam->lo, ratio);
        // A window wider than the ratio cannot be stepped over; a narrower one may be, and
        // then both boundaries are reported in one interval.
        if (jam / yield > ratio) {
          EXPECT_EQ(p.yield->status, BoundaryStatus::converged);
          EXPECT_EQ(p.jam->status, BoundaryStatus::converged);
        } else if (p.yield->status == BoundaryStatus::no_flowing_window) {
          EXPECT_EQ(p.jam->status, BoundaryStatus::no_flowing_window);
        }
        // Two ends, the bracketing bisection and one bisection per boundary, each over at
        // most the whole range; every probe belongs to a boundary's count.
        EXPECT_LE(known.size(), 2 + 3 * bisection_bound(1e4, ratio));
        std::set<double> counted(p.yield->stresses.begin(), p.yield->stresses.end());
        counted.insert(p.jam->stresses.begin(), p.jam->stresses.end());
        EXPECT_EQ(counted.size(), known.size());
      }
}

TEST(BoundarySearch, WorkedCaseProbesElevenStresses) {
  // The case of docs/boundary.md and of the command test: 0.1 and 100, then 3.16 flows;
  // four halvings of [0.1, 3.16] and four of [3.16, 100] reach ratio 1.5.
  std::map<double, StressVerdict> known;
  const SearchPlan p = run_search(
      settings(0.1, 100, 1.5),
      [](double s) {
        return one_seed(Window{0.37, 12.5}(s));
      },
      &known);
  EXPECT_EQ(known.size(), 11u);
  ASSERT_EQ(p.yield->stresses.size(), 7u);
  ASSERT_EQ(p.jam->stresses.size(), 7u);
  EXPECT_EQ(p.yield->stresses[2], 3.16);
  EXPECT_DOUBLE_EQ(*p.yield->lo, 0.365);
  EXPECT_DOUBLE_EQ(*p.yield->hi, 0.453);
  EXPECT_LT(*p.jam->lo, 12.5);
  EXPECT_GT(*p.jam->hi, 12.5);
}

TEST(BoundarySearch, OneBoundaryAloneCostsLess) {
  std::map<double, StressVerdict> known;
  const SearchPlan p = run_search(
      settings(0.1, 100, 1.5, Find::yield),
      [](double s) {
        return one_seed(Window{0.37, 12.5}(s));
      },
      &known);
  EXPECT_FALSE(p.jam);
  ASSERT_TRUE(p.yield);
  EXPECT_EQ(known.size(), 7u);
  EXPECT_LT(*p.yield->lo, 0.37);
  EXPECT_GE(*p.yield->hi, 0.37);
}

TEST(BoundarySearch, AStressFlowsOnlyWhenMostOfItsSeedsFlow) {
  StressVerdict tie;
  tie.add(FlowState::unyielded);
  tie.add(FlowState::flowing);
  EXPECT_FALSE(tie.flows());
  EXPECT_EQ(tie.side(), Side::below);
  EXPECT_FALSE(tie.unanimous());
  tie.add(FlowState::flowing);
  EXPECT_TRUE(tie.flows());
  // Three seeds, the second yielding at 1.0 instead of 0.37: the majority yields at 0.37.
  auto three = [](double s) {
    StressVerdict v;
    v.add(Window{0.37, 12.5}(s));
    v.add(Window{1.0, 12.5}(s));
    v.add(Window{0.37, 12.5}(s));
    return v;
  };
  SearchPlan p = run_search(settings(0.1, 100, 1.2), three);
  EXPECT_LT(*p.yield->lo, 0.37);
  EXPECT_GE(*p.yield->hi, 0.37);
  // Two seeds, one yielding at 1.0: a tie does not flow, so the pair yields at 1.0.
  auto two = [](double s) {
    StressVerdict v;
    v.add(Window{0.37, 12.5}(s));
    v.add(Window{1.0, 12.5}(s));
    return v;
  };
  p = run_search(settings(0.1, 100, 1.2), two);
  EXPECT_LT(*p.yield->lo, 1.0);
  EXPECT_GE(*p.yield->hi, 1.0);
}

TEST(BoundarySearch, BoundariesOutsideTheRangeAreSaidToBe) {
  auto run = [](Window w) { return run_search(settings(1, 10, 1.5), [w](double s) { return one_seed(w(s)); }); };
  SearchPlan p = run(Window{0.3, 5});  // flows at 1 already
  EXPECT_EQ(p.yield->status, BoundaryStatus::below_range);
  EXPECT_FALSE(p.yield->lo);
  EXPECT_EQ(*p.yield->hi, 1.0);
  EXPECT_EQ(p.jam->status, BoundaryStatus::converged);
  p = run(Window{3, 50});  // still flows at 10
  EXPECT_EQ(p.yield->status, BoundaryStatus::converged);
  EXPECT_EQ(p.jam->status, BoundaryStatus::above_range);
  EXPECT_EQ(*p.jam->lo, 10.0);
  EXPECT_FALSE(p.jam->hi);
  p = run(Window{0.1, 0.5});  // jammed at 1: both below
  EXPECT_EQ(p.yield->status, BoundaryStatus::below_range);
  EXPECT_EQ(p.jam->status, BoundaryStatus::below_range);
  EXPECT_EQ(p.yield->stresses.size(), 2u);
  p = run(Window{20, 50});  // unyielded at 10: both above
  EXPECT_EQ(p.yield->status, BoundaryStatus::above_range);
  EXPECT_EQ(p.jam->status, BoundaryStatus::above_range);
}

TEST(BoundarySearch, NoFlowingWindowBoundsBothInOneInterval) {
  // Unyielded straight to shear_jammed at 5: no stress flows, both edges lie in one interval.
  const SearchPlan p = run_search(settings(0.1, 100, 1.3), [](double s) {
    return one_seed(s < 5 ? FlowState::unyielded : FlowState::shear_jammed);
  });
  for (const auto* r : {&*p.yield, &*p.jam}) {
    EXPECT_EQ(r->status, BoundaryStatus::no_flowing_window);
    EXPECT_LT(*r->lo, 5.0);
    EXPECT_GE(*r->hi, 5.0);
    EXPECT_LE(*r->hi / *r->lo, 1.3);
  }
}

TEST(BoundarySearch, TheBudgetStopsTheSearchWithAnHonestInterval) {
  SearchSettings s = settings(0.1, 100, 1.5);
  s.max_stresses = 6;
  std::map<double, StressVerdict> known;
  const SearchPlan p = run_search(
      s,
      [](double x) {
        return one_seed(Window{0.37, 12.5}(x));
      },
      &known);
  EXPECT_EQ(known.size(), 6u);
  EXPECT_EQ(p.yield->status, BoundaryStatus::budget);
  EXPECT_EQ(p.jam->status, BoundaryStatus::budget);
  EXPECT_LT(*p.yield->lo, 0.37);
  EXPECT_GE(*p.yield->hi, 0.37);
  EXPECT_LT(*p.jam->lo, 12.5);
  EXPECT_GT(*p.jam->hi, 12.5);
  EXPECT_GT(*p.yield->hi / *p.yield->lo, 1.5);
}

TEST(BoundarySearch, ReplayingTheAnswersReplaysTheRequests) {
  // What makes `jamflow boundary` resumable: the plan depends on the answers only.
  SearchSettings s = settings(0.1, 100, 1.5);
  s.max_stresses = 9;  // the budget must replay too
  const Window w{0.37, 12.5};
  std::vector<std::vector<double>> requests;
  std::map<double, StressVerdict> answers;
  for (SearchPlan p = plan_search(s, answers); !p.next.empty(); p = plan_search(s, answers)) {
    requests.push_back(p.next);
    for (double x : p.next) answers[x] = one_seed(w(x));
  }
  EXPECT_EQ(requests.front(), (std::vector<double>{0.1, 100}));
  EXPECT_EQ(requests[2].size(), 2u);  // both bisections advance together
  std::map<double, StressVerdict> replay;
  for (const auto& batch : requests) {
    EXPECT_EQ(plan_search(s, replay).next, batch);
    for (double x : batch) replay[x] = answers.at(x);
  }
  EXPECT_TRUE(plan_search(s, replay).next.empty());
}

TEST(BoundarySearch, NonMonotoneAnswersAreReportedNotHidden) {
  // A shear-jammed island at [0.5, 0.6] inside the flowing window: the yield bisection lands in
  // it (0.562), and the inversion below a flowing stress is reported.
  auto island = [](double s) {
    if (s >= 0.5 && s <= 0.6) return one_seed(FlowState::shear_jammed);
    return one_seed(Window{0.37, 12.5}(s));
  };
  SearchPlan p = run_search(settings(0.1, 100, 1.5), island);
  ASSERT_FALSE(p.anomalies.empty());
  EXPECT_NE(p.anomalies.front().find("shear_jammed at 0.562 but flowing at"), std::string::npos) << p.anomalies.front();
  EXPECT_EQ(p.yield->status, BoundaryStatus::converged);  // an interval is still given, next to the report
  // An unyielded island at [7, 8] hit by the jam bisection (7.5): flowing at 3.16 but
  // unyielded above it.
  auto hole = [](double s) {
    if (s >= 7 && s <= 8) return one_seed(FlowState::unyielded);
    return one_seed(Window{0.37, 12.5}(s));
  };
  p = run_search(settings(0.1, 100, 1.5), hole);
  ASSERT_FALSE(p.anomalies.empty());
  EXPECT_NE(p.anomalies.front().find("flowing at"), std::string::npos);
  EXPECT_NE(p.anomalies.front().find("unyielded at 7.5"), std::string::npos) << p.anomalies.front();
  // Inverted ends: jammed at the low end, unyielded at the high one.
  p = run_search(settings(1, 10, 1.5),
                 [](double s) { return one_seed(s < 5 ? FlowState::shear_jammed : FlowState::unyielded); });
  EXPECT_EQ(p.anomalies.size(), 1u);
  EXPECT_EQ(p.yield->status, BoundaryStatus::below_range);
}

TEST(BoundarySearch, OrderInversionsNameEachDecrease) {
  const auto lines =
      order_inversions({{2.0, Side::below}, {1.0, Side::inside}, {3.0, Side::inside}, {4.0, Side::below}}, "seed 2");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "seed 2: flowing at 1 but unyielded at 2 above it");
  EXPECT_EQ(lines[1], "seed 2: flowing at 3 but unyielded at 4 above it");
}

TEST(BoundarySearch, MidpointsAreShortExactAndInside) {
  EXPECT_EQ(log_midpoint(0.1, 100), 3.16);
  EXPECT_EQ(log_midpoint(1, 100), 10.0);
  const double m = log_midpoint(1.0, 1.0001);
  EXPECT_GT(m, 1.0);
  EXPECT_LT(m, 1.0001);
  EXPECT_EQ(stress_text(100), "100");
  EXPECT_EQ(stress_text(0.1), "0.1");
  EXPECT_EQ(stress_text(3.16), "3.16");
  EXPECT_EQ(stress_text(1e-5), "1e-05");
  EXPECT_EQ(std::strtod(stress_text(m).c_str(), nullptr), m);
}

TEST(BoundarySearch, SettingsOutOfRangeAreRefused) {
  const std::map<double, StressVerdict> none;
  EXPECT_THROW(plan_search(settings(0, 10, 1.5), none), std::invalid_argument);
  EXPECT_THROW(plan_search(settings(10, 1, 1.5), none), std::invalid_argument);
  EXPECT_THROW(plan_search(settings(1, 10, 1.0), none), std::invalid_argument);
  SearchSettings s = settings(1, 10, 1.5);
  s.max_stresses = 1;
  EXPECT_THROW(plan_search(s, none), std::invalid_argument);
  EXPECT_EQ(plan_search(settings(1, 10, 1.5), none).next, (std::vector<double>{1, 10}));
  EXPECT_EQ(parse_flow_state("flowing"), FlowState::flowing);
  EXPECT_FALSE(parse_flow_state("arrested"));
  EXPECT_EQ(parse_find("jam"), Find::jam);
  EXPECT_FALSE(parse_find("yields"));
}
