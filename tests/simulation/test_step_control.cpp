// The step-size controller (integrator.error_tol, docs/integrator.md): Heun's embedded error
// estimate caps the next step. Checked against an independent computation, a run with a four
// times smaller displacement bound:
//  - at a sheared state whose stiff contacts hold the displacement rule at its stability
//    edge (bench/testdata/states/N500_s1, kn 403.5), the controller brings the trajectory
//    several times closer to that reference;
//  - in a smooth flow (no contacts) it takes the displacement rule's steps.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "jamflow/config/scene.hpp"
#include "jamflow/geometry/lees_edwards.hpp"
#include "jamflow/particles/lfdem_format.hpp"
#include "jamflow/simulation/model_from_scene.hpp"
#include "jamflow/simulation/run.hpp"

using namespace jamflow;

namespace {

struct Result {
  Configuration final;
  long long steps = 0;
};

Result run(const std::string& scene_text, const std::vector<std::string>& overrides, const std::string& name) {
  auto scene = simulation::scene_from_string(scene_text, overrides);
  const std::string dir = (std::filesystem::temp_directory_path() / ("jamflow_test_step_control_" + name)).string();
  std::filesystem::remove_all(dir);
  simulation::RunOptions o;
  o.out_dir = dir;
  o.quiet = true;
  o.petsc_prefix = "";
  EXPECT_EQ(simulation::run_scene(MPI_COMM_SELF, scene, o), simulation::kFinished) << name;
  std::ifstream in(dir + "/summary.json");
  const auto summary = nlohmann::json::parse(in);
  return {read_lfdem_configuration(dir + "/final_configuration.dat"), summary.at("steps").get<long long>()};
}

/// Largest distance between the same particle in two configurations, through the sheared images.
double max_difference(const Configuration& a, const Configuration& b) {
  const LeesEdwards le(a.box, a.strain);
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Vec3 r = le.minimum_image(a.position[i], b.position[i]).r;
    worst = std::max(worst, norm(r));
  }
  return worst;
}

/// A stress-controlled scene: `head` (particles, contacts, solver), then shear and quiet output.
std::string scene(const std::string& head, double stress, double strain) {
  return head + "\n[shear]\ncontrol = \"stress\"\nstress = " + std::to_string(stress) +
         "\nstrain = " + std::to_string(strain) +
         "\n[output]\ndata_interval = 0.001\nsnapshot_interval = 0\ncheckpoint_interval = 0\n";
}

const std::string kStiffState = scene(R"(
[particles]
count = 500
volume_fraction = 0.56
configuration = ")" + std::string(JAMFLOW_SOURCE_DIR) +
                                          R"(/bench/testdata/states/N500_s1/final_configuration.dat"
[contact]
stiffness = "fixed"
kn = 403.53607
[solver]
ksp_rtol = 1e-10
)",
                                      1.0, 0.005);

}  // namespace

TEST(StepControl, ErrorControllerBringsAStiffStateCloserToTheTightStepReference) {
  const Result ref = run(kStiffState, {"integrator.disp_max=2.5e-4", "integrator.error_tol=0"}, "stiff_ref");
  const Result plain = run(kStiffState, {"integrator.error_tol=0"}, "stiff_plain");
  const Result controlled = run(kStiffState, {"integrator.error_tol=1e-4"}, "stiff_controlled");
  const double e_plain = max_difference(plain.final, ref.final);
  const double e_controlled = max_difference(controlled.final, ref.final);
  // When this test was written: 3.1e-3 a plain, 3.7e-4 a controlled (the window-end errors of
  // docs/integrator.md's table are of the same kind, over longer windows).
  EXPECT_LT(e_controlled, e_plain / 3.0) << "plain " << e_plain << ", controlled " << e_controlled;
  EXPECT_LT(e_controlled, 1e-3);
  // The controller pays with shorter steps, but fewer than the reference's.
  EXPECT_GT(controlled.steps, plain.steps);
  EXPECT_LT(controlled.steps, ref.steps);
}

TEST(StepControl, ErrorControllerKeepsTheDisplacementStepsOfASmoothFlow) {
  const std::string smooth = scene(R"(
[particles]
count = 200
volume_fraction = 0.45
configuration = ")" + std::string(JAMFLOW_SOURCE_DIR) +
                                       R"(/data/reference/D3N200VF0.45Bidi1.4_0.5Cubic_1.dat"
)",
                                   5.0, 0.01);
  const Result plain = run(smooth, {"integrator.error_tol=0"}, "smooth_plain");
  const Result controlled = run(smooth, {"integrator.error_tol=1e-4"}, "smooth_controlled");
  EXPECT_EQ(controlled.steps, plain.steps);
}

TEST(StepControl, ImplicitContactsTakeLongerStepsAtTheAccuracyOfTheControlledStep) {
  // integrator.implicit_contacts (docs/integrator.md, "Implicit contact springs"): the stiff
  // normal contact mode no longer holds the controller's step at its stability edge. Against
  // the same tight-step reference, the trajectory stays as close as the explicit controlled
  // one's, in fewer steps.
  const Result ref = run(kStiffState, {"integrator.disp_max=2.5e-4", "integrator.error_tol=0"}, "impl_ref");
  const Result explicit_step = run(kStiffState, {}, "impl_explicit");
  const Result implicit_step = run(kStiffState, {"integrator.implicit_contacts=true"}, "impl_implicit");
  const double e_explicit = max_difference(explicit_step.final, ref.final);
  const double e_implicit = max_difference(implicit_step.final, ref.final);
  EXPECT_LT(e_implicit, 1e-3) << "explicit " << e_explicit << ", implicit " << e_implicit;
  EXPECT_LT(e_implicit, 2.0 * e_explicit + 1e-4) << "explicit " << e_explicit << ", implicit " << e_implicit;
  EXPECT_LT(implicit_step.steps, 0.7 * explicit_step.steps)
      << "explicit " << explicit_step.steps << ", implicit " << implicit_step.steps;
}

TEST(StepControl, WithImplicitContactsTheNormalStiffnessNoLongerSetsTheStep) {
  // Ten times stiffer normal springs (the tangential ones kept at kt = 0.05 x 403.5, whose
  // mode stays explicit): the explicit controlled step shrinks with the normal mode's
  // stability limit; the implicit one keeps its step, set by the motion itself.
  const std::string stiff10 = "contact.kn=4035.3607";
  const std::string kt_fixed = "contact.kt_ratio=0.005";
  const std::string kt_soft = "contact.kt_ratio=0.05";
  const Result explicit_soft = run(kStiffState, {kt_soft}, "kn_explicit_soft");
  const Result explicit_stiff = run(kStiffState, {stiff10, kt_fixed}, "kn_explicit_stiff");
  const Result implicit_soft = run(kStiffState, {"integrator.implicit_contacts=true", kt_soft}, "kn_implicit_soft");
  const Result implicit_stiff = run(kStiffState, {"integrator.implicit_contacts=true", stiff10, kt_fixed},
                                    "kn_implicit_stiff");
  EXPECT_GT(explicit_stiff.steps, 2.0 * explicit_soft.steps) << explicit_soft.steps << " -> " << explicit_stiff.steps;
  EXPECT_LT(implicit_stiff.steps, 1.5 * implicit_soft.steps) << implicit_soft.steps << " -> " << implicit_stiff.steps;
}

TEST(StepControl, ImplicitEulerTakesLongerStepsAtTheAccuracyOfExplicitEuler) {
  // integrator.method = "euler" with implicit_contacts (docs/integrator.md, "Implicit contact
  // springs", Euler): theta is the growth cap, 1.25 x the last step. The stiff normal mode no
  // longer holds the displacement rule at its stability edge: fewer steps, and the trajectory
  // stays as close to the tight Heun reference as explicit Euler's.
  // Strain 0.015 rather than 0.005: the cap starts explicit and grows by 1.25 per step.
  const std::string longer = "shear.strain=0.015";
  const Result ref = run(kStiffState, {longer, "integrator.disp_max=2.5e-4", "integrator.error_tol=0"}, "euler_ref");
  const Result explicit_euler = run(kStiffState, {longer, "integrator.method=euler"}, "euler_explicit");
  const Result implicit_euler =
      run(kStiffState, {longer, "integrator.method=euler", "integrator.implicit_contacts=true"}, "euler_implicit");
  const double e_explicit = max_difference(explicit_euler.final, ref.final);
  const double e_implicit = max_difference(implicit_euler.final, ref.final);
  EXPECT_LT(e_implicit, 2.0 * e_explicit + 1e-4) << "explicit " << e_explicit << ", implicit " << e_implicit;
  EXPECT_LT(implicit_euler.steps, 0.8 * explicit_euler.steps)
      << "explicit " << explicit_euler.steps << ", implicit " << implicit_euler.steps;
}
