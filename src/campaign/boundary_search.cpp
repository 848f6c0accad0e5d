// Bracketing and bisection in log stress for the flow-state boundaries (docs/boundary.md).
#include "jamflow/campaign/boundary_search.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace jamflow::campaign {

namespace {

/// The search's access to the answers: a known answer, or a request recorded in `next`.
/// The budget counts every answer known plus every request made, so that replaying the same
/// answers in a later call (or a later invocation) reaches the same limit at the same probe.
class Oracle {
 public:
  Oracle(const std::map<double, StressVerdict>& known, std::size_t max_stresses, std::vector<double>& next)
      : known_(known), max_(max_stresses), next_(next) {}

  enum class Reply { known, waiting, budget };

  Reply ask(double stress, StressVerdict& verdict) {
    if (auto it = known_.find(stress); it != known_.end()) {
      verdict = it->second;
      return Reply::known;
    }
    if (std::find(next_.begin(), next_.end(), stress) != next_.end()) return Reply::waiting;
    if (max_ > 0 && known_.size() + next_.size() >= max_) return Reply::budget;
    next_.push_back(stress);
    return Reply::waiting;
  }

 private:
  const std::map<double, StressVerdict>& known_;
  std::size_t max_;
  std::vector<double>& next_;
};

BoundaryResult with_interval(BoundaryStatus status, std::optional<double> lo, std::optional<double> hi,
                             std::vector<double> stresses) {
  BoundaryResult r;
  r.status = status;
  r.lo = lo;
  r.hi = hi;
  r.stresses = std::move(stresses);
  return r;
}

/// Bisects [lo, hi] (lo on the lower side of the boundary, hi on the upper) until
/// hi/lo <= ratio. A probe counts as upper exactly when `upper` says so; `used` are the
/// stresses that led to this bracket (the bracketing probes), extended by the bisection's.
BoundaryResult bisect(Oracle& oracle, double lo, double hi, double ratio, bool (*upper)(const StressVerdict&),
                      std::vector<double> used) {
  while (hi / lo > ratio) {
    const double mid = log_midpoint(lo, hi);
    StressVerdict v;
    const Oracle::Reply reply = oracle.ask(mid, v);
    if (reply == Oracle::Reply::waiting) return with_interval(BoundaryStatus::searching, lo, hi, used);
    if (reply == Oracle::Reply::budget) return with_interval(BoundaryStatus::budget, lo, hi, used);
    used.push_back(mid);
    (upper(v) ? hi : lo) = mid;
  }
  return with_interval(BoundaryStatus::converged, lo, hi, used);
}

// The upper side of each boundary is decided by "flows" alone (a stress flows when most of its
// seeds flowed): above the yield stress it flows, above the jamming stress it does not. Which
// way a non-flowing stress points only matters while no flowing stress is known (bracketing).
bool flows(const StressVerdict& v) { return v.flows(); }
bool does_not_flow(const StressVerdict& v) { return !v.flows(); }

/// Everything the bracketing phase learnt: a flowing stress inside the range (if found) and
/// the tightest stresses below and above the window around it.
struct Bracket {
  enum class Outcome { waiting, whole_range_above, whole_range_below, flowing_found, no_window, budget };
  Outcome outcome = Outcome::waiting;
  double lo = 0.0, hi = 0.0;  ///< below / above the window (or the range ends)
  double flowing = 0.0;       ///< a flowing stress, when flowing_found
  bool from_flows = false, to_flows = false;
  std::vector<double> used;  ///< the stresses it probed, in order
};

/// Phase 1: probes both ends, then bisects between an unyielded `from` and a shear-jammed
/// `to` until some stress flows, which separates the two boundaries.
Bracket bracket(Oracle& oracle, const SearchSettings& s) {
  Bracket b;
  StressVerdict vf, vt;
  const bool have_from = oracle.ask(s.from, vf) == Oracle::Reply::known;
  const bool have_to = oracle.ask(s.to, vt) == Oracle::Reply::known;
  if (!have_from || !have_to) return b;  // both ends first: they are one batch
  b.used = {s.from, s.to};
  b.lo = s.from;
  b.hi = s.to;
  b.from_flows = vf.flows();
  b.to_flows = vt.flows();
  if (vf.side() == Side::above) {
    b.outcome = Bracket::Outcome::whole_range_above;
  } else if (vt.side() == Side::below) {
    b.outcome = Bracket::Outcome::whole_range_below;
  } else if (b.from_flows || b.to_flows) {
    b.outcome = Bracket::Outcome::flowing_found;
    b.flowing = b.from_flows ? s.from : s.to;
  } else {
    b.outcome = Bracket::Outcome::no_window;
    while (b.hi / b.lo > s.ratio) {
      const double mid = log_midpoint(b.lo, b.hi);
      StressVerdict v;
      const Oracle::Reply reply = oracle.ask(mid, v);
      if (reply != Oracle::Reply::known) {
        b.outcome = reply == Oracle::Reply::waiting ? Bracket::Outcome::waiting : Bracket::Outcome::budget;
        return b;
      }
      b.used.push_back(mid);
      if (v.flows()) {
        b.outcome = Bracket::Outcome::flowing_found;
        b.flowing = mid;
        break;
      }
      (v.side() == Side::above ? b.hi : b.lo) = mid;
    }
  }
  return b;
}

/// Phase 2 for the yield stress, once a flowing stress is known: [lo, flowing] bisected.
BoundaryResult yield_from(Oracle& oracle, const SearchSettings& s, const Bracket& b) {
  if (b.from_flows) return with_interval(BoundaryStatus::below_range, std::nullopt, s.from, b.used);
  return bisect(oracle, b.lo, b.flowing, s.ratio, flows, b.used);
}

/// Phase 2 for the jamming stress, once a flowing stress is known: [flowing, hi] bisected.
BoundaryResult jam_from(Oracle& oracle, const SearchSettings& s, const Bracket& b) {
  if (b.to_flows) return with_interval(BoundaryStatus::above_range, s.to, std::nullopt, b.used);
  return bisect(oracle, b.flowing, b.hi, s.ratio, does_not_flow, b.used);
}

/// The boundaries once bracketing has stopped short of a flowing stress: both lie in [lo, hi].
BoundaryResult shared_result(const Bracket& b, const SearchSettings& s) {
  switch (b.outcome) {
    case Bracket::Outcome::whole_range_above:
      return with_interval(BoundaryStatus::below_range, std::nullopt, s.from, b.used);
    case Bracket::Outcome::whole_range_below:
      return with_interval(BoundaryStatus::above_range, s.to, std::nullopt, b.used);
    case Bracket::Outcome::no_window: return with_interval(BoundaryStatus::no_flowing_window, b.lo, b.hi, b.used);
    case Bracket::Outcome::budget: return with_interval(BoundaryStatus::budget, b.lo, b.hi, b.used);
    default:  // still bracketing; before both ends are known there is no interval yet
      if (b.used.empty()) return with_interval(BoundaryStatus::searching, std::nullopt, std::nullopt, b.used);
      return with_interval(BoundaryStatus::searching, b.lo, b.hi, b.used);
  }
}

void check(const SearchSettings& s) {
  if (!(std::isfinite(s.from) && s.from > 0.0)) throw std::invalid_argument("from must be finite and > 0");
  if (!(std::isfinite(s.to) && s.to > s.from)) throw std::invalid_argument("to must be finite and > from");
  if (!(std::isfinite(s.ratio) && s.ratio > 1.0)) throw std::invalid_argument("ratio must be finite and > 1");
  if (s.max_stresses == 1) throw std::invalid_argument("max_stresses must be 0 (no limit) or >= 2: both ends");
}

}  // namespace

std::string to_string(FlowState s) {
  switch (s) {
    case FlowState::unyielded: return "unyielded";
    case FlowState::flowing: return "flowing";
    default: return "shear_jammed";
  }
}

std::optional<FlowState> parse_flow_state(const std::string& text) {
  for (FlowState s : {FlowState::unyielded, FlowState::flowing, FlowState::shear_jammed})
    if (text == to_string(s)) return s;
  return std::nullopt;
}

std::string to_string(Side s) {
  // A side stands for the state expected there, which is how inversions are worded.
  switch (s) {
    case Side::below: return "unyielded";
    case Side::inside: return "flowing";
    default: return "shear_jammed";
  }
}

void StressVerdict::add(FlowState s) {
  if (s == FlowState::unyielded)
    ++unyielded;
  else if (s == FlowState::flowing)
    ++flowing;
  else
    ++shear_jammed;
}

Side StressVerdict::side() const {
  if (flows()) return Side::inside;
  return shear_jammed > unyielded ? Side::above : Side::below;
}

bool StressVerdict::unanimous() const {
  const int n = seeds();
  return unyielded == n || flowing == n || shear_jammed == n;
}

std::string to_string(Find f) {
  switch (f) {
    case Find::yield: return "yield";
    case Find::jam: return "jam";
    default: return "both";
  }
}

std::optional<Find> parse_find(const std::string& text) {
  for (Find f : {Find::yield, Find::jam, Find::both})
    if (text == to_string(f)) return f;
  return std::nullopt;
}

std::string to_string(BoundaryStatus s) {
  switch (s) {
    case BoundaryStatus::searching: return "searching";
    case BoundaryStatus::converged: return "converged";
    case BoundaryStatus::below_range: return "below_range";
    case BoundaryStatus::above_range: return "above_range";
    case BoundaryStatus::no_flowing_window: return "no_flowing_window";
    default: return "budget";
  }
}

SearchPlan plan_search(const SearchSettings& settings, const std::map<double, StressVerdict>& known) {
  check(settings);
  SearchPlan plan;
  Oracle oracle(known, settings.max_stresses, plan.next);
  const Bracket b = bracket(oracle, settings);
  const bool want_yield = settings.find != Find::jam, want_jam = settings.find != Find::yield;
  if (b.outcome == Bracket::Outcome::flowing_found) {
    // Yield first: when the budget leaves room for one more probe, the yield search gets it,
    // the same one in every replay.
    if (want_yield) plan.yield = yield_from(oracle, settings, b);
    if (want_jam) plan.jam = jam_from(oracle, settings, b);
  } else {
    if (want_yield) plan.yield = shared_result(b, settings);
    if (want_jam) plan.jam = shared_result(b, settings);
  }
  std::vector<std::pair<double, Side>> sides;
  for (const auto& [stress, verdict] : known) sides.emplace_back(stress, verdict.side());
  plan.anomalies = order_inversions(sides, "majority");
  return plan;
}

SearchPlan run_search(const SearchSettings& settings, const std::function<StressVerdict(double)>& probe,
                      std::map<double, StressVerdict>* known) {
  std::map<double, StressVerdict> answers;
  while (true) {
    SearchPlan plan = plan_search(settings, answers);
    if (plan.next.empty()) {
      if (known) *known = answers;
      return plan;
    }
    for (double s : plan.next) answers[s] = probe(s);
  }
}

double log_midpoint(double lo, double hi) {
  const double mid = std::sqrt(lo * hi);
  for (int digits = 3; digits <= 17; ++digits) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", digits, mid);
    const double rounded = std::strtod(buf, nullptr);
    if (rounded > lo && rounded < hi) return rounded;
  }
  return mid;
}

std::vector<std::string> order_inversions(std::vector<std::pair<double, Side>> sides, const std::string& who) {
  std::sort(sides.begin(), sides.end());
  std::vector<std::string> out;
  for (std::size_t k = 1; k < sides.size(); ++k)
    if (sides[k].second < sides[k - 1].second)
      out.push_back(who + ": " + to_string(sides[k - 1].second) + " at " + stress_text(sides[k - 1].first) + " but " +
                    to_string(sides[k].second) + " at " + stress_text(sides[k].first) + " above it");
  return out;
}

std::string stress_text(double stress) {
  auto g = [](int digits, double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return std::string(buf);
  };
  int digits = 1;
  while (digits < 17 && std::strtod(g(digits, stress).c_str(), nullptr) != stress) ++digits;
  // Enough digits for the integer part, so that 100 reads "100", not "1e+02" (folder names).
  const int integer_digits = std::fabs(stress) >= 1.0 ? static_cast<int>(std::floor(std::log10(std::fabs(stress)))) + 1
                                                      : 0;
  return g(std::max(digits, std::min(integer_digits, 17)), stress);
}

}  // namespace jamflow::campaign
