// Contact history update and dashpot factors (docs/method.md sections 3.2-3.4).
#include "jamflow/interactions/contact.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace jamflow::interactions {

namespace {
void require(bool ok, const char* field, const char* range, double value) {
  if (!ok) {
    throw std::invalid_argument(std::string("ContactParams.") + field + " must be " + range + " (got " +
                                std::to_string(value) + ")");
  }
}
}  // namespace

void validate(const ContactParams& p) {
  require(p.kn > 0.0, "kn", "> 0", p.kn);
  require(p.kt >= 0.0, "kt", ">= 0", p.kt);
  require(p.mu >= 0.0, "mu", ">= 0", p.mu);
  require(p.delta > 0.0, "delta", "> 0", p.delta);
}

void apply_coulomb_law(ContactHistory& history, double normal_force, double ai, double aj, const ContactParams& p) {
  if (p.mu <= 0.0) {  // frictionless: no tangential spring at all
    history.xi_t = Vec3{};
    history.state = ContactState::frictionless;
    return;
  }
  const double kt_hat = tangential_stiffness(ai, aj, p.kt);
  const double limit = p.mu * std::fmax(normal_force, 0.0);  // only compression carries friction
  const double ft = kt_hat * norm(history.xi_t);
  if (ft > limit) {
    // Return mapping: keep the direction, put |F_t| on the cone (docs/method.md section 3.4).
    history.xi_t *= (ft > 0.0 ? limit / ft : 0.0);
    history.state = ContactState::sliding;
  } else {
    history.state = ContactState::sticking;
  }
}

ContactHistory advance_contact(const ContactHistory& previous, const Vec3& dv, const Vec3& omega_i, const Vec3& omega_j,
                               double ai, double aj, const Vec3& n_old, const Vec3& n_new, double h_new, double dt,
                               const ContactParams& p) {
  ContactHistory next = previous;
  next.xi_t = integrate_stretch(previous.xi_t, dv, omega_i, omega_j, ai, aj, n_old, dt);
  next.xi_t = project_onto_tangent_plane(next.xi_t, n_new);
  apply_coulomb_law(next, normal_spring_force(ai, aj, h_new, p.kn), ai, aj, p);
  return next;
}

GapFactors dashpot_factors(const ContactParams& p, LubricationModel model) {
  // Normal: 4 kn tau_n, so that XA11 = kn tau_n for two unit spheres (docs/method.md section 3.3).
  const double cn = p.relaxation_time_n > 0.0 ? 4.0 * p.kn * p.relaxation_time_n : 1.0 / p.delta;
  double ct = 0.0;
  if (p.mu > 0.0 || model == LubricationModel::tangential) {
    // Default: continue the log lubrication at contact; no negative log (as L2 of docs/method.md section 2.1).
    ct = p.relaxation_time_t > 0.0 ? 6.0 * p.kt * p.relaxation_time_t : std::fmax(std::log(1.0 / p.delta), 0.0);
  }
  return {cn, ct};
}

}  // namespace jamflow::interactions
