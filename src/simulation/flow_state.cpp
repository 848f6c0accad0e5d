#include "jamflow/simulation/flow_state.hpp"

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
}

void FlowStateDetector::record(double time, double strain, double rate) {
  if (!have_initial_) {
    initial_rate_ = std::abs(rate);
    have_initial_ = true;
  }
  last_rate_ = rate;
  last_time_ = time;
  last_strain_ = strain;
  if (samples_.empty() || time - samples_.back().first >= window_ / 20.0) samples_.emplace_back(time, strain);
  // Keep just enough history to span one window.
  while (samples_.size() > 2 && time - samples_[1].first >= window_) samples_.pop_front();
}

std::optional<FlowState> FlowStateDetector::arrested(double frictional_fraction) const {
  if (samples_.empty() || !have_initial_) return std::nullopt;
  // Compare the current state with the newest sample at least one window old.
  const auto& oldest = samples_.front();
  if (last_time_ - oldest.first < window_) return std::nullopt;
  const bool strain_saturated = std::abs(last_strain_ - oldest.second) < c_.rest_strain;
  // The rate must have collapsed: below a fraction of the initial rate, or so small that
  // it could not add rest_strain in a window anyway (so that a saturated run always ends).
  const double rate_limit = std::max(c_.rest_rate_fraction * initial_rate_, c_.rest_strain / window_);
  const bool rate_collapsed = std::abs(last_rate_) < rate_limit;
  if (!(strain_saturated && rate_collapsed)) return std::nullopt;
  if (std::abs(stress_) >= c_.jam_stress && frictional_fraction >= c_.frictional_network_fraction)
    return FlowState::shear_jammed;
  return FlowState::unyielded;
}

std::vector<double> FlowStateDetector::serialise() const {
  std::vector<double> d = {have_initial_ ? 1.0 : 0.0, initial_rate_, last_rate_, last_time_, last_strain_};
  for (const auto& s : samples_) {
    d.push_back(s.first);
    d.push_back(s.second);
  }
  return d;
}

void FlowStateDetector::restore(const std::vector<double>& d) {
  samples_.clear();
  if (d.size() < 5) return;
  have_initial_ = d[0] != 0.0;
  initial_rate_ = d[1];
  last_rate_ = d[2];
  last_time_ = d[3];
  last_strain_ = d[4];
  for (std::size_t k = 5; k + 1 < d.size(); k += 2) samples_.emplace_back(d[k], d[k + 1]);
}

}  // namespace jamflow::simulation
