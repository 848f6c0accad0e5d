// A test-only interaction, registered without editing the engine (docs/interactions.md,
// "Adding an interaction"): a constant central push of magnitude F between surfaces closer
// than a gap g, declared as one pairs::ForceKind in this file, with F its scene parameter
// (push.force), and handed to the scene parser and the run through RunOptions::extra_forces.
// It must then show up, under its name, in the scene (defaults, range errors, scene.toml and
// summary.json), the force right-hand sides and stress split (pairs::evaluate_forces), the
// stress balance of stress control, the rheology.csv columns, summary.json's
// eta_contributions and the snapshot's pair records.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "jamflow/config/scene.hpp"
#include "jamflow/io/snapshot.hpp"
#include "jamflow/pairs/kinds.hpp"
#include "jamflow/simulation/model_from_scene.hpp"
#include "jamflow/simulation/run.hpp"
#include "jamflow/simulation/statistics.hpp"

#include "support/mpi_world.hpp"

using namespace jamflow;
using jamflow::testing_support::fresh_world_dir;

namespace {

/// The whole interaction: F_i = -F n (pushes i away from j) while the surface gap < g; F is
/// the scene's push.force.
class ConstantPush final : public pairs::ForceKind {
 public:
  explicit ConstantPush(double gap) : gap_(gap) {}
  std::string name() const override { return "push"; }
  std::vector<pairs::KindParameter> parameters() const override {
    return {{"force", pairs::KindParameter::Type::real, 0.0, "[0, 10]", "constant push between close surfaces", "F0"}};
  }
  double range(const pairs::InteractionModel&, double ai, double aj) const override { return ai + aj + gap_; }
  bool acts(const pairs::PairState& p, double, double, const pairs::InteractionModel&) const override {
    return p.gap < gap_;
  }
  interactions::PairForceTorque force(const pairs::PairState& p, const ParticleStore&, const pairs::ContactBook&,
                                      const pairs::InteractionModel& m) const override {
    const Vec3 fi = -m.parameter("push.force") * p.n;
    return {fi, Vec3{}, -fi, Vec3{}};
  }

 private:
  double gap_;
};

constexpr double kForce = 0.25, kGap = 0.1;

std::string scratch(const std::string& name) { return fresh_world_dir("kind", name); }

const std::string kDefaultScene = std::string(JAMFLOW_SOURCE_DIR) + "/scenes/default.toml";

/// A short stress-controlled run of the default scene, with a snapshot at the end; push < 0:
/// without the kind, else with it and push.force = push.
int run(const std::string& dir, double push) {
  std::vector<std::string> sets = {"shear.strain=0.004", "output.data_interval=0.001", "output.snapshot_interval=0.004",
                                   "output.checkpoint_interval=0"};
  simulation::RunOptions o;
  o.out_dir = dir;
  o.quiet = true;
  o.petsc_prefix = "";
  if (push >= 0.0) {
    o.extra_forces.push_back(std::make_shared<const ConstantPush>(kGap));
    sets.push_back("push.force=" + std::to_string(push));
  }
  return simulation::run_scene(MPI_COMM_WORLD, simulation::load_scene(kDefaultScene, sets, o.extra_forces), o);
}

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

Table read_table(const std::string& path) {
  std::ifstream f(path);
  Table t;
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    return cells;
  };
  std::getline(f, line);
  t.header = split(line);
  while (std::getline(f, line)) t.rows.push_back(split(line));
  return t;
}

std::size_t column(const Table& t, const std::string& name) {
  for (std::size_t k = 0; k < t.header.size(); ++k)
    if (t.header[k] == name) return k;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

}  // namespace

TEST(RegisteredKind, ForcesAndStressletOfATwoSpherePairAreTheKernelsAndRxF) {
  // Two unit spheres 0.05 apart along (1, 2, 2)/3, no scene forces but the push.
  ParticleStore s;
  s.push_back(0, 1.0, {0.0, 0.0, 0.0});
  const double d = 2.05;
  const Vec3 n{1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0};
  s.push_back(1, 1.0, d * n);
  s.n_owned = 2;
  pairs::PairState p;
  p.i = 0;
  p.j = 1;
  p.r = d * n;
  p.dist = d;
  p.n = n;
  p.gap = d - 2.0;
  p.h = d - 2.0;
  pairs::InteractionModel m;
  m.repulsion = false;
  m.forces.push_back(std::make_shared<const ConstantPush>(kGap));
  m.parameters["push.force"] = kForce;
  const pairs::ForceTerms f = pairs::evaluate_forces(s, {p}, pairs::ContactBook{}, m);
  ASSERT_EQ(f.names, (std::vector<std::string>{"hydrodynamic", "contact", "repulsion", "attraction", "push"}));
  const std::vector<double>& push = f.of("push");
  ASSERT_EQ(push.size(), 12u);
  for (int c = 0; c < 3; ++c) {
    EXPECT_DOUBLE_EQ(push[c], -kForce * n[c]);     // on i, away from j
    EXPECT_DOUBLE_EQ(push[6 + c], kForce * n[c]);  // on j: F_j = -F_i
    EXPECT_EQ(push[3 + c], 0.0);                   // no torques
  }
  // r x F_i = -F d n n (docs/method.md section 8.2): a compressive (negative) normal stress.
  const SymTensor& st = f.stress[pairs::index_of(f.names, "push")];
  EXPECT_NEAR(st.xx, -kForce * d * n.x * n.x, 1e-15);
  EXPECT_NEAR(st.xy, -kForce * d * n.x * n.y, 1e-15);
  EXPECT_NEAR(st.yz, -kForce * d * n.y * n.z, 1e-15);
  for (const char* absent : {"contact", "repulsion", "attraction"})
    EXPECT_EQ(f.stress[pairs::index_of(f.names, absent)].xy, 0.0) << absent;
  // Beyond the gap the kind does not act.
  p.gap = kGap;
  EXPECT_EQ(pairs::evaluate_forces(s, {p}, pairs::ContactBook{}, m).stress[4].xx, 0.0);
}

TEST(RegisteredKind, ItsSceneParameterIsParsedCheckedAndMappedLikeTheStandardKinds) {
  const pairs::ForceKinds push = {std::make_shared<const ConstantPush>(kGap)};
  // Its section follows the standard kinds' and lists its key with default, range and meaning.
  const auto keys = config::scene_keys(simulation::scene_schema(push));
  const auto it = std::find_if(keys.begin(), keys.end(), [](const auto& k) { return k.section == "push"; });
  ASSERT_NE(it, keys.end());
  EXPECT_EQ(it->key, "force");
  EXPECT_EQ(it->default_value, "0.0");
  EXPECT_EQ(it->allowed, "[0, 10]");
  EXPECT_EQ(it->meaning, "constant push between close surfaces, in F0");
  EXPECT_EQ((it - 1)->section, "attraction");
  // Default, value, and the scene's one-line errors (exit 2 at the command line: a SceneError).
  EXPECT_EQ(simulation::model_from_scene(simulation::load_scene(kDefaultScene, {}, push), push).parameter("push.force"),
            0.0);
  const config::Scene s = simulation::load_scene(kDefaultScene, {"push.force=0.5"}, push);
  EXPECT_EQ(simulation::model_from_scene(s, push).parameter("push.force"), 0.5);
  EXPECT_EQ(config::to_json(s).at("push").at("force"), 0.5);
  auto error = [&](const std::string& set, const pairs::ForceKinds& kinds) -> std::string {
    try {
      simulation::load_scene(kDefaultScene, {set}, kinds);
    } catch (const config::SceneError& e) {
      return e.what();
    }
    return "<no SceneError>";
  };
  EXPECT_EQ(error("push.force=11", push), "scene: push.force: 11.0 is out of range; allowed: [0, 10]");
  EXPECT_EQ(error("push.force=\"x\"", push), "scene: push.force: expected a float, got string \"x\"; allowed: [0, 10]");
  EXPECT_EQ(error("push.forc=1", push), "scene: push.forc: unknown key (did you mean 'force'?); allowed: force");
  EXPECT_EQ(error("push.force=1", {}).rfind("scene: push: unknown section", 0), 0u);
}

TEST(RegisteredKind, TheStandardKindsTakeTheirOwnSceneSections) {
  // repulsion and attraction declare their sections the same way (src/pairs/kinds.cpp).
  const pairs::InteractionModel m = simulation::model_from_scene(
      simulation::load_scene(kDefaultScene,
                             {"repulsion.enabled=false", "repulsion.debye_length=0.05", "attraction.contact_force=0.3",
                              "attraction.smoothing=0.2", "attraction.cutoff=0.7"}));
  EXPECT_FALSE(m.repulsion);
  EXPECT_EQ(m.debye_length, 0.05);
  EXPECT_TRUE(m.has_attraction());
  EXPECT_EQ(m.attraction.contact_force, 0.3);
  EXPECT_EQ(m.attraction.smoothing, 0.2);
  EXPECT_EQ(m.attraction.cutoff, 0.7);
  // Their defaults are the documented ones (docs/scene-keys.md), also for a scene read without them.
  for (const config::Scene& scene : {simulation::load_scene(kDefaultScene), config::Scene{}}) {
    const pairs::InteractionModel d = simulation::model_from_scene(scene);
    EXPECT_TRUE(d.repulsion);
    EXPECT_EQ(d.debye_length, 0.02);
    EXPECT_FALSE(d.has_attraction());
    EXPECT_EQ(d.attraction.smoothing, 0.1);
    EXPECT_EQ(d.attraction.cutoff, 1.0);
    EXPECT_EQ(d.contact.mu, 1.0);
    EXPECT_EQ(d.kt_ratio, 0.5);
    EXPECT_EQ(d.contact.relaxation_time_n, 1e-3);
    EXPECT_EQ(d.contact.kn, 1e4);
    EXPECT_EQ(d.contact.kt, 5e3);
    const simulation::ContactSettings c = simulation::contact_settings(scene);
    EXPECT_EQ(c.stiffness, simulation::ContactStiffness::adaptive);
    EXPECT_EQ(c.overlap_target, 0.03);
    EXPECT_EQ(c.adapt_steps, 1000);
  }
}

TEST(RegisteredKind, TheContactKindTakesItsSectionAndTheStiffnessControlReadsIt) {
  // [contact] is the contact kind's declared section (src/pairs/kinds.cpp): configure() sets
  // the kernel's values, simulation::contact_settings the stiffness control's.
  const config::Scene s =
      simulation::load_scene(kDefaultScene,
                             {"contact.friction=0.4", "contact.kt_ratio=0.25", "contact.relaxation_time=2e-3",
                              "contact.stiffness=stress", "contact.kn_per_stress=600", "contact.overlap_target=0.05",
                              "contact.adapt_steps=77", "shear.stress=-2"});
  const pairs::InteractionModel m = simulation::model_from_scene(s);
  EXPECT_EQ(m.contact.mu, 0.4);
  EXPECT_EQ(m.kt_ratio, 0.25);
  EXPECT_EQ(m.contact.relaxation_time_n, 2e-3);
  EXPECT_EQ(m.contact.kn, 1200.0);  // kn_per_stress * |shear.stress|
  EXPECT_EQ(m.contact.kt, 300.0);   // kt_ratio * kn
  EXPECT_EQ(m.contact.delta, s.lubrication.regularisation);
  const simulation::ContactSettings c = simulation::contact_settings(s);
  EXPECT_EQ(c.stiffness, simulation::ContactStiffness::stress);
  EXPECT_EQ(c.kn_per_stress, 600.0);
  EXPECT_EQ(c.overlap_target, 0.05);
  EXPECT_EQ(c.adapt_steps, 77);
  EXPECT_EQ(simulation::initial_normal_stiffness(s), 1200.0);
  const config::Scene fixed = simulation::load_scene(kDefaultScene, {"contact.stiffness=fixed", "contact.kn=3000"});
  EXPECT_EQ(simulation::contact_settings(fixed).stiffness, simulation::ContactStiffness::fixed);
  EXPECT_EQ(simulation::model_from_scene(fixed).contact.kn, 3000.0);
}

TEST(RegisteredKind, AppearsInTheRheologySummaryAndSnapshotsByName) {
  const std::string plain = scratch("plain"), zero = scratch("zero"), pushed = scratch("pushed");
  ASSERT_EQ(run(plain, -1.0), simulation::kFinished);
  ASSERT_EQ(run(zero, 0.0), simulation::kFinished);
  ASSERT_EQ(run(pushed, kForce), simulation::kFinished);

  // A column of its own after the standard ones; the other columns keep their names.
  const Table a = read_table(plain + "/rheology.csv"), z = read_table(zero + "/rheology.csv"),
              b = read_table(pushed + "/rheology.csv");
  const std::vector<std::string> parts = simulation::contributions_of_header(b.header);
  EXPECT_EQ(parts, (std::vector<std::string>{"hydrodynamic", "contact", "repulsion", "attraction", "push"}));
  EXPECT_EQ(simulation::contributions_of_header(a.header).size(), 4u);

  // Registered with zero force it changes nothing: every other column is bitwise the plain run's.
  ASSERT_EQ(z.rows.size(), a.rows.size());
  for (std::size_t r = 0; r < a.rows.size(); ++r) {
    for (const std::string& col : a.header) EXPECT_EQ(z.rows[r][column(z, col)], a.rows[r][column(a, col)]) << col;
    EXPECT_EQ(std::stod(z.rows[r][column(z, "eta_push")]), 0.0);
  }

  // With a force it contributes, and stress control still balances the total, push included:
  // the contributions add up to the imposed stress 5 (the default scene's) at every row.
  ASSERT_EQ(b.rows.size(), a.rows.size());
  double largest = 0.0;
  for (const auto& row : b.rows) {
    const double rate = std::stod(row[column(b, "rate")]);
    double sum = 0.0;
    for (const auto& name : parts) sum += std::stod(row[column(b, "eta_" + name)]) * rate;
    EXPECT_NEAR(sum, 5.0, 1e-9);
    EXPECT_NEAR(std::stod(row[column(b, "stress")]), 5.0, 1e-4 * 5.0);  // solver tolerance
    largest = std::max(largest, std::abs(std::stod(row[column(b, "eta_push")])));
  }
  EXPECT_GT(largest, 0.0);

  // summary.json keys it by name, and the run's scene (summary.json, scene.toml) holds its value.
  std::ifstream sj(pushed + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(sj);
  EXPECT_EQ(j["scene"]["push"]["force"].get<double>(), kForce);
  std::ifstream st(pushed + "/scene.toml");
  const std::string scene_toml((std::istreambuf_iterator<char>(st)), std::istreambuf_iterator<char>());
  EXPECT_NE(scene_toml.find("[push]\nforce = 0.25\n"), std::string::npos) << scene_toml;
  ASSERT_TRUE(j["eta_contributions"].contains("push"));
  EXPECT_TRUE(std::isfinite(j["eta_contributions"]["push"]["mean"].get<double>()));
  for (const char* k : {"hydrodynamic", "contact", "repulsion", "attraction"})
    EXPECT_TRUE(j["eta_contributions"].contains(k));

  // The snapshot names it, and its records are the kernel: |F| = F along -n, gap < g.
  const io::SnapshotFile snap = io::read_snapshot(MPI_COMM_WORLD, pushed + "/snapshots/snapshot_00001.h5");
  ASSERT_TRUE(snap.has_pairs);
  EXPECT_EQ(snap.pairs.kind_names, (std::vector<std::string>{"contact", "repulsion", "attraction", "push"}));
  std::size_t records = 0;
  for (std::size_t k = 0; k < snap.pairs.size(); ++k) {
    if (snap.pairs.kind[k] != 3) continue;
    ++records;
    const Vec3& r = snap.pairs.separation[k];
    const double dist = norm(r);
    const double gap = dist - snap.radius[snap.pairs.gids[k][0]] - snap.radius[snap.pairs.gids[k][1]];
    EXPECT_LT(gap, kGap);
    EXPECT_NEAR(snap.pairs.normal_force[k], kForce, 1e-15);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(snap.pairs.force[k][c], -kForce * r[c] / dist, 1e-14);
  }
  EXPECT_GT(records, 0u);
}
