#include "jamflow/simulation/flow_state.hpp"

#include <algorithm>
#include <cmath>

namespace jamflow::simulation {

std::string to_string(FlowState s) {
  switch (s) {
    case FlowState::flowing: return "flowing";
    case FlowState::unyielded: return "unyielded";
    case FlowState::shear_jammed: return "shear_jammed";
  }
  return "unknown";
}

FlowStateDetector::FlowStateDetector(FlowStateCriteria c, double stress) : c_(c), stress_(stress) {
  // The window is rest_time stress times eta0/|sigma| (time unit 6 pi eta0 a^2/F0 and sigma in
  // sigma0 = F0/(6 pi a^2) make eta0/sigma = 1/sigma): a strain below rest_strain in that window
  // is an apparent viscosity above rest_time/rest_strain, whatever the stress.
  window_ = stress != 0.0 ? c_.rest_time / std::abs(stress) : c_.rest_time;
  // At high stress that window is short (2.5 time units at 20 sigma0): a flowing suspension
  // can stall that long after a stress jump while its contact network forms, so the window
  // never falls below min_rest_time time units.
  window_ = std::max(window_, c_.min_rest_time);
}

void FlowStateDetector::record(double time, double strain, double rate, double max_speed) {
  if (!have_initial_) {
    initial_rate_ = std::abs(rate);
    first_time_ = time;
    have_initial_ = true;
    last_time_ = time;
    last_strain_ = strain;
    start_levels(time, strain);
  }
  advance_levels(time, strain, max_speed);
  last_rate_ = rate;
  last_time_ = time;
  last_strain_ = strain;
  if (samples_.empty() || time - samples_.back().first >= window_ / 20.0) samples_.emplace_back(time, strain);
  // Keep just enough history to span 1.5 windows (the saturation test's three half-windows).
  while (samples_.size() > 2 && time - samples_[1].first >= 1.5 * window_) samples_.pop_front();
}

double FlowStateDetector::strain_at(double t) const {
  // Linear interpolation in the sampled history, the latest state closing it.
  double t0 = samples_.front().first, g0 = samples_.front().second;
  if (t <= t0) return g0;
  for (std::size_t k = 1; k <= samples_.size(); ++k) {
    const double t1 = k < samples_.size() ? samples_[k].first : last_time_;
    const double g1 = k < samples_.size() ? samples_[k].second : last_strain_;
    if (t <= t1) return t1 > t0 ? g0 + (g1 - g0) * (t - t0) / (t1 - t0) : g1;
    t0 = t1;
    g0 = g1;
  }
  return last_strain_;
}

double FlowStateDetector::recent_rate() const {
  // |strain gained| / time over the last twentieth of the window, not the instantaneous
  // rate: an arrested attractive network jiggles (the rate changes sign from step to step
  // at a magnitude set by F_A/drag) while its strain stays put.
  const double span = std::min(window_ / 20.0, last_time_ - samples_.front().first);
  if (span <= 0.0) return std::abs(last_rate_);
  return std::abs(last_strain_ - strain_at(last_time_ - span)) / span;
}

bool FlowStateDetector::window_arrest() const {
  // Compare the current state with the state one window ago.
  if (last_time_ - samples_.front().first < window_) return false;
  const bool strain_saturated = std::abs(last_strain_ - strain_at(last_time_ - window_)) < c_.rest_strain;
  // The rate must have collapsed: below a fraction of the initial rate, or so small that
  // it could not add rest_strain in a window anyway (so that a saturated run always ends).
  const double rate_limit = std::max(c_.rest_rate_fraction * initial_rate_, c_.rest_strain / window_);
  return strain_saturated && recent_rate() < rate_limit;
}

bool FlowStateDetector::strain_saturating() const {
  if (c_.saturation_ratio <= 0.0) return false;
  // Not in the first 2 windows: a decelerating start-up (power-law creep included)
  // looks saturating over windows that begin with the run.
  if (last_time_ - first_time_ < 2.0 * window_) return false;
  // Strain gained in the last three half-windows, oldest first.
  const double h = 0.5 * window_;
  const double g3 = strain_at(last_time_ - 3.0 * h), g2 = strain_at(last_time_ - 2.0 * h),
               g1 = strain_at(last_time_ - h);
  const double d1 = std::abs(g2 - g3), d2 = std::abs(g1 - g2), d3 = std::abs(last_strain_ - g1);
  if (d1 <= 0.0 || d2 <= 0.0) return false;  // no motion at all is the plain window test's case
  // The decay must hold twice in a row: one slow half-window inside steady or intermittent
  // flow (stick-slip near jamming) is not an approach to rest.
  const double q = std::max(d2 / d1, d3 / d2);
  if (q > c_.saturation_ratio) return false;
  // Not at the start of a new burst: the recent rate is at most the last half's mean.
  if (recent_rate() > d3 / h) return false;
  // If each half-window keeps gaining at most q times the previous one, the strain still to
  // come is below d3 q/(1 - q): the run is arrested when that is below rest_strain.
  return d3 * q / (1.0 - q) < c_.rest_strain;
}

void FlowStateDetector::start_levels(double t0, double g0) {
  levels_.clear();
  if (c_.creep_ratio <= 0.0 || c_.creep_min_interval <= 0.0 || c_.creep_intervals < 3) return;
  // Rungs up to the one whose creep_intervals intervals span the window: beyond it the window
  // test decides first anyway.
  for (double len = c_.creep_min_interval; len * c_.creep_intervals <= window_ * (1.0 + 1e-12); len *= 2.0) {
    CreepLevel l;
    l.length = len;
    l.next = t0 + len;
    l.points.push_back({t0, g0, 0.0});
    levels_.push_back(l);
  }
}

void FlowStateDetector::advance_levels(double time, double strain, double max_speed) {
  const std::size_t keep = static_cast<std::size_t>(c_.creep_intervals) + 1;
  for (auto& l : levels_) {
    l.speed = std::max(l.speed, max_speed);
    while (time >= l.next) {
      // The strain at the grid time, interpolated between the previous record and this one.
      const double span = time - last_time_;
      const double g = span > 0.0 ? last_strain_ + (strain - last_strain_) * (l.next - last_time_) / span : strain;
      l.points.push_back({l.next, g, l.speed});
      l.speed = max_speed;
      l.next += l.length;
      while (l.points.size() > keep) l.points.pop_front();
    }
  }
}

bool FlowStateDetector::creep_decayed(const CreepLevel& l) const {
  const std::size_t k = static_cast<std::size_t>(c_.creep_intervals);
  if (l.points.size() < k + 1) return false;
  // Strain gains of the last k intervals, oldest first, and the largest ratio of successive
  // gains. Every ratio must be small, not their product: a power law or logarithm, from
  // whatever start, has a second ratio of at least log(3/2)/log(2) = 0.585 (docs/flow-states.md).
  double q = 0.0, d_prev = std::abs(l.points[1].strain - l.points[0].strain);
  for (std::size_t i = 2; i <= k; ++i) {
    const double d = std::abs(l.points[i].strain - l.points[i - 1].strain);
    if (d > 0.0 && d_prev <= 0.0) return false;
    q = std::max(q, d_prev > 0.0 ? d / d_prev : 0.0);
    d_prev = d;
  }
  if (q > c_.creep_ratio) return false;
  // The largest non-affine speed relaxes with the creep: in the last interval at most its
  // value in the first (a network that has begun to rearrange again is not coming to rest).
  if (l.points[k].speed > l.points[1].speed) return false;
  // No new burst: the strain since the last grid point (less than one interval) is at most
  // the last interval's gain.
  const double since = std::abs(last_strain_ - l.points[k].strain);
  if (since > d_prev) return false;
  // Gains that keep shrinking by q leave d q/(1 - q) still to come.
  return d_prev * q / (1.0 - q) < c_.rest_strain;
}

bool FlowStateDetector::creep_decaying() const {
  for (const auto& l : levels_)
    if (creep_decayed(l)) return true;
  return false;
}

std::string FlowStateDetector::arrest_rule() const {
  if (samples_.empty() || !have_initial_) return "";
  if (window_arrest()) return "window";
  if (strain_saturating()) return "saturation";
  if (creep_decaying()) return "creep";
  return "";
}

std::optional<FlowState> FlowStateDetector::arrested(double frictional_fraction) const {
  if (samples_.empty() || !have_initial_) return std::nullopt;
  if (!window_arrest() && !strain_saturating() && !creep_decaying()) return std::nullopt;
  // Without attraction there is no yield stress: any arrest is jamming.
  if (!c_.attraction) return FlowState::shear_jammed;
  if (std::abs(stress_) >= c_.jam_stress && frictional_fraction >= c_.frictional_network_fraction)
    return FlowState::shear_jammed;
  return FlowState::unyielded;
}

std::vector<double> FlowStateDetector::serialise() const {
  // Format 2 (d[0] = 2 + have_initial; format 1, of older checkpoints, had 0 or 1 there and
  // only the window samples after the header).
  std::vector<double> d = {
      have_initial_ ? 3.0 : 2.0,           initial_rate_, last_rate_, last_time_, last_strain_, first_time_,
      static_cast<double>(samples_.size())};
  for (const auto& s : samples_) {
    d.push_back(s.first);
    d.push_back(s.second);
  }
  d.push_back(static_cast<double>(levels_.size()));
  for (const auto& l : levels_) {
    d.insert(d.end(), {l.length, l.next, l.speed, static_cast<double>(l.points.size())});
    for (const auto& p : l.points) d.insert(d.end(), {p.time, p.strain, p.speed});
  }
  return d;
}

void FlowStateDetector::restore(const std::vector<double>& d) {
  samples_.clear();
  levels_.clear();
  if (d.size() < 6) return;
  const bool format2 = d[0] >= 2.0;
  have_initial_ = (format2 ? d[0] - 2.0 : d[0]) != 0.0;
  initial_rate_ = d[1];
  last_rate_ = d[2];
  last_time_ = d[3];
  last_strain_ = d[4];
  first_time_ = d[5];
  if (!format2) {
    for (std::size_t k = 6; k + 1 < d.size(); k += 2) samples_.emplace_back(d[k], d[k + 1]);
    // No creep history in the old format: the ladder starts again from the restored state.
    if (have_initial_) start_levels(last_time_, last_strain_);
    return;
  }
  std::size_t k = 6;
  auto next = [&] { return k < d.size() ? d[k++] : 0.0; };
  const auto n = static_cast<std::size_t>(next());
  for (std::size_t i = 0; i < n; ++i) {
    const double t = next();
    samples_.emplace_back(t, next());
  }
  const auto m = static_cast<std::size_t>(next());
  for (std::size_t i = 0; i < m; ++i) {
    CreepLevel l;
    l.length = next();
    l.next = next();
    l.speed = next();
    const auto np = static_cast<std::size_t>(next());
    for (std::size_t p = 0; p < np; ++p) {
      const double t = next(), g = next();
      l.points.push_back({t, g, next()});
    }
    levels_.push_back(l);
  }
}

}  // namespace jamflow::simulation
