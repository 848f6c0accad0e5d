#include "jamflow/pairs/interaction_model.hpp"

#include <algorithm>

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

void InteractionModel::set_normal_stiffness(double kn) {
  contact.kn = kn;
  contact.kt = kt_ratio * kn;
}

InteractionModel InteractionModel::from_scene(const config::Scene& s) {
  InteractionModel m;
  using LM = interactions::LubricationModel;
  switch (s.lubrication.model) {
    case config::LubricationModel::tangential: m.lubrication = LM::tangential; break;
    case config::LubricationModel::normal: m.lubrication = LM::normal; break;
    case config::LubricationModel::none: m.lubrication = LM::none; break;
  }
  m.regularisation = s.lubrication.regularisation;
  m.max_gap = s.lubrication.max_gap;
  m.drag = s.lubrication.drag;
  m.rotational = s.lubrication.rotational_stresslet == config::RotationalStresslet::lfdem
                     ? interactions::RotationalStresslet::lfdem_ym
                     : interactions::RotationalStresslet::jeffrey_yh;
  m.kt_ratio = s.contact.kt_ratio;
  m.contact.mu = s.contact.friction;
  m.contact.relaxation_time_n = s.contact.relaxation_time;
  m.contact.delta = s.lubrication.regularisation;
  m.set_normal_stiffness(config::initial_normal_stiffness(s));
  m.repulsion = s.repulsion.enabled;
  m.debye_length = s.repulsion.debye_length;
  m.attraction.contact_force = s.attraction.contact_force;
  m.attraction.smoothing = s.attraction.smoothing;
  m.attraction.cutoff = s.attraction.cutoff;
  return m;
}

}  // namespace jamflow::pairs
