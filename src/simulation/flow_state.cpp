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

FlowStateDetector::FlowStateDetector(FlowStateCriteria c, double stress) : c_(c), stress_(stress) {}

void FlowStateDetector::record(double time, double strain, double rate) {
  if (!have_initial_) {
    initial_rate_ = std::abs(rate);
    have_initial_ = true;
  }
  last_rate_ = rate;
  if (samples_.empty() || time - samples_.back().first >= c_.rest_time / 20.0) samples_.emplace_back(time, strain);
  // Keep just enough history to span one window.
  while (samples_.size() > 2 && time - samples_[1].first >= c_.rest_time) samples_.pop_front();
}

std::optional<FlowState> FlowStateDetector::arrested(double frictional_fraction) const {
  if (samples_.size() < 2 || !have_initial_) return std::nullopt;
  const auto& oldest = samples_.front();
  const auto& newest = samples_.back();
  if (newest.first - oldest.first < c_.rest_time) return std::nullopt;
  const bool strain_saturated = std::abs(newest.second - oldest.second) < c_.rest_strain;
  const bool rate_collapsed = std::abs(last_rate_) < c_.rest_rate_fraction * initial_rate_;
  if (!(strain_saturated && rate_collapsed)) return std::nullopt;
  if (std::abs(stress_) >= c_.jam_stress && frictional_fraction >= c_.frictional_network_fraction)
    return FlowState::shear_jammed;
  return FlowState::unyielded;
}

std::vector<double> FlowStateDetector::serialise() const {
  std::vector<double> d = {have_initial_ ? 1.0 : 0.0, initial_rate_, last_rate_};
  for (const auto& s : samples_) {
    d.push_back(s.first);
    d.push_back(s.second);
  }
  return d;
}

void FlowStateDetector::restore(const std::vector<double>& d) {
  samples_.clear();
  if (d.size() < 3) return;
  have_initial_ = d[0] != 0.0;
  initial_rate_ = d[1];
  last_rate_ = d[2];
  for (std::size_t k = 3; k + 1 < d.size(); k += 2) samples_.emplace_back(d[k], d[k + 1]);
}

}  // namespace jamflow::simulation
