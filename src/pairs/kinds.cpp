// The standard force kinds and the generic pair loop (pairs/kinds.hpp, docs/interactions.md).
#include "jamflow/pairs/kinds.hpp"

#include <stdexcept>

namespace jamflow::pairs {

double ForceKind::normal_force(const PairState&, const interactions::PairForceTorque& f) const { return norm(f.fi); }

namespace {

/// Contact springs, normal and Coulomb tangential (docs/method.md sections 3.2, 3.4), on
/// touching pairs (h <= 0). Snapshot normal force: the compressive normal part, -F_i.n.
/// Its section [contact] also holds the keys read outside the kernel: the normal dashpot's
/// relaxation time (InteractionModel::contact, read by the resistance assembly) and the
/// stiffness control (stiffness, kn, kn_per_stress, overlap_target, adapt_steps), which
/// simulation reads through simulation::contact_settings (the run sets and adapts kn).
class ContactSprings final : public ForceKind {
 public:
  std::string name() const override { return "contact"; }
  double range(const InteractionModel&, double ai, double aj) const override { return ai + aj; }
  bool acts(const PairState& p, double, double, const InteractionModel&) const override { return p.contact; }
  interactions::PairForceTorque force(const PairState& p, const ParticleStore& s, const ContactBook& contacts,
                                      const InteractionModel& m) const override {
    const interactions::ContactHistory* h = contacts.find({s.gid[p.i], s.gid[p.j]});
    if (!h)
      throw std::logic_error("pairs: contact without history for pair (" + std::to_string(s.gid[p.i]) + "," +
                             std::to_string(s.gid[p.j]) + ")");
    return interactions::spring_forces(s.radius[p.i], s.radius[p.j], p.h, p.n, *h, m.contact);
  }
  double normal_force(const PairState& p, const interactions::PairForceTorque& f) const override {
    return -dot(f.fi, p.n);
  }
  std::vector<KindParameter> parameters() const override {
    using T = KindParameter::Type;
    return {{"friction", T::real, 1.0, "[0, 10]", "Coulomb friction coefficient mu (dimensionless)", ""},
            {"stiffness",
             T::choice,
             0.0,
             "",
             "how kn is set: adapted to keep the largest overlap near `overlap_target`, fixed at `kn`, or "
             "`kn_per_stress * abs(shear.stress)` (stress control only)",
             "",
             {"adaptive", "fixed", "stress"}},
            {"kn", T::real, 1e4, "(0, 1e9]",
             "normal spring constant in F0/a: the fixed value, or the initial value for adaptive", ""},
            {"kn_per_stress", T::real, 1000.0, "> 0",
             "kn per unit imposed stress, in (F0/a)/sigma0, for stiffness = \"stress\" (LF_DEM \"kn = Xs\" is "
             "kn_per_stress = X/(6 pi))",
             ""},
            {"kt_ratio", T::real, 0.5, "[0, 10]", "tangential/normal spring constant kt/kn", ""},
            {"overlap_target", T::real, 0.03, "(0, 0.2]", "target largest overlap for adaptive stiffness", "a"},
            {"relaxation_time", T::real, 1e-3, "> 0", "normal dashpot relaxation time tau_n", "6 pi eta0 a^2/F0"},
            {"adapt_steps", T::integer, 1000.0, "[1, 1000000000]",
             "adaptive stiffness: kn also adapts after this many steps without an output row, so that a creeping or "
             "arresting run, whose rows are rare, does not keep a stiffness that holds dt far too small "
             "(docs/flow-states.md, \"Contact stiffness\")",
             ""}};
  }
  /// The kernel's values; kn (kt = kt_ratio kn) is set afterwards by the stiffness control.
  void configure(InteractionModel& m) const override {
    m.contact.mu = m.parameter("contact.friction");
    m.kt_ratio = m.parameter("contact.kt_ratio");
    m.contact.relaxation_time_n = m.parameter("contact.relaxation_time");
  }
};

/// Electrostatic repulsion (docs/method.md section 4.1) within the lubrication range.
class Repulsion final : public ForceKind {
 public:
  std::string name() const override { return "repulsion"; }
  bool present(const InteractionModel& m) const override { return m.repulsion; }
  double range(const InteractionModel& m, double ai, double aj) const override { return m.lubrication_range(ai, aj); }
  bool acts(const PairState& p, double ai, double aj, const InteractionModel& m) const override {
    return p.dist < m.lubrication_range(ai, aj);
  }
  interactions::PairForceTorque force(const PairState& p, const ParticleStore& s, const ContactBook&,
                                      const InteractionModel& m) const override {
    const Vec3 fi = interactions::repulsion_force_on_i(s.radius[p.i], s.radius[p.j], p.gap, m.debye_length, p.n);
    return {fi, Vec3{}, -fi, Vec3{}};
  }
  std::vector<KindParameter> parameters() const override {
    using T = KindParameter::Type;
    return {{"debye_length", T::real, 0.02, "(0, 1]", "screening length lambda of F_R = F0 a_red exp(-delta/lambda)",
             "a"},
            {"enabled", T::boolean, 1.0, "", "whether the electrostatic repulsion acts", ""}};
  }
  void configure(InteractionModel& m) const override {
    m.debye_length = m.parameter("repulsion.debye_length");
    m.repulsion = m.parameter("repulsion.enabled") != 0.0;
  }
};

/// Van der Waals attraction (docs/interactions.md section 4): acts below the cut-off surface
/// gap cutoff * abar_h, the kernel's own test (it is zero beyond).
class Attraction final : public ForceKind {
 public:
  std::string name() const override { return "attraction"; }
  bool present(const InteractionModel& m) const override { return m.has_attraction(); }
  double range(const InteractionModel& m, double ai, double aj) const override { return m.attraction_range(ai, aj); }
  bool acts(const PairState& p, double ai, double aj, const InteractionModel& m) const override {
    return p.gap < m.attraction.cutoff * interactions::harmonic_mean_radius(ai, aj);
  }
  interactions::PairForceTorque force(const PairState& p, const ParticleStore& s, const ContactBook&,
                                      const InteractionModel& m) const override {
    const Vec3 fi = interactions::attraction_force_on_i(s.radius[p.i], s.radius[p.j], p.gap, m.attraction, p.n);
    return {fi, Vec3{}, -fi, Vec3{}};
  }
  std::vector<KindParameter> parameters() const override {
    using T = KindParameter::Type;
    return {{"contact_force", T::real, 0.0, "[0, 100]", "attractive force at contact F_A (0 = no attraction)", "F0"},
            {"smoothing", T::real, 0.1, "(0, 10]", "regularisation H of F_A(h) = A abar_h / (12 (h^2 + H^2))",
             "units of abar_h, the harmonic mean radius (docs/method.md section 4.2)"},
            {"cutoff", T::real, 1.0, "(0, 10]", "surface-gap cut-off of the attraction",
             "units of abar_h (docs/method.md section 4.2)"}};
  }
  void configure(InteractionModel& m) const override {
    m.attraction.contact_force = m.parameter("attraction.contact_force");
    m.attraction.smoothing = m.parameter("attraction.smoothing");
    m.attraction.cutoff = m.parameter("attraction.cutoff");
  }
};

}  // namespace

ForceKinds standard_force_kinds() {
  return {std::make_shared<const ContactSprings>(), std::make_shared<const Repulsion>(),
          std::make_shared<const Attraction>()};
}

std::vector<std::string> contribution_names(const InteractionModel& m) {
  std::vector<std::string> names;
  auto add = [&](std::string_view n) {
    for (const auto& x : names)
      if (x == n) return;
    names.emplace_back(n);
  };
  add(kLubrication.contribution);
  add(kDashpot.contribution);
  for (const auto& k : m.forces) {
    // The hydrodynamic contribution has no forces of its own (the breakdown skips it).
    if (k->name() == kLubrication.contribution)
      throw std::logic_error("pairs: a force kind may not be named '" + k->name() + "'");
    add(k->name());
  }
  return names;
}

std::size_t index_of(const std::vector<std::string>& names, std::string_view name) {
  for (std::size_t c = 0; c < names.size(); ++c)
    if (names[c] == name) return c;
  throw std::logic_error("pairs: no stress contribution named '" + std::string(name) + "'");
}

std::vector<std::size_t> contribution_of_kinds(const InteractionModel& m) {
  const auto names = contribution_names(m);
  std::vector<std::size_t> out;
  for (const auto& k : m.forces) out.push_back(index_of(names, k->name()));
  return out;
}

void visit_pair_forces(
    const ParticleStore& s, const std::vector<PairState>& pairs, const ContactBook& contacts, const InteractionModel& m,
    const std::function<void(std::size_t, const PairState&, const interactions::PairForceTorque&)>& visit) {
  std::vector<std::size_t> present;
  for (std::size_t k = 0; k < m.forces.size(); ++k)
    if (m.forces[k]->present(m)) present.push_back(k);
  for (const PairState& p : pairs) {
    const double ai = s.radius[p.i], aj = s.radius[p.j];
    for (std::size_t k : present) {
      const ForceKind& kind = *m.forces[k];
      if (kind.acts(p, ai, aj, m)) visit(k, p, kind.force(p, s, contacts, m));
    }
  }
}

}  // namespace jamflow::pairs
