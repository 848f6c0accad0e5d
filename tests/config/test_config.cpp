// Scene parsing: defaults against the specification (docs/scene-keys.md and the brief),
// overrides, round trips, the one-line error messages, and the doc table against the parser.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "jamflow/config/scene.hpp"
#include "jamflow/simulation/model_from_scene.hpp"

namespace fs = std::filesystem;
using namespace jamflow::config;
namespace simulation = jamflow::simulation;

namespace {

const fs::path kSource = JAMFLOW_SOURCE_DIR;
const fs::path kFixtures = kSource / "tests" / "fixtures" / "scenes";
const double kPi = 3.14159265358979323846;

/// The scenes a run reads: config's sections and the force kinds' (simulation::scene_schema).
Scene parse(const std::string& text, const std::vector<std::string>& overrides = {}, const std::string& base = ".") {
  return simulation::scene_from_string(text, overrides, base);
}
Scene load(const std::string& path, const std::vector<std::string>& overrides = {}) {
  return simulation::load_scene(path, overrides);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const SceneError& e) {
    return e.what();
  }
  return "<no SceneError thrown>";
}

std::string error_of_text(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return error_of([&] { parse(text, overrides); });
}

std::string normal_path(const fs::path& p) { return fs::absolute(p).lexically_normal().string(); }

}  // namespace

// ------------------------------------------------------------------------------------------
// Defaults: the values of the specification, written out here independently of the parser.
// ------------------------------------------------------------------------------------------

TEST(SceneDefaults, EveryKeyHasTheSpecifiedDefault) {
  const Scene s = parse("[shear]\nstress = 5\n");
  EXPECT_EQ(s.particles.count, 500);
  EXPECT_DOUBLE_EQ(s.particles.volume_fraction, 0.56);
  EXPECT_DOUBLE_EQ(s.particles.size_ratio, 1.4);
  EXPECT_DOUBLE_EQ(s.particles.small_volume_share, 0.5);
  EXPECT_EQ(s.particles.seed, 1u);
  EXPECT_EQ(s.particles.configuration, "");
  const simulation::ContactSettings contact = simulation::contact_settings(s);
  EXPECT_DOUBLE_EQ(contact.friction, 1.0);
  EXPECT_EQ(contact.stiffness, simulation::ContactStiffness::adaptive);
  EXPECT_DOUBLE_EQ(contact.kn, 1e4);
  EXPECT_DOUBLE_EQ(contact.kn_per_stress, 1000.0);
  EXPECT_DOUBLE_EQ(contact.kt_ratio, 0.5);
  EXPECT_DOUBLE_EQ(contact.overlap_target, 0.03);
  EXPECT_DOUBLE_EQ(contact.relaxation_time, 1e-3);
  EXPECT_EQ(contact.adapt_steps, 1000);
  EXPECT_EQ(s.declared.at("contact.stiffness"), 0.0);  // a choice is held as its index
  EXPECT_DOUBLE_EQ(s.declared.at("repulsion.debye_length"), 0.02);
  EXPECT_EQ(s.declared.at("repulsion.enabled"), 1.0);
  EXPECT_DOUBLE_EQ(s.declared.at("attraction.contact_force"), 0.0);
  EXPECT_DOUBLE_EQ(s.declared.at("attraction.smoothing"), 0.1);
  EXPECT_DOUBLE_EQ(s.declared.at("attraction.cutoff"), 1.0);
  EXPECT_EQ(s.lubrication.model, LubricationModel::tangential);
  EXPECT_DOUBLE_EQ(s.lubrication.regularisation, 1e-3);
  EXPECT_DOUBLE_EQ(s.lubrication.max_gap, 0.5);
  EXPECT_DOUBLE_EQ(s.lubrication.drag, 1.0);
  EXPECT_EQ(s.lubrication.rotational_stresslet, RotationalStresslet::jeffrey);
  EXPECT_EQ(s.shear.control, ShearControl::stress);
  ASSERT_TRUE(s.shear.stress.has_value());
  EXPECT_DOUBLE_EQ(*s.shear.stress, 5.0);
  EXPECT_FALSE(s.shear.rate.has_value());
  EXPECT_DOUBLE_EQ(s.shear.strain, 1.0);
  EXPECT_EQ(s.integrator.method, IntegratorMethod::heun);
  EXPECT_DOUBLE_EQ(s.integrator.disp_max, 1e-3);
  EXPECT_DOUBLE_EQ(s.integrator.error_tol, 1e-4);
  EXPECT_DOUBLE_EQ(s.integrator.initial_dt, 1e-4);
  EXPECT_DOUBLE_EQ(s.integrator.max_dt, 1.0);
  EXPECT_DOUBLE_EQ(s.neighbour.skin, 0.4);
  EXPECT_DOUBLE_EQ(s.decomposition.repartition_threshold, 1.2);
  EXPECT_DOUBLE_EQ(s.output.data_interval, 0.01);
  EXPECT_DOUBLE_EQ(s.output.snapshot_interval, 0.5);
  EXPECT_DOUBLE_EQ(s.output.checkpoint_interval, 0.1);
  EXPECT_DOUBLE_EQ(s.output.checkpoint_wall_seconds, 600.0);
  EXPECT_DOUBLE_EQ(s.statistics.transient, 0.2);
  EXPECT_EQ(s.statistics.blocks, 10);
  EXPECT_DOUBLE_EQ(s.state.rest_rate_fraction, 0.01);
  EXPECT_DOUBLE_EQ(s.state.rest_strain, 0.01);
  EXPECT_DOUBLE_EQ(s.state.rest_time, 50.0);
  EXPECT_DOUBLE_EQ(s.state.jam_stress, 10.0);
  EXPECT_DOUBLE_EQ(s.state.max_time, 1e9);
  EXPECT_DOUBLE_EQ(s.state.saturation_ratio, 0.5);
  EXPECT_DOUBLE_EQ(s.state.min_rest_time, 50.0);
  EXPECT_DOUBLE_EQ(s.state.creep_ratio, 0.5);
  EXPECT_EQ(s.state.creep_intervals, 5);
  EXPECT_DOUBLE_EQ(s.state.creep_min_interval, 1.0);
  EXPECT_DOUBLE_EQ(s.run.wall_limit, 0.0);
  EXPECT_FALSE(s.run.quiet);
  EXPECT_EQ(s.solver.preconditioner, Preconditioner::pbjacobi);
  EXPECT_DOUBLE_EQ(s.solver.ksp_rtol, 1e-4);
  EXPECT_EQ(s.solver.ksp_max_it, 10000);
  EXPECT_EQ(s.solver.petsc_options, "");
  EXPECT_TRUE(petsc_options(s).empty());
}

TEST(SceneDefaults, MinimalFixtureFileLoads) {
  const Scene s = load((kFixtures / "minimal.toml").string());
  EXPECT_DOUBLE_EQ(s.shear.stress.value(), 5.0);
  EXPECT_EQ(s.particles.count, 500);
}

// ------------------------------------------------------------------------------------------
// Overrides
// ------------------------------------------------------------------------------------------

TEST(SceneOverrides, EachValueType) {
  const Scene s = parse("[particles]\ncount = 100\n[shear]\nstress = 5\n",
                        {"particles.count=250",                                // integer, wins over the file
                         "shear.stress=2.5",                                   // float
                         "shear.strain=3",                                     // integer where a float is expected
                         "run.quiet=true",                                     // boolean
                         "lubrication.model=\"normal\"",                       // quoted string
                         "integrator.method=euler",                            // bare word
                         " contact.kt_ratio = 0.25 ",                          // spaces around key and value
                         "solver.petsc_options=-pc_type gamg -ksp_monitor"});  // not a TOML value: a string
  EXPECT_EQ(s.particles.count, 250);
  EXPECT_DOUBLE_EQ(s.shear.stress.value(), 2.5);
  EXPECT_DOUBLE_EQ(s.shear.strain, 3.0);
  EXPECT_TRUE(s.run.quiet);
  EXPECT_EQ(s.lubrication.model, LubricationModel::normal);
  EXPECT_EQ(s.integrator.method, IntegratorMethod::euler);
  EXPECT_DOUBLE_EQ(s.declared.at("contact.kt_ratio"), 0.25);
  EXPECT_EQ(s.solver.petsc_options, "-pc_type gamg -ksp_monitor");
  EXPECT_EQ(petsc_options(s), (std::vector<std::string>{"-pc_type", "gamg", "-ksp_monitor"}));
}

TEST(SceneOverrides, SwitchToRateControlQuotedAndBare) {
  for (const std::string control : {"shear.control=\"rate\"", "shear.control=rate"}) {
    const Scene s = parse("[shear]\nstress = 5\n", {control, "shear.rate=0.2"});
    EXPECT_EQ(s.shear.control, ShearControl::rate) << control;
    EXPECT_DOUBLE_EQ(s.shear.rate.value(), 0.2);
  }
}

TEST(SceneOverrides, CreateAMissingSection) {
  const Scene s = parse("", {"shear.stress=5", "attraction.contact_force=0.3"});
  EXPECT_DOUBLE_EQ(s.shear.stress.value(), 5.0);
  EXPECT_DOUBLE_EQ(s.declared.at("attraction.contact_force"), 0.3);
}

TEST(SceneOverrides, ApplyToLoadedFile) {
  const Scene s = load((kFixtures / "minimal.toml").string(), {"shear.stress=-7"});
  EXPECT_DOUBLE_EQ(s.shear.stress.value(), -7.0);
}

// ------------------------------------------------------------------------------------------
// Round trips and JSON
// ------------------------------------------------------------------------------------------

namespace {
Scene unusual_scene() {
  Scene s = parse("[shear]\nstress = 5\n");  // the kinds' sections at their defaults
  s.particles.count = 1234;
  s.particles.volume_fraction = 0.1 + 0.2;  // not exactly representable: checks float digits
  s.particles.size_ratio = std::sqrt(2.0);
  s.particles.small_volume_share = 1.0 / 3.0;
  s.particles.seed = 9007199254740993ull;  // above 2^53: must survive as an integer
  s.particles.configuration = normal_path(kFixtures / "tiny_configuration.dat");
  s.declared.values["contact.friction"] = 0.0;
  s.declared.values["contact.stiffness"] = 2.0;  // "stress"
  s.declared.values["contact.kn"] = 123456.789;
  s.declared.values["contact.kn_per_stress"] = 5000.0 / (6.0 * kPi);
  s.declared.values["contact.kt_ratio"] = 0.0;
  s.declared.values["contact.overlap_target"] = 0.2;
  s.declared.values["contact.relaxation_time"] = 2e-3;
  s.declared.values["contact.adapt_steps"] = 1000000000.0;
  s.declared.values["repulsion.debye_length"] = 1.0;
  s.declared.values["repulsion.enabled"] = 0.0;
  s.declared.values["attraction.contact_force"] = 0.91;
  s.declared.values["attraction.smoothing"] = 10.0;
  s.declared.values["attraction.cutoff"] = 1e-300;
  s.lubrication.model = LubricationModel::none;
  s.lubrication.regularisation = 0.1;
  s.lubrication.max_gap = 0.999999;
  s.lubrication.drag = 1e-8;
  s.lubrication.rotational_stresslet = RotationalStresslet::lfdem;
  s.shear.control = ShearControl::stress;
  s.shear.stress = -1e6;
  s.shear.rate = 1e-12;
  s.shear.strain = 1e6;
  s.integrator.method = IntegratorMethod::euler;
  s.integrator.disp_max = 0.1;
  s.integrator.initial_dt = 1e-7;
  s.integrator.max_dt = 0.5;
  s.neighbour.skin = 2.0;
  s.decomposition.repartition_threshold = 1.0;
  s.output.data_interval = 1e-3;
  s.output.snapshot_interval = 0.0;
  s.output.checkpoint_interval = 0.0;
  s.output.checkpoint_wall_seconds = 0.0;
  s.statistics.transient = 0.95;
  s.statistics.blocks = 2;
  s.state.rest_rate_fraction = 0.5;
  s.state.rest_strain = 1e-5;
  s.state.rest_time = 7.5;
  s.state.jam_stress = 0.0;
  s.state.max_time = 1e12;
  s.run.wall_limit = 3600.0;
  s.run.quiet = true;
  s.solver.ksp_rtol = 0.5;
  s.solver.ksp_max_it = 2147483647;
  s.solver.guess_depth = 8;
  s.solver.pc_lag = 1000;
  s.solver.petsc_options = "-a \"quoted\" back\\slash 'single' \t tab";
  return s;
}
}  // namespace

TEST(SceneRoundTrip, ToTomlThenParseGivesTheSameScene) {
  const Scene original = unusual_scene();
  const Scene again = parse(to_toml(original));
  EXPECT_TRUE(again == original) << to_toml(original) << "\n----\n" << to_toml(again);
}

TEST(SceneRoundTrip, ThroughAFileWithDefaults) {
  const Scene original = parse("[shear]\ncontrol = \"rate\"\nrate = 0.2\n");
  const fs::path file = fs::path(testing::TempDir()) / "jamflow_config_round_trip.toml";
  {
    std::ofstream out(file);
    out << to_toml(original);
  }
  const Scene again = load(file.string());
  fs::remove(file);
  EXPECT_TRUE(again == original);
  EXPECT_FALSE(again.shear.stress.has_value());
}

TEST(SceneRoundTrip, EqualityNoticesADifference) {
  Scene a = unusual_scene();
  Scene b = a;
  EXPECT_TRUE(a == b);
  b.solver.ksp_max_it -= 1;
  EXPECT_FALSE(a == b);
  b = a;
  b.shear.rate.reset();
  EXPECT_FALSE(a == b);
}

TEST(SceneJson, HoldsResolvedValues) {
  const Scene s = parse("[shear]\nstress = 5\n[contact]\nstiffness = \"fixed\"\n");
  const nlohmann::json j = to_json(s);
  EXPECT_EQ(j.size(), 14u);  // one object per section
  EXPECT_EQ(j.at("particles").at("count"), 500);
  EXPECT_DOUBLE_EQ(j.at("shear").at("stress").get<double>(), 5.0);
  EXPECT_TRUE(j.at("shear").at("rate").is_null());
  EXPECT_EQ(j.at("contact").at("stiffness"), "fixed");
  EXPECT_EQ(j.at("run").at("quiet"), false);
  std::size_t keys = 0;
  for (const auto& [section, members] : j.items()) keys += members.size();
  EXPECT_EQ(keys, scene_keys(simulation::scene_schema()).size());
}

// ------------------------------------------------------------------------------------------
// Paths and derived values
// ------------------------------------------------------------------------------------------

TEST(SceneConfiguration, RelativePathIsResolvedAgainstTheSceneDirectory) {
  const Scene s = load((kFixtures / "with_configuration.toml").string());
  EXPECT_EQ(s.particles.configuration, normal_path(kFixtures / "tiny_configuration.dat"));
  const Scene t = parse("[particles]\nconfiguration = \"tiny_configuration.dat\"\n[shear]\nstress = 1\n", {},
                        kFixtures.string());
  EXPECT_EQ(t.particles.configuration, s.particles.configuration);
}

TEST(SceneStiffness, StressProportionalStiffnessOfTheLfdemCase) {
  // LF_DEM "kn = 5000s" at sigma = 5 sigma0: kn = 5000 * 5/(6 pi) F0/a (shared/data/README.md).
  const Scene s =
      parse("[contact]\nstiffness = \"stress\"\nkn_per_stress = 265.25823848649225\n[shear]\nstress = -5\n");
  EXPECT_NEAR(simulation::initial_normal_stiffness(s), 5000.0 * 5.0 / (6.0 * kPi), 1e-9);
  const Scene fixed = parse("[contact]\nstiffness = \"fixed\"\nkn = 2000\n[shear]\nstress = 5\n");
  EXPECT_DOUBLE_EQ(simulation::initial_normal_stiffness(fixed), 2000.0);
}

// ------------------------------------------------------------------------------------------
// Malformed input: each gives exactly one line naming the key and what is allowed.
// ------------------------------------------------------------------------------------------

struct BadScene {
  const char* what;
  std::string text;
  std::vector<std::string> overrides;
  std::string message;  // the whole expected what()
};

void PrintTo(const BadScene& c, std::ostream* os) { *os << c.what; }

class SceneErrors : public testing::TestWithParam<BadScene> {};

TEST_P(SceneErrors, ExactOneLineMessage) {
  const BadScene& c = GetParam();
  const std::string got = error_of_text(c.text, c.overrides);
  EXPECT_EQ(got, c.message) << c.what;
  EXPECT_EQ(got.find('\n'), std::string::npos) << c.what;
}

const std::string kStress = "[shear]\nstress = 5\n";

INSTANTIATE_TEST_SUITE_P(
    Malformed, SceneErrors,
    testing::Values(BadScene{"unknown key",
                             "[particles]\ncont = 3\n" + kStress,
                             {},
                             "scene: particles.cont: unknown key (did you mean 'count'?); allowed: count, "
                             "volume_fraction, size_ratio, small_volume_share, seed, configuration"},
                    BadScene{"key in the wrong section",
                             "[shear]\nstress = 5\ncount = 3\n",
                             {},
                             "scene: shear.count: unknown key (did you mean 'particles.count'?); allowed: "
                             "control, stress, rate, strain"},
                    BadScene{"unknown section",
                             "[lubricaton]\nmodel = \"none\"\n" + kStress,
                             {},
                             "scene: lubricaton: unknown section (did you mean 'lubrication'?); allowed: "
                             "particles, contact, repulsion, attraction, lubrication, shear, integrator, "
                             "neighbour, decomposition, output, statistics, state, run, solver"},
                    BadScene{"key outside any section",
                             "count = 3\n" + kStress,
                             {},
                             "scene: count: unknown section (did you mean 'particles.count'?); allowed: "
                             "particles, contact, repulsion, attraction, lubrication, shear, integrator, "
                             "neighbour, decomposition, output, statistics, state, run, solver"},
                    BadScene{"string for a number",
                             "[shear]\nstress = \"five\"\n",
                             {},
                             "scene: shear.stress: expected a float, got string \"five\"; allowed: nonzero, "
                             "[-1e6, 1e6]"},
                    BadScene{"float for an integer",
                             "[particles]\ncount = 100.5\n" + kStress,
                             {},
                             "scene: particles.count: expected an integer, got float 100.5; allowed: [2, 1000000]"},
                    BadScene{"bool for a string",
                             "[shear]\ncontrol = true\nstress = 5\n",
                             {},
                             "scene: shear.control: expected a string, got boolean true; allowed: \"stress\", "
                             "\"rate\""},
                    BadScene{"string for a boolean",
                             "[run]\nquiet = \"yes\"\n" + kStress,
                             {},
                             "scene: run.quiet: expected a boolean, got string \"yes\"; allowed: true, false"},
                    BadScene{"phi above random close packing",
                             "[particles]\nvolume_fraction = 0.65\n" + kStress,
                             {},
                             "scene: particles.volume_fraction: 0.65 is out of range (0.64 is about random "
                             "close packing); allowed: (0, 0.64]"},
                    BadScene{"negative stiffness",
                             "[contact]\nkn = -10\n" + kStress,
                             {},
                             "scene: contact.kn: -10.0 is out of range; allowed: (0, 1e9]"},
                    BadScene{"negative Debye length",
                             "[repulsion]\ndebye_length = -0.02\n" + kStress,
                             {},
                             "scene: repulsion.debye_length: -0.02 is out of range; allowed: (0, 1]"},
                    BadScene{"size ratio above 4",
                             "[particles]\nsize_ratio = 5\n" + kStress,
                             {},
                             "scene: particles.size_ratio: 5.0 is out of range; allowed: [1, 4]"},
                    BadScene{"one particle",
                             "[particles]\ncount = 1\n" + kStress,
                             {},
                             "scene: particles.count: 1 is out of range; allowed: [2, 1000000]"},
                    BadScene{"integer beyond int",
                             "[particles]\ncount = 9000000000\n" + kStress,
                             {},
                             "scene: particles.count: 9000000000 is out of range; allowed: [2, 1000000]"},
                    BadScene{"negative seed",
                             "[particles]\nseed = -1\n" + kStress,
                             {},
                             "scene: particles.seed: -1 is out of range; allowed: >= 0"},
                    BadScene{"bad choice",
                             "[lubrication]\nmodel = \"full\"\n" + kStress,
                             {},
                             "scene: lubrication.model: \"full\" is not one of the choices; allowed: "
                             "\"tangential\", \"normal\", \"none\""},
                    BadScene{"stress control without stress",
                             "[shear]\ncontrol = \"stress\"\n",
                             {},
                             "scene: shear.stress: required when shear.control = \"stress\"; allowed: nonzero, "
                             "[-1e6, 1e6]"},
                    BadScene{"rate control without rate",
                             "[shear]\ncontrol = \"rate\"\nstress = 5\n",
                             {},
                             "scene: shear.rate: required when shear.control = \"rate\"; allowed: nonzero, "
                             "[-1e6, 1e6]"},
                    BadScene{"zero stress",
                             "[shear]\nstress = 0\n",
                             {},
                             "scene: shear.stress: 0.0 is out of range; allowed: nonzero, [-1e6, 1e6]"},
                    BadScene{"NaN",
                             "[shear]\nstress = nan\n",
                             {},
                             "scene: shear.stress: nan is out of range; allowed: nonzero, [-1e6, 1e6]"},
                    BadScene{"stress stiffness under rate control",
                             "[contact]\nstiffness = \"stress\"\n[shear]\ncontrol = \"rate\"\nrate = 1\n",
                             {},
                             "scene: contact.stiffness: \"stress\" needs shear.control = \"stress\"; allowed: "
                             "\"adaptive\", \"fixed\" under rate control"},
                    BadScene{"implicit contacts without the controller",
                             "[integrator]\nimplicit_contacts = true\nerror_tol = 0\n" + kStress,
                             {},
                             "scene: integrator.implicit_contacts: true with integrator.method = \"heun\" needs "
                             "integrator.error_tol > 0; "
                             "allowed: false, or true with the error-controlled Heun step or with Euler"},
                    BadScene{"initial dt above max dt",
                             "[integrator]\ninitial_dt = 0.5\nmax_dt = 0.1\n" + kStress,
                             {},
                             "scene: integrator.initial_dt: 0.5 is above integrator.max_dt = 0.1; allowed: "
                             "(0, 1] and <= integrator.max_dt"},
                    BadScene{"overlap without the icc preconditioner",
                             "[solver]\noverlap = 1.5\n" + kStress,
                             {},
                             "scene: solver.overlap: 1.5 needs solver.preconditioner = \"icc\"; allowed: 0 with "
                             "\"pbjacobi\", [0, 4] with \"icc\""},
                    BadScene{"unknown preconditioner",
                             "[solver]\npreconditioner = \"gamg\"\n" + kStress,
                             {},
                             "scene: solver.preconditioner: \"gamg\" is not one of the choices; allowed: \"pbjacobi\", "
                             "\"icc\""},
                    BadScene{"negative error tolerance",
                             "[integrator]\nerror_tol = -0.5\n" + kStress,
                             {},
                             "scene: integrator.error_tol: -0.5 is out of range; allowed: [0, 0.1]"},
                    BadScene{"transient out of range",
                             "[statistics]\ntransient = 0.99\n" + kStress,
                             {},
                             "scene: statistics.transient: 0.99 is out of range; allowed: [0, 0.95]"},
                    BadScene{"max_gap 1 with tangential lubrication",
                             "[lubrication]\nmodel = \"tangential\"\nmax_gap = 1.0\n" + kStress,
                             {},
                             "scene: lubrication.max_gap: 1.0 is out of range (the log(1/h) lubrication terms "
                             "change sign at h = 1); allowed: (0, 1)"},
                    BadScene{"section that is not a table",
                             "particles = 3\n" + kStress,
                             {},
                             "scene: particles: expected a table, got integer 3; allowed: a [particles] table"},
                    BadScene{"override without '='",
                             kStress,
                             {"shear.stress5"},
                             "scene: override 'shear.stress5': missing '='; allowed: section.key=value"},
                    BadScene{"override without section",
                             kStress,
                             {"stress=5"},
                             "scene: override 'stress=5': the key must be written section.key; allowed: "
                             "section.key=value"},
                    BadScene{"override of an unknown key",
                             kStress,
                             {"shear.strss=5"},
                             "scene: shear.strss: unknown key (did you mean 'stress'?); allowed: control, "
                             "stress, rate, strain"},
                    BadScene{"override of an unknown section",
                             kStress,
                             {"sheer.stress=5"},
                             "scene: sheer: unknown section (did you mean 'shear'?); allowed: particles, "
                             "contact, repulsion, attraction, lubrication, shear, integrator, neighbour, "
                             "decomposition, output, statistics, state, run, solver"},
                    BadScene{"override with a bad value",
                             kStress,
                             {"particles.count=lots"},
                             "scene: particles.count: expected an integer, got string \"lots\"; allowed: "
                             "[2, 1000000]"},
                    // Found by the fuzz pass: a bare-string value escaped the TOML parser's UTF-8 check and
                    // made the message itself throw nlohmann's type_error.
                    BadScene{"override that is not UTF-8",
                             kStress,
                             {"shear.control=r\xe1te"},
                             "scene: override: not valid UTF-8 text; allowed: section.key=value"}));

TEST(SceneFileErrors, UnknownSectionInAFile) {
  const std::string got = error_of([] { load((kFixtures / "unknown_section.toml").string()); });
  EXPECT_EQ(got.rfind("scene: partcles: unknown section (did you mean 'particles'?); allowed: particles, ", 0), 0u)
      << got;
}

TEST(SceneFileErrors, MissingConfigurationFile) {
  const std::string got = error_of([] { load((kFixtures / "missing_configuration.toml").string()); });
  EXPECT_EQ(got, "scene: particles.configuration: file '" + normal_path(kFixtures / "no_such_configuration.dat") +
                     "' does not exist; allowed: \"\" (generate) or an existing file");
}

TEST(SceneFileErrors, AFileNameWithControlCharactersIsStillOneLine) {
  // Found by the fuzz pass at 10x its CI count under ASan (bench/results/sanitizer_fast_suite/):
  // the name was echoed verbatim, newline included.
  const std::string got = error_of([] {
    parse("[particles]\nconfiguration = \"tiny_configurati\\n.dat\"\n[shear]\nstress = 1\n", {}, kFixtures.string());
  });
  EXPECT_EQ(got.find('\n'), std::string::npos) << got;
  EXPECT_NE(got.find("tiny_configurati\\n.dat' does not exist"), std::string::npos) << got;
}

TEST(SceneFileErrors, MissingSceneFile) {
  const std::string path = (kFixtures / "no_such_scene.toml").string();
  EXPECT_EQ(error_of([&] { load(path); }), "scene: cannot read '" + path + "': No such file or directory");
}

TEST(SceneFileErrors, SyntaxErrorNamesFileAndLine) {
  const std::string path = (kFixtures / "syntax_error.toml").string();
  const std::string got = error_of([&] { load(path); });
  EXPECT_EQ(got.rfind("scene: " + path + ":4:", 0), 0u) << got;  // the error is on line 4
  EXPECT_EQ(got.find('\n'), std::string::npos);
}

TEST(SceneFileErrors, SyntaxErrorInAString) {
  const std::string got = error_of_text("[shear]\nstress = 5\n[shear\n");
  EXPECT_EQ(got.rfind("scene: <string>:3:", 0), 0u) << got;
}

// ------------------------------------------------------------------------------------------
// The doc is the specification: its tables and the parser list the same keys, types,
// defaults and allowed ranges.
// ------------------------------------------------------------------------------------------

namespace {

struct DocRow {
  std::string type, default_value, allowed, meaning;
};

std::string strip(std::string s) {
  const auto first = s.find_first_not_of(" \t`");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t`");
  return s.substr(first, last - first + 1);
}

std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line.substr(1));  // after the leading '|'
  for (std::string cell; std::getline(in, cell, '|');) cells.push_back(strip(cell));
  return cells;
}

/// "section.key" -> row, from every "## [section]" table of docs/scene-keys.md.
std::map<std::string, DocRow> read_doc_tables(const fs::path& doc) {
  std::ifstream in(doc);
  EXPECT_TRUE(in) << "cannot open " << doc;
  std::map<std::string, DocRow> rows;
  std::string section;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("## [", 0) == 0) {
      section = line.substr(4, line.find(']') - 4);
      continue;
    }
    if (section.empty() || line.empty() || line[0] != '|') continue;
    const auto cells = cells_of(line);
    if (cells.size() < 5 || cells[0] == "key" || cells[0].rfind("---", 0) == 0) continue;
    const std::string name = section + "." + cells[0];
    EXPECT_EQ(rows.count(name), 0u) << name << " documented twice";
    rows[name] = DocRow{cells[1], cells[2], cells[3], cells.size() > 4 ? cells[4] : ""};
  }
  return rows;
}

/// Both default texts denote the same TOML value (so "1e-8" equals "1e-08").
void expect_same_default(const std::string& name, const std::string& doc, const std::string& parser) {
  if (doc == "none" || parser == "none") {
    EXPECT_EQ(doc, parser) << name;
    return;
  }
  const toml::table a = toml::parse("v = " + doc);
  const toml::table b = toml::parse("v = " + parser);
  EXPECT_EQ(a.get("v")->type(), b.get("v")->type()) << name << ": " << doc << " vs " << parser;
  const toml::node& x = *a.get("v");
  const toml::node& y = *b.get("v");
  if (x.is_floating_point() || x.is_integer())
    EXPECT_EQ(x.value<double>(), y.value<double>()) << name << ": " << doc << " vs " << parser;
  else if (x.is_string())
    EXPECT_EQ(x.value<std::string>(), y.value<std::string>()) << name;
  else if (x.is_boolean())
    EXPECT_EQ(x.value<bool>(), y.value<bool>()) << name;
  else
    ADD_FAILURE() << name << ": unexpected default type";
}

}  // namespace

TEST(SceneDocs, DocsAgreeWithParser) {
  const auto doc = read_doc_tables(kSource / "docs" / "scene-keys.md");
  std::map<std::string, KeyDescription> parser;
  for (const auto& k : scene_keys(simulation::scene_schema())) parser[k.section + "." + k.key] = k;

  for (const auto& [name, row] : doc) EXPECT_EQ(parser.count(name), 1u) << name << " is documented but not parsed";
  for (const auto& [name, key] : parser) {
    const auto it = doc.find(name);
    if (it == doc.end()) {
      ADD_FAILURE() << name << " is parsed but not documented";
      continue;
    }
    EXPECT_EQ(it->second.type, key.type) << name;
    EXPECT_EQ(it->second.allowed, key.allowed) << name;
    // A declared key's meaning is the force kind's own text (pairs::KindParameter::meaning).
    if (!key.meaning.empty()) {
      EXPECT_EQ(it->second.meaning, key.meaning) << name;
    }
    expect_same_default(name, it->second.default_value, key.default_value);
  }
  EXPECT_EQ(doc.size(), parser.size());
}

TEST(SceneDocs, DocumentedDefaultsAreAccepted) {
  // Every documented default, fed back as an override, passes its own range check.
  for (const auto& [name, row] : read_doc_tables(kSource / "docs" / "scene-keys.md")) {
    if (row.default_value == "none") continue;
    EXPECT_NO_THROW(parse(kStress, {name + "=" + row.default_value})) << name;
  }
}

// ------------------------------------------------------------------------------------------
// A declared section (config::SceneSchema), as a force kind hands one over: parsed, checked
// and written like config's own, placed after [particles].
// ------------------------------------------------------------------------------------------

namespace {
const SceneSchema kProbe{{"probe",
                          {{"strength", DeclaredKey::Type::real, 1.0, "(0, 2]", "a strength, in F0"},
                           {"on", DeclaredKey::Type::boolean, 0.0, "", "whether it acts"},
                           {"level", DeclaredKey::Type::integer, 3.0, "[1, 10]", "a level"},
                           {"mode", DeclaredKey::Type::choice, 1.0, "", "a mode", {"slow", "fast"}}}}};
}  // namespace

TEST(SceneSchema, DeclaredKeysHaveDefaultsOverridesAndTheUsualErrors) {
  const Scene d = scene_from_string(kStress, {}, ".", kProbe);
  EXPECT_EQ(d.declared.at("probe.strength"), 1.0);
  EXPECT_EQ(d.declared.at("probe.on"), 0.0);
  EXPECT_EQ(d.declared.at("probe.level"), 3.0);
  EXPECT_EQ(d.declared.at("probe.mode"), 1.0);  // a choice: the index of "fast"
  const Scene s = scene_from_string("[probe]\nstrength = 2\nmode = \"slow\"\n" + kStress,
                                    {"probe.on=true", "probe.level=10"}, ".", kProbe);
  EXPECT_EQ(s.declared.at("probe.strength"), 2.0);
  EXPECT_EQ(s.declared.at("probe.on"), 1.0);
  EXPECT_EQ(s.declared.at("probe.level"), 10.0);
  EXPECT_EQ(s.declared.at("probe.mode"), 0.0);
  auto error = [](const std::string& text, const std::vector<std::string>& o) {
    return error_of([&] { scene_from_string(text + kStress, o, ".", kProbe); });
  };
  EXPECT_EQ(error("[probe]\nstrength = 3\n", {}), "scene: probe.strength: 3.0 is out of range; allowed: (0, 2]");
  EXPECT_EQ(error("", {"probe.on=1"}), "scene: probe.on: expected a boolean, got integer 1; allowed: true, false");
  EXPECT_EQ(error("", {"probe.level=1.5"}), "scene: probe.level: expected an integer, got float 1.5; allowed: [1, 10]");
  EXPECT_EQ(error("[probe]\nlevel = 11\n", {}), "scene: probe.level: 11 is out of range; allowed: [1, 10]");
  EXPECT_EQ(error("", {"probe.mode=bogus"}),
            "scene: probe.mode: \"bogus\" is not one of the choices; allowed: \"slow\", \"fast\"");
  EXPECT_EQ(error("[probe]\nmode = 1\n", {}),
            "scene: probe.mode: expected a string, got integer 1; allowed: \"slow\", \"fast\"");
  EXPECT_EQ(error("[probe]\nstrenght = 1\n", {}),
            "scene: probe.strenght: unknown key (did you mean 'strength'?); allowed: strength, on, level, mode");
  EXPECT_EQ(error("[prob]\n", {})
                .rfind("scene: prob: unknown section (did you mean 'probe'?); allowed: particles, "
                       "probe, lubrication, ",
                       0),
            0u);
  // Without the schema the section is unknown; the round trip keeps the values.
  EXPECT_EQ(error_of([&] {
              scene_from_string("[probe]\n" + kStress, {}, ".", {});
            }).rfind("scene: probe: unknown section", 0),
            0u);
  EXPECT_TRUE(scene_from_string(to_toml(s), {}, ".", kProbe) == s) << to_toml(s);
  EXPECT_EQ(to_json(s).at("probe").at("on"), true);
  EXPECT_EQ(to_json(s).at("probe").at("mode"), "slow");
  EXPECT_TRUE(to_json(s).at("probe").at("level").is_number_integer());
  EXPECT_EQ(to_json(s).at("probe").at("level"), 10);
  EXPECT_NE(to_toml(s).find("[probe]\nstrength = 2.0\non = true\nlevel = 10\nmode = \"slow\"\n"), std::string::npos)
      << to_toml(s);
  const auto keys = scene_keys(kProbe);
  EXPECT_EQ(keys.size(), scene_keys({}).size() + 4);
  EXPECT_EQ(keys[6].key, "strength");  // right after the 6 keys of [particles]
  EXPECT_EQ(keys[8].type, "integer");
  EXPECT_EQ(keys[8].default_value, "3");
  EXPECT_EQ(keys[9].type, "string");
  EXPECT_EQ(keys[9].default_value, "\"fast\"");
  EXPECT_EQ(keys[9].allowed, "\"slow\", \"fast\"");
  EXPECT_THROW(scene_from_string("", {}, ".", {{"lubrication", {}}}), std::logic_error);  // config's own
  EXPECT_THROW(scene_from_string("", {}, ".", {{"p", {{"x", DeclaredKey::Type::real, 5.0, "(0, 2]", ""}}}}),
               std::logic_error);  // default outside its range
  EXPECT_THROW(scene_from_string("", {}, ".", {{"p", {{"x", DeclaredKey::Type::integer, 2.5, "[1, 10]", ""}}}}),
               std::logic_error);  // an integer's default that is not an integer
  EXPECT_THROW(scene_from_string("", {}, ".", {{"p", {{"x", DeclaredKey::Type::choice, 2.0, "", "", {"a", "b"}}}}}),
               std::logic_error);  // a choice's default index beyond its names
}

// ------------------------------------------------------------------------------------------
// The example scenes
// ------------------------------------------------------------------------------------------

TEST(SceneExamples, DefaultScene) {
  const Scene s = load((kSource / "scenes" / "default.toml").string());
  EXPECT_EQ(s.particles.count, 100);
  EXPECT_DOUBLE_EQ(s.particles.volume_fraction, 0.56);
  EXPECT_EQ(s.shear.control, ShearControl::stress);
  EXPECT_DOUBLE_EQ(s.shear.stress.value(), 5.0);
  EXPECT_DOUBLE_EQ(s.shear.strain, 0.05);
  EXPECT_DOUBLE_EQ(s.declared.at("attraction.contact_force"), 0.0);
}

TEST(SceneExamples, LfdemCheckMatchesTheReferenceCase) {
  // Values of shared/data/README.md ("The regression case that LF_DEM's authors published").
  const Scene s = load((kSource / "scenes" / "lfdem_check.toml").string());
  EXPECT_EQ(s.particles.configuration,
            normal_path(fs::path(JAMFLOW_REFERENCE_DIR) / "D3N200VF0.45Bidi1.4_0.5Cubic_1.dat"));
  EXPECT_EQ(s.particles.count, 200);
  EXPECT_DOUBLE_EQ(s.particles.volume_fraction, 0.45);
  EXPECT_DOUBLE_EQ(s.shear.stress.value(), 5.0);
  EXPECT_EQ(simulation::contact_settings(s).stiffness, simulation::ContactStiffness::stress);
  EXPECT_NEAR(simulation::initial_normal_stiffness(s), 5000.0 * 5.0 / (6.0 * kPi), 1e-9);
  EXPECT_DOUBLE_EQ(simulation::contact_settings(s).kt_ratio, 0.5);
  EXPECT_DOUBLE_EQ(simulation::contact_settings(s).friction, 1.0);
  EXPECT_DOUBLE_EQ(simulation::contact_settings(s).relaxation_time, 2e-3);
  EXPECT_DOUBLE_EQ(s.lubrication.drag, 1e-8);
  EXPECT_DOUBLE_EQ(s.lubrication.regularisation, 1e-3);
  EXPECT_DOUBLE_EQ(s.lubrication.max_gap, 0.5);
  EXPECT_EQ(s.lubrication.model, LubricationModel::tangential);
  EXPECT_EQ(s.lubrication.rotational_stresslet, RotationalStresslet::lfdem);
  EXPECT_DOUBLE_EQ(s.declared.at("repulsion.debye_length"), 0.02);
  EXPECT_DOUBLE_EQ(s.integrator.disp_max, 1e-3);
  EXPECT_DOUBLE_EQ(s.integrator.initial_dt, 1e-4);
  EXPECT_DOUBLE_EQ(s.shear.strain, 0.01);
  EXPECT_DOUBLE_EQ(s.output.data_interval, 0.001);
}

TEST(SceneExamples, CohesiveScene) {
  const Scene s = load((kSource / "scenes" / "cohesive.toml").string());
  EXPECT_DOUBLE_EQ(s.particles.volume_fraction, 0.56);
  EXPECT_DOUBLE_EQ(s.declared.at("attraction.contact_force"), 0.3);
}
