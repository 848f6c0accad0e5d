// A test-only interaction, registered without editing the engine (docs/interactions.md,
// "Adding an interaction"): a constant central push of magnitude F between surfaces closer
// than a gap g, declared as one pairs::ForceKind in this file and handed to the run through
// RunOptions::extra_forces. It must then show up, under its name, in the force right-hand
// sides and stress split (pairs::evaluate_forces), the stress balance of stress control, the
// rheology.csv columns, summary.json's eta_contributions and the snapshot's pair records.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "jamflow/config/scene.hpp"
#include "jamflow/io/snapshot.hpp"
#include "jamflow/pairs/kinds.hpp"
#include "jamflow/simulation/run.hpp"
#include "jamflow/simulation/statistics.hpp"

using namespace jamflow;
namespace fs = std::filesystem;

namespace {

/// The whole interaction: F_i = -F n (pushes i away from j) while the surface gap < g.
class ConstantPush final : public pairs::ForceKind {
 public:
  ConstantPush(double magnitude, double gap) : magnitude_(magnitude), gap_(gap) {}
  std::string name() const override { return "push"; }
  double range(const pairs::InteractionModel&, double ai, double aj) const override { return ai + aj + gap_; }
  bool acts(const pairs::PairState& p, double, double, const pairs::InteractionModel&) const override {
    return p.gap < gap_;
  }
  interactions::PairForceTorque force(const pairs::PairState& p, const ParticleStore&, const pairs::ContactBook&,
                                      const pairs::InteractionModel&) const override {
    const Vec3 fi = -magnitude_ * p.n;
    return {fi, Vec3{}, -fi, Vec3{}};
  }

 private:
  double magnitude_, gap_;
};

constexpr double kForce = 0.25, kGap = 0.1;

int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

std::string scratch(const std::string& name) {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const std::string dir =
      (fs::temp_directory_path() / ("jamflow_test_kind_np" + std::to_string(size) + "_" + name)).string();
  if (world_rank() == 0) fs::remove_all(dir);
  MPI_Barrier(MPI_COMM_WORLD);
  return dir;
}

/// A short stress-controlled run of the default scene, with a snapshot at the end.
int run(const std::string& dir, double push) {
  const config::Scene scene = config::load_scene(std::string(JAMFLOW_SOURCE_DIR) + "/scenes/default.toml",
                                                 {"shear.strain=0.004", "output.data_interval=0.001",
                                                  "output.snapshot_interval=0.004", "output.checkpoint_interval=0"});
  simulation::RunOptions o;
  o.out_dir = dir;
  o.quiet = true;
  o.petsc_prefix = "";
  if (push >= 0.0) o.extra_forces.push_back(std::make_shared<const ConstantPush>(push, kGap));
  return simulation::run_scene(MPI_COMM_WORLD, scene, o);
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
  m.forces.push_back(std::make_shared<const ConstantPush>(kForce, kGap));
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

  // summary.json keys it by name.
  std::ifstream sj(pushed + "/summary.json");
  const nlohmann::json j = nlohmann::json::parse(sj);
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
