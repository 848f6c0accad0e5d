// Scene -> module options (include/jamflow/simulation/model_from_scene.hpp).
#include "jamflow/simulation/model_from_scene.hpp"

namespace jamflow::simulation {

pairs::InteractionModel model_from_scene(const config::Scene& s) {
  pairs::InteractionModel m;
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
