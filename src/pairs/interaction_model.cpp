#include "jamflow/pairs/interaction_model.hpp"

#include <algorithm>
#include <stdexcept>

#include "jamflow/pairs/kinds.hpp"

namespace jamflow::pairs {

double InteractionModel::lubrication_range(double ai, double aj) const {
  // reduced gap h = 2r/(a_i+a_j) - 2 < h_cut  <=>  r < (a_i+a_j)(1 + h_cut/2)   (docs/method.md section 2.1)
  return 0.5 * (ai + aj) * (2.0 + interactions::lubrication_cutoff_gap(ai, aj, max_gap));
}

double InteractionModel::attraction_range(double ai, double aj) const {
  // surface gap < cutoff * abar_h  (docs/interactions.md)
  return ai + aj + attraction.cutoff * interactions::harmonic_mean_radius(ai, aj);
}

double InteractionModel::pair_range(double ai, double aj) const {
  double r = lubrication_range(ai, aj);
  for (const auto& k : forces)
    if (k->present(*this)) r = std::max(r, k->range(*this, ai, aj));
  return r;
}

double InteractionModel::parameter(const std::string& name) const {
  const auto it = parameters.find(name);
  if (it == parameters.end()) throw std::logic_error("pairs: no force-kind parameter '" + name + "'");
  return it->second;
}

void InteractionModel::set_normal_stiffness(double kn) {
  contact.kn = kn;
  contact.kt = kt_ratio * kn;
}

}  // namespace jamflow::pairs
