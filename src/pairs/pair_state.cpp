#include "jamflow/pairs/pair_state.hpp"

#include "jamflow/pairs/kinds.hpp"

#include <map>
#include <stdexcept>
#include <string>

namespace jamflow::pairs {

namespace {

/// Bare coefficients depend only on the two radii: cache the few species pairs.
class CoefficientCache {
 public:
  const interactions::ResistanceCoefficients& get(double ai, double aj) {
    auto key = std::make_pair(ai, aj);
    auto it = cache_.find(key);
    if (it == cache_.end()) it = cache_.emplace(key, interactions::bare_coefficients(ai, aj)).first;
    return it->second;
  }

 private:
  std::map<std::pair<double, double>, interactions::ResistanceCoefficients> cache_;
};

void add6(std::vector<double>& v, std::size_t particle, const Vec3& f, const Vec3& t) {
  double* p = v.data() + 6 * particle;
  p[0] += f.x;
  p[1] += f.y;
  p[2] += f.z;
  p[3] += t.x;
  p[4] += t.y;
  p[5] += t.z;
}

/// Add the pair's force/torque to whichever of its particles are owned.
void add_pair(std::vector<double>& v, const PairState& p, std::size_t n_owned, const interactions::PairForceTorque& f) {
  if (p.i < n_owned) add6(v, p.i, f.fi, f.ti);
  if (p.j < n_owned) add6(v, p.j, f.fj, f.tj);
}

}  // namespace

SymTensor unit_strain_rate() {
  SymTensor e;
  e.xy = 0.5;  // U_inf = rate * y e_x  =>  E = rate/2 (e_x e_y + e_y e_x)
  return e;
}

std::vector<PairState> evaluate_pairs(const LeesEdwards& le, const ParticleStore& s,
                                      const std::vector<neighbour::Pair>& list, const std::vector<char>& in_matrix,
                                      const InteractionModel& m) {
  CoefficientCache bare;
  const interactions::GapFactors dashpot = interactions::dashpot_factors(m.contact, m.lubrication);
  std::vector<PairState> out;
  out.resize(list.size());
  for (std::size_t k = 0; k < list.size(); ++k) {
    PairState& p = out[k];
    p.i = list[k].i;
    p.j = list[k].j;
    const double ai = s.radius[p.i], aj = s.radius[p.j];
    const Separation sep = le.minimum_image(s.position[p.i], s.position[p.j]);
    p.r = sep.r;
    p.y_image = sep.y_image;
    p.dist = norm(p.r);
    p.n = p.r / p.dist;
    p.h = 2.0 * p.dist / (ai + aj) - 2.0;
    p.gap = p.dist - ai - aj;
    p.contact = p.h <= 0.0;
    p.lubricated = m.lubrication != interactions::LubricationModel::none && !p.contact &&
                   p.dist < m.lubrication_range(ai, aj);
    if (p.lubricated || p.contact) {
      if (!in_matrix[k])
        throw std::logic_error("pairs: pair (" + std::to_string(s.gid[p.i]) + "," + std::to_string(s.gid[p.j]) +
                               ") became active outside the matrix structure; the rebuild criterion failed");
      // Lubrication: regularised 1/(h+delta), log(1/(h+delta)) (docs/method.md section 2.1); contact: the
      // dashpot with the same tensorial structure and constant factors (docs/method.md section 3.3).
      const auto factors = p.contact ? dashpot : interactions::lubrication_factors(p.h, m.regularisation);
      p.coef = interactions::scale(bare.get(ai, aj), factors);
      // At contact the dashpot always has the full (tangential) structure.
      p.resistance_model = p.contact ? interactions::LubricationModel::tangential : m.lubrication;
    }
  }
  return out;
}

void add_implicit_spring_share(std::vector<PairState>& pairs, const InteractionModel& m, double theta) {
  if (!(theta > 0.0)) return;
  // c_n = 4 kn tau_n makes XA11 = kn tau_n for two unit spheres (contact.cpp), so 4 kn theta
  // adds kn theta, the spring's linearisation abar kn theta at abar = 1.
  const double normal = 1.0 + 4.0 * m.contact.kn * theta / interactions::dashpot_factors(m.contact, m.lubrication).x;
  for (PairState& p : pairs)
    if (p.contact) p.coef = interactions::scale(p.coef, {normal, 1.0});
}

std::vector<char> matrix_pairs(const LeesEdwards& le, const ParticleStore& s, const std::vector<neighbour::Pair>& list,
                               const InteractionModel& m, double skin) {
  std::vector<char> in(list.size(), 0);
  for (std::size_t k = 0; k < list.size(); ++k) {
    const double ai = s.radius[list[k].i], aj = s.radius[list[k].j];
    const double d = norm(le.minimum_image(s.position[list[k].i], s.position[list[k].j]).r);
    in[k] = d < m.lubrication_range(ai, aj) + skin ? 1 : 0;
  }
  return in;
}

AffinePair unit_affine(const PairState& p) {
  return {LeesEdwards::affine_relative_velocity(p.r, 1.0), LeesEdwards::affine_angular_velocity(1.0)};
}

const std::vector<double>& ForceTerms::of(std::string_view name) const { return forces.at(index_of(names, name)); }

ForceTerms evaluate_forces(const ParticleStore& s, const std::vector<PairState>& pairs, const ContactBook& contacts,
                           const InteractionModel& m) {
  const std::size_t n6 = 6 * s.n_owned;
  ForceTerms f;
  f.flow.assign(n6, 0.0);
  f.names = contribution_names(m);
  f.forces.resize(f.names.size());
  f.stress.resize(f.names.size());
  const std::vector<std::size_t> contribution = contribution_of_kinds(m);
  for (std::size_t k = 0; k < m.forces.size(); ++k)
    if (m.forces[k]->present(m)) f.forces[contribution[k]].assign(n6, 0.0);
  const SymTensor e = unit_strain_rate();
  for (const PairState& p : pairs) {
    if (p.lubricated) add_pair(f.flow, p, s.n_owned, interactions::flow_driven(p.coef, p.n, e, m.lubrication));
    if (p.contact) {
      // The dashpot resists the FULL relative motion; its affine part is a rate-1 force
      // (docs/method.md section 3.3), evaluated with the full blocks (translation-invariant: A11 = -A12),
      // the rows of the owned particles only.
      const AffinePair aff = unit_affine(p);
      add_pair(f.flow, p, s.n_owned,
               interactions::resistive_forces(p.blocks(p.owned_rows(s.n_owned)), Vec3{}, aff.omega, aff.du, aff.omega));
    }
  }
  // The rate-independent kinds: forces on owned particles, stresslets of the pairs counted here.
  visit_pair_forces(s, pairs, contacts, m,
                    [&](std::size_t k, const PairState& p, const interactions::PairForceTorque& force) {
                      const std::size_t c = contribution[k];
                      add_pair(f.forces[c], p, s.n_owned, force);
                      if (p.counted_here(s.n_owned)) f.stress[c] += m.forces[k]->stresslet(p, force);
                    });
  return f;
}

Vec3 contact_surface_velocity(const PairState& p, const ParticleStore& s, const std::vector<Vec3>& u,
                              const std::vector<Vec3>& w, double rate) {
  // Total velocities: the relative affine velocity rate * r_y e_x includes the
  // Lees-Edwards jump for image pairs; Omega_inf is common to both.
  const Vec3 dv = u[p.j] - u[p.i] + LeesEdwards::affine_relative_velocity(p.r, rate);
  const Vec3 omega_inf = LeesEdwards::affine_angular_velocity(rate);
  const Vec3 vs = interactions::relative_surface_velocity(dv, w[p.i] + omega_inf, w[p.j] + omega_inf, s.radius[p.i],
                                                          s.radius[p.j], p.n);
  return interactions::project_onto_tangent_plane(vs, p.n);
}

void update_contacts(const std::vector<PairState>& now, const ParticleStore& s, const std::vector<Vec3>& n_old,
                     const std::vector<Vec3>& v_surface, double dt, const ContactBook& previous, ContactBook& contacts,
                     const InteractionModel& m) {
  for (std::size_t k = 0; k < now.size(); ++k) {
    const PairState& p = now[k];
    const PairKey key{s.gid[p.i], s.gid[p.j]};
    if (!p.contact) {
      contacts.erase(key);
      continue;
    }
    const interactions::ContactHistory* before = previous.find(key);
    if (!before) {
      contacts.set(key, interactions::start_contact(m.contact));  // docs/method.md section 3.1: new contact
      continue;
    }
    // Integrate with the surface velocity already reduced to the tangent plane of n_old,
    // then project onto the new plane and apply the Coulomb law (docs/method.md sections 3.2, 3.4).
    contacts.set(key, interactions::advance_contact(*before, v_surface[k], Vec3{}, Vec3{}, s.radius[p.i], s.radius[p.j],
                                                    n_old[k], p.n, p.h, dt, m.contact));
  }
}

}  // namespace jamflow::pairs
