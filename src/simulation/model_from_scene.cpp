// Scene -> module options (include/jamflow/simulation/model_from_scene.hpp).
#include "jamflow/simulation/model_from_scene.hpp"

#include <cmath>
#include <stdexcept>

#include "jamflow/pairs/kinds.hpp"

namespace jamflow::simulation {
namespace {

pairs::ForceKinds kinds_with(const pairs::ForceKinds& extra) {
  pairs::ForceKinds kinds = pairs::standard_force_kinds();
  kinds.insert(kinds.end(), extra.begin(), extra.end());
  return kinds;
}

config::DeclaredKey declared_key(const pairs::KindParameter& p) {
  using T = pairs::KindParameter::Type;
  using D = config::DeclaredKey::Type;
  D type = D::real;
  switch (p.type) {
    case T::real: type = D::real; break;
    case T::boolean: type = D::boolean; break;
    case T::integer: type = D::integer; break;
    case T::choice: type = D::choice; break;
  }
  return {p.key, type, p.default_value, p.allowed, p.meaning(), p.choices};
}

/// The contact kind of the standard list (its declarations: ContactSprings::parameters).
const pairs::ForceKind& contact_kind() {
  static const pairs::ForceKinds kinds = pairs::standard_force_kinds();
  for (const auto& k : kinds)
    if (k->name() == "contact") return *k;
  throw std::logic_error("simulation: no standard force kind named 'contact'");
}

/// LF_DEM allows stiffnesses in stress units ("kn = ...s") only under stress control
/// (docs/method.md section 1): under rate control there is no imposed stress to scale by.
void check_contact(const config::Scene& s) {
  if (contact_settings(s).stiffness == ContactStiffness::stress && s.shear.control != config::ShearControl::stress)
    throw config::SceneError(
        "scene: contact.stiffness: \"stress\" needs shear.control = \"stress\"; allowed: \"adaptive\", \"fixed\" "
        "under rate control");
}

/// Each kind's parameters, from its scene section or its default, then its configure().
void configure_kinds(const config::Scene& s, pairs::InteractionModel& m) {
  for (const auto& kind : m.forces) {
    const auto parameters = kind->parameters();
    if (parameters.empty()) continue;
    for (const auto& p : parameters) {
      const std::string name = kind->name() + "." + p.key;
      const auto it = s.declared.values.find(name);
      m.parameters[name] = it != s.declared.values.end() ? it->second : p.default_value;
    }
    kind->configure(m);
  }
}

}  // namespace

config::SceneSchema scene_schema(const pairs::ForceKinds& extra) {
  config::SceneSchema schema;
  for (const auto& kind : kinds_with(extra)) {
    const auto parameters = kind->parameters();
    if (parameters.empty()) continue;
    for (const auto& section : schema)
      if (section.name == kind->name())
        throw std::logic_error("scene schema: two force kinds declare the section [" + kind->name() + "]");
    config::DeclaredSection section{kind->name(), {}};
    for (const auto& p : parameters) section.keys.push_back(declared_key(p));
    if (kind->name() == "contact") section.check = check_contact;
    schema.push_back(std::move(section));
  }
  return schema;
}

config::Scene load_scene(const std::string& path, const std::vector<std::string>& overrides,
                         const pairs::ForceKinds& extra) {
  return config::load_scene(path, overrides, scene_schema(extra));
}

config::Scene scene_from_string(const std::string& toml_text, const std::vector<std::string>& overrides,
                                const std::string& base_dir, const pairs::ForceKinds& extra) {
  return config::scene_from_string(toml_text, overrides, base_dir, scene_schema(extra));
}

pairs::InteractionModel model_from_scene(const config::Scene& s, const pairs::ForceKinds& extra) {
  pairs::InteractionModel m;
  m.forces = kinds_with(extra);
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
  configure_kinds(s, m);  // contact: mu, kt_ratio, relaxation time (before kt = kt_ratio kn below)
  m.contact.delta = s.lubrication.regularisation;
  m.set_normal_stiffness(initial_normal_stiffness(s));
  return m;
}

std::string to_string(ContactStiffness v) {
  switch (v) {
    case ContactStiffness::adaptive: return "adaptive";
    case ContactStiffness::fixed: return "fixed";
    case ContactStiffness::stress: return "stress";
  }
  return "?";
}

ContactSettings contact_settings(const config::Scene& s) {
  const auto parameters = contact_kind().parameters();
  auto declaration = [&](const std::string& key) -> const pairs::KindParameter& {
    for (const auto& p : parameters)
      if (p.key == key) return p;
    throw std::logic_error("simulation: the contact kind declares no parameter '" + key + "'");
  };
  auto value = [&](const std::string& key) {
    const auto it = s.declared.values.find("contact." + key);
    return it != s.declared.values.end() ? it->second : declaration(key).default_value;
  };
  ContactSettings c;
  c.friction = value("friction");
  // The choice is held as the index of its name (pairs::KindParameter); the names decide.
  const auto& names = declaration("stiffness").choices;
  const double index = value("stiffness");
  const std::string name = index >= 0.0 && index < static_cast<double>(names.size())
                               ? names[static_cast<std::size_t>(index)]
                               : std::string("?");
  if (name == to_string(ContactStiffness::adaptive))
    c.stiffness = ContactStiffness::adaptive;
  else if (name == to_string(ContactStiffness::fixed))
    c.stiffness = ContactStiffness::fixed;
  else if (name == to_string(ContactStiffness::stress))
    c.stiffness = ContactStiffness::stress;
  else
    throw std::logic_error("simulation: contact.stiffness '" + name + "' is not a known stiffness control");
  c.kn = value("kn");
  c.kn_per_stress = value("kn_per_stress");
  c.kt_ratio = value("kt_ratio");
  c.overlap_target = value("overlap_target");
  c.relaxation_time = value("relaxation_time");
  c.adapt_steps = static_cast<int>(value("adapt_steps"));
  return c;
}

double initial_normal_stiffness(const config::Scene& scene) {
  // LF_DEM "kn = Xs": a spring constant proportional to the imposed stress
  // (docs/method.md section 1, "A force in s units is multiplied by |sigma_target|").
  const ContactSettings c = contact_settings(scene);
  if (c.stiffness == ContactStiffness::stress) return c.kn_per_stress * std::abs(scene.shear.stress.value_or(0.0));
  return c.kn;
}

dynamics::StepSettings step_settings(const config::Scene& s) {
  dynamics::StepSettings st;
  st.method = s.integrator.method == config::IntegratorMethod::heun ? dynamics::StepMethod::heun
                                                                    : dynamics::StepMethod::euler;
  st.disp_max = s.integrator.disp_max;
  st.error_tol = s.integrator.error_tol;
  st.max_dt = s.integrator.max_dt;
  st.matrix_margin = s.neighbour.matrix_margin;
  st.implicit_contacts = s.integrator.implicit_contacts;
  return st;
}

}  // namespace jamflow::simulation
