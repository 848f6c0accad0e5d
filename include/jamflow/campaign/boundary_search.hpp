#pragma once
// Where the flow state changes along the stress axis (docs/boundary.md): the yield stress
// (lower edge of the flowing window) and the shear-jamming stress (its upper edge), located by
// bracketing and bisection in log stress.
//
// Pure: plan_search is a function of the answers known so far and returns the stresses it
// needs next. A driver may run those probes however it likes (in parallel, from folders of
// an earlier invocation) and call it again; a test drives it with a known state function.
// Because the plan depends only on the answers, replaying the same answers replays the same
// probes, which is what makes `jamflow boundary` resumable.
#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace jamflow::campaign {

/// The end states of a stress-controlled run (summary.json "state", docs/flow-states.md),
/// in the order they are expected along increasing stress.
enum class FlowState { unyielded, flowing, shear_jammed };
std::string to_string(FlowState s);
/// nullopt for any text that is not one of the three states.
std::optional<FlowState> parse_flow_state(const std::string& text);

/// Where a stress lies relative to the flowing window; the expected order is
/// below (unyielded) < inside (flowing) < above (shear_jammed).
enum class Side { below, inside, above };
std::string to_string(Side s);

/// The end states of the seeds run at one stress.
struct StressVerdict {
  int unyielded = 0, flowing = 0, shear_jammed = 0;

  void add(FlowState s);
  int seeds() const { return unyielded + flowing + shear_jammed; }
  /// A stress flows only if a strict majority of its seeds flowed (a tie does not flow).
  bool flows() const { return 2 * flowing > seeds(); }
  /// inside if it flows; otherwise above when more seeds jammed than stayed unyielded, else
  /// below (a tie between the two arrested states counts as below).
  Side side() const;
  bool unanimous() const;
};

/// Which boundaries to locate.
enum class Find { yield, jam, both };
std::string to_string(Find f);
std::optional<Find> parse_find(const std::string& text);

struct SearchSettings {
  double from = 0.0, to = 0.0;  ///< the stress range probed, 0 < from < to
  double ratio = 1.5;           ///< a boundary is located once hi/lo <= ratio (> 1)
  Find find = Find::both;
  std::size_t max_stresses = 0;  ///< at most this many distinct stresses probed; 0 = no limit
};

enum class BoundaryStatus {
  searching,          ///< probes are still to be run (SearchPlan::next is not empty)
  converged,          ///< lo on the lower side, hi on the upper, hi/lo <= ratio
  below_range,        ///< already past at `from`: the boundary is below it (lo unset, hi = from)
  above_range,        ///< not reached at `to`: the boundary is above it (lo = to, hi unset)
  no_flowing_window,  ///< no probe flowed: below at lo, above at hi, hi/lo <= ratio
  budget,             ///< max_stresses reached before hi/lo <= ratio
};
std::string to_string(BoundaryStatus s);

struct BoundaryResult {
  BoundaryStatus status = BoundaryStatus::searching;
  std::optional<double> lo;      ///< the last stress on the lower side
  std::optional<double> hi;      ///< the first stress on the upper side
  std::vector<double> stresses;  ///< every stress this boundary's search used, in order
};

struct SearchPlan {
  std::vector<double> next;                  ///< stresses to probe now, in order; empty: done
  std::optional<BoundaryResult> yield, jam;  ///< the boundaries asked for (settings.find)
  /// Known answers that contradict below < inside < above along the stress axis. The search
  /// goes on regardless (see docs/boundary.md for how each case is treated), so an interval
  /// next to one of these may not hold the boundary: they are reported, never dropped.
  std::vector<std::string> anomalies;
};

/// The next stresses to probe (and the boundaries so far), given the answers `known` to this
/// search's earlier requests. Throws std::invalid_argument for settings out of range.
SearchPlan plan_search(const SearchSettings& settings, const std::map<double, StressVerdict>& known);

/// plan_search run to the end, `probe` answering every stress it asks for; `known`, if given,
/// receives every answer. For tests and for drivers that probe one stress at a time.
SearchPlan run_search(const SearchSettings& settings, const std::function<StressVerdict(double)>& probe,
                      std::map<double, StressVerdict>* known = nullptr);

/// The stress a log bisection of [lo, hi] probes: sqrt(lo hi) rounded to the fewest
/// significant digits (at least 3) that keep it strictly inside (lo, hi), so that its decimal
/// text, which names its folder and is passed to the run, is short and exact.
double log_midpoint(double lo, double hi);

/// The inversions of the expected order in (stress, side) pairs (any order): for the pairs
/// sorted by stress, one line per neighbour pair whose side decreases, e.g.
/// "<who>: flowing at 0.5 but unyielded at 0.6 above it".
std::vector<std::string> order_inversions(std::vector<std::pair<double, Side>> sides, const std::string& who);

/// Shortest decimal text that reads back as exactly `stress` ("%.{1..17}g").
std::string stress_text(double stress);

}  // namespace jamflow::campaign
