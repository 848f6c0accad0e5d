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

void FlowStateDetector::record(double time, double strain, double rate) {
  if (!have_initial_) {
    initial_rate_ = std::abs(rate);
    first_time_ = time;
    have_initial_ = true;
  }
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

std::optional<FlowState> FlowStateDetector::arrested(double frictional_fraction) const {
  if (samples_.empty() || !have_initial_) return std::nullopt;
  // Compare the current state with the state one window ago.
  if (last_time_ - samples_.front().first < window_) return std::nullopt;
  const bool strain_saturated = std::abs(last_strain_ - strain_at(last_time_ - window_)) < c_.rest_strain;
  // The rate must have collapsed: below a fraction of the initial rate, or so small that
  // it could not add rest_strain in a window anyway (so that a saturated run always ends).
  const double rate_limit = std::max(c_.rest_rate_fraction * initial_rate_, c_.rest_strain / window_);
  const bool rate_collapsed = recent_rate() < rate_limit;
  if (!(strain_saturated && rate_collapsed) && !strain_saturating()) return std::nullopt;
  // Without attraction there is no yield stress: any arrest is jamming.
  if (!c_.attraction) return FlowState::shear_jammed;
  if (std::abs(stress_) >= c_.jam_stress && frictional_fraction >= c_.frictional_network_fraction)
    return FlowState::shear_jammed;
  return FlowState::unyielded;
}

std::vector<double> FlowStateDetector::serialise() const {
  std::vector<double> d = {have_initial_ ? 1.0 : 0.0, initial_rate_, last_rate_, last_time_, last_strain_, first_time_};
  for (const auto& s : samples_) {
    d.push_back(s.first);
    d.push_back(s.second);
  }
  return d;
}

void FlowStateDetector::restore(const std::vector<double>& d) {
  samples_.clear();
  if (d.size() < 6) return;
  have_initial_ = d[0] != 0.0;
  initial_rate_ = d[1];
  last_rate_ = d[2];
  last_time_ = d[3];
  last_strain_ = d[4];
  first_time_ = d[5];
  for (std::size_t k = 6; k + 1 < d.size(); k += 2) samples_.emplace_back(d[k], d[k + 1]);
}

}  // namespace jamflow::simulation
