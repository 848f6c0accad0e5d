// Scene -> module options (include/jamflow/simulation/model_from_scene.hpp).
#include "jamflow/simulation/model_from_scene.hpp"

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
  return {p.key, p.type == T::boolean ? D::boolean : D::real, p.default_value, p.allowed, p.meaning()};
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
  m.kt_ratio = s.contact.kt_ratio;
  m.contact.mu = s.contact.friction;
  m.contact.relaxation_time_n = s.contact.relaxation_time;
  m.contact.delta = s.lubrication.regularisation;
  m.set_normal_stiffness(config::initial_normal_stiffness(s));
  configure_kinds(s, m);
  return m;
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
