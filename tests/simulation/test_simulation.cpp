// End-to-end checks of the stress-controlled engine against published values and
// against itself on other rank counts:
//  - LF_DEM's published regression case (data/reference/README.md): N = 200, phi = 0.45,
//    sigma = 5 sigma0, in LF_DEM's Y^M stresslet convention;
//  - the imposed stress is reproduced at every output row;
//  - the same scene and rank count give the same trajectory bitwise;
//  - 1 rank and the whole communicator agree to solver tolerance.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "jamflow/config/scene.hpp"
#include "jamflow/io/atomic_file.hpp"
#include "jamflow/simulation/model_from_scene.hpp"
#include "jamflow/simulation/run.hpp"
#include "jamflow/simulation/statistics.hpp"

#include "support/mpi_world.hpp"

using namespace jamflow;
namespace fs = std::filesystem;
using jamflow::testing_support::fresh_world_dir;
using jamflow::testing_support::world_rank;
using jamflow::testing_support::world_size;

namespace {

std::string scratch(const std::string& name) { return fresh_world_dir("sim", name); }

std::vector<simulation::RheologyRow> read_rows(const std::string& dir) {
  std::ifstream f(dir + "/rheology.csv");
  std::string line;
  std::getline(f, line);  // header
  std::vector<std::string> header;
  {
    std::stringstream hs(line);
    std::string c;
    while (std::getline(hs, c, ',')) header.push_back(c);
  }
  const std::size_t n_parts = simulation::contributions_of_header(header).size();
  std::vector<simulation::RheologyRow> rows;
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(simulation::from_cells(cells, n_parts));
  }
  return rows;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  return {std::istreambuf_iterator<char>(f), {}};
}

config::Scene reference_scene(const std::vector<std::string>& overrides = {}) {
  return simulation::load_scene(std::string(JAMFLOW_SOURCE_DIR) + "/scenes/lfdem_check.toml", overrides);
}

int run(MPI_Comm comm, const config::Scene& scene, const std::string& dir) {
  simulation::RunOptions o;
  o.out_dir = dir;
  o.quiet = true;
  o.petsc_prefix = "";
  return simulation::run_scene(comm, scene, o);
}

/// Runs `scene` on rank 0 alone into `one`, then on all ranks into `all`; true if both
/// finished. Rank 0's outcome is broadcast first, so a failed one-rank run cannot leave the
/// other ranks waiting for it.
bool run_one_rank_then_all(const config::Scene& scene, const std::string& one, const std::string& all) {
  int finished = 1;
  if (world_rank() == 0) finished = run(MPI_COMM_SELF, scene, one) == simulation::kFinished;
  MPI_Bcast(&finished, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return finished && run(MPI_COMM_WORLD, scene, all) == simulation::kFinished;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

/// The rheology rows of two runs: same count, rate and eta_r to 1e-6 (solver tolerance).
void expect_same_rows(const std::vector<simulation::RheologyRow>& a, const std::vector<simulation::RheologyRow>& ref) {
  ASSERT_EQ(a.size(), ref.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_LT(rel(a[k].rate, ref[k].rate), 1e-6) << "row " << k;
    EXPECT_LT(rel(a[k].eta_r, ref[k].eta_r), 1e-6) << "row " << k;
  }
}

}  // namespace

TEST(LfdemReference, StressControlledRunMatchesPublishedValues) {
  const std::string dir = scratch("reference");
  ASSERT_EQ(run(MPI_COMM_WORLD, reference_scene(), dir), simulation::kFinished);
  const auto rows = read_rows(dir);
  ASSERT_EQ(rows.size(), 11u);  // strain 0, 0.001, ..., 0.01
  const auto& r0 = rows.front();
  // Published by LF_DEM's authors (data/reference/README.md); LF_DEM's N1 = s_xx - s_zz and
  // N2 = s_zz - s_yy with z the gradient are our s_xx - s_yy and s_yy - s_zz.
  EXPECT_LT(rel(r0.rate, 1.08058), 1e-3) << r0.rate;
  EXPECT_LT(rel(r0.eta_r, 4.62714), 1e-3) << r0.eta_r;
  // Contributions in the order of pairs::contribution_names: hydrodynamic, contact, repulsion, attraction.
  ASSERT_EQ(r0.eta_parts.size(), 4u);
  EXPECT_LT(rel(r0.eta_parts[0], 4.62741), 1e-3) << r0.eta_parts[0];
  EXPECT_LT(rel(r0.eta_parts[2], -0.000481679 + 0.00021242), 1e-2) << r0.eta_parts[2];
  EXPECT_LT(rel(r0.N1 / r0.rate, -0.102812), 1e-3) << r0.N1 / r0.rate;
  EXPECT_LT(rel(r0.N2 / r0.rate, -0.0637103), 1e-3) << r0.N2 / r0.rate;
  EXPECT_LT(rel(r0.pressure, 0.136904), 1e-3) << r0.pressure;
  EXPECT_LT(rel(r0.min_gap, 0.0575972), 1e-5) << r0.min_gap;
  const auto& r1 = rows.back();
  EXPECT_NEAR(r1.strain, 0.01, 1e-9);
  EXPECT_LT(rel(r1.rate, 1.08108), 1e-3) << r1.rate;
  EXPECT_LT(rel(r1.eta_r, 4.62499), 1e-3) << r1.eta_r;
}

TEST(LfdemReference, RateControlAtThePublishedRateGivesTheImposedStress) {
  // The unit check of the physics issue: imposing LF_DEM's published rate 1.08058 (in
  // F_R/(6 pi eta0 a^2) = sigma0/eta0) must give back sigma = 5 sigma0 and eta_r = 4.62714.
  const std::string dir = scratch("rate_control");
  auto scene = reference_scene({"shear.control=\"rate\"", "shear.rate=1.08058", "contact.stiffness=\"fixed\"",
                                "contact.kn=1326.2911924324612", "shear.strain=0.001"});
  ASSERT_EQ(run(MPI_COMM_WORLD, scene, dir), simulation::kFinished);
  const auto r0 = read_rows(dir).front();
  EXPECT_NEAR(r0.rate, 1.08058, 1e-12);
  EXPECT_LT(rel(r0.stress, 5.0), 1e-4) << r0.stress;
  EXPECT_LT(rel(r0.eta_r, 4.62714), 1e-4) << r0.eta_r;
}

TEST(LfdemReference, TextbookRotationalStressletValueIsReported) {
  // Not a published number: the Jeffrey (1992) Y^H convention changes the stresslet split
  // of unequal pairs. Print it, and check the difference is small and of known origin.
  const std::string dir = scratch("textbook");
  ASSERT_EQ(run(MPI_COMM_WORLD, reference_scene({"lubrication.rotational_stresslet=jeffrey", "shear.strain=0.001"}),
                dir),
            simulation::kFinished);
  const auto rows = read_rows(dir);
  if (world_rank() == 0)
    std::printf("[ textbook ] eta_r(strain 0) with Jeffrey's Y^H: %.6f (LF_DEM convention: 4.62714)\n", rows[0].eta_r);
  EXPECT_LT(rel(rows[0].eta_r, 4.62714), 0.05);
}

TEST(StressControl, ImposedStressIsReproducedAtEveryOutput) {
  const std::string dir = scratch("imposed");
  auto scene = reference_scene({"shear.stress=2.5", "lubrication.drag=1", "shear.strain=0.005"});
  ASSERT_EQ(run(MPI_COMM_WORLD, scene, dir), simulation::kFinished);
  for (const auto& r : read_rows(dir)) EXPECT_LT(rel(r.stress, 2.5), 1e-6) << "strain " << r.strain;
}

TEST(Determinism, SameSceneAndRankCountGiveTheSameTrajectoryBitwise) {
  const std::string a = scratch("det_a"), b = scratch("det_b");
  auto scene = reference_scene({"shear.strain=0.004"});
  ASSERT_EQ(run(MPI_COMM_WORLD, scene, a), simulation::kFinished);
  ASSERT_EQ(run(MPI_COMM_WORLD, scene, b), simulation::kFinished);
  if (world_rank() == 0) {
    const std::string ta = slurp(a + "/rheology.csv"), tb = slurp(b + "/rheology.csv");
    EXPECT_FALSE(ta.empty());
    EXPECT_EQ(ta, tb);
  }
}

TEST(Determinism, OneRankAndAllRanksAgreeToSolverTolerance) {
  if (world_size() < 2) GTEST_SKIP() << "needs at least 2 ranks";
  const std::string one = scratch("one_rank"), all = scratch("all_ranks");
  auto scene = reference_scene({"shear.strain=0.004", "lubrication.drag=1"});
  ASSERT_TRUE(run_one_rank_then_all(scene, one, all));
  if (world_rank() == 0) {
    const auto r1 = read_rows(one), rn = read_rows(all);
    expect_same_rows(rn, r1);
    ASSERT_EQ(r1.size(), rn.size());
    for (std::size_t k = 0; k < r1.size(); ++k)
      EXPECT_LT(std::abs(rn[k].N2 - r1[k].N2), 1e-6 * std::abs(r1[k].stress)) << "row " << k;
  }
}

TEST(LoadBalance, TimeBalancedRunRepartitionsAndAgreesWithOneRankToSolverTolerance) {
  // decomposition.balance = "time" moves particles between ranks by measured speed; with
  // threshold 1 it repartitions at every check. Physics must not notice: the rows agree with
  // a one-rank run to solver tolerance, as in OneRankAndAllRanksAgreeToSolverTolerance.
  if (world_size() < 2) GTEST_SKIP() << "needs at least 2 ranks";
  const std::string one = scratch("balance_one"), all = scratch("balance_all");
  auto scene = reference_scene({"shear.strain=0.004", "lubrication.drag=1", "decomposition.balance=\"time\"",
                                "decomposition.balance_interval=3", "decomposition.balance_threshold=1"});
  ASSERT_TRUE(run_one_rank_then_all(scene, one, all));
  if (world_rank() != 0) return;
  const auto t = nlohmann::json::parse(slurp(all + "/timings.json"));
  EXPECT_GT(t.at("rebalances").get<int>(), 0);
  double owned = 0;
  for (const auto& r : t.at("per_rank")) owned += r.at("owned").get<double>();
  EXPECT_EQ(owned, 200.0);
  expect_same_rows(read_rows(all), read_rows(one));
}

TEST(MatrixStructure, ANarrowMarginRestructuresAndGivesTheFullSkinTrajectory) {
  // neighbour.matrix_margin only decides which zero blocks the resistance matrix stores and
  // when its structure is redrawn; a pair entering lubrication range outside the structure
  // would throw. A narrow margin must redraw the structure during the run and give the
  // trajectory of the full-skin structure (redrawn only at list rebuilds) to solver tolerance.
  const std::string narrow = scratch("margin_narrow"), full = scratch("margin_full");
  const std::vector<std::string> common = {"shear.strain=0.008", "lubrication.drag=1"};
  auto with = [&](const std::string& margin) {
    auto o = common;
    o.push_back("neighbour.matrix_margin=" + margin);
    return reference_scene(o);
  };
  ASSERT_EQ(run(MPI_COMM_WORLD, with("0.03"), narrow), simulation::kFinished);
  ASSERT_EQ(run(MPI_COMM_WORLD, with("0.4"), full), simulation::kFinished);
  if (world_rank() != 0) return;
  const auto tn = nlohmann::json::parse(slurp(narrow + "/timings.json"));
  const auto tf = nlohmann::json::parse(slurp(full + "/timings.json"));
  EXPECT_GT(tn.at("restructures").get<int>(), 0);
  EXPECT_EQ(tf.at("restructures").get<int>(), 0);
  expect_same_rows(read_rows(narrow), read_rows(full));
}

TEST(Timings, PerRankLoadsCoverEveryParticleOnce) {
  // timings.json's per-rank owned counts partition the N particles; every rank of a
  // multi-rank run holds ghosts (the halo of a periodic box), and the imbalance is max/mean.
  const std::string dir = scratch("timings");
  ASSERT_EQ(run(MPI_COMM_WORLD, reference_scene({"shear.strain=0.002"}), dir), simulation::kFinished);
  if (world_rank() != 0) return;
  const auto t = nlohmann::json::parse(slurp(dir + "/timings.json"));
  ASSERT_EQ(t.at("per_rank").size(), static_cast<std::size_t>(world_size()));
  double owned = 0, owned_max = 0;
  for (const auto& r : t.at("per_rank")) {
    owned += r.at("owned").get<double>();
    owned_max = std::max(owned_max, r.at("owned").get<double>());
    if (world_size() > 1) {
      EXPECT_GT(r.at("ghosts").get<double>(), 0.0);
    }
    EXPECT_GE(r.at("seconds").at("solve").get<double>(), 0.0);
  }
  EXPECT_EQ(owned, 200.0);  // scenes/lfdem_check.toml
  EXPECT_DOUBLE_EQ(t.at("imbalance").at("owned").get<double>(), owned_max * world_size() / owned);
  EXPECT_GE(t.at("seconds").at("halo").get<double>(), 0.0);
  // Every step's dt was set by exactly one rule of the step rule (docs/integrator.md); in this
  // contact-free flow the displacement rule, never the error controller (test_step_control).
  long long limited = 0;
  for (const char* rule : {"displacement", "sliding", "advection", "error", "max_dt"})
    limited += t.at("dt_limits").at(rule).get<long long>();
  EXPECT_EQ(limited, t.at("steps").get<long long>());
  EXPECT_GT(t.at("dt_limits").at("displacement").get<long long>(), 0);
  EXPECT_EQ(t.at("dt_limits").at("error").get<long long>(), 0);
}

TEST(Timings, CutPairsAreTheOnesListedOnTwoRanks) {
  // A pair cut by the decomposition is listed by both ranks that hold one of its particles,
  // every other pair by one: sum(pairs) - sum(cut_pairs)/2 is the one-rank list of the same
  // configuration (the runs are too short to rebuild their lists).
  if (world_size() < 2) GTEST_SKIP() << "needs at least 2 ranks";
  const std::string one = scratch("cut_one"), all = scratch("cut_all");
  const auto scene = reference_scene({"shear.strain=0.0005"});
  ASSERT_TRUE(run_one_rank_then_all(scene, one, all));
  if (world_rank() != 0) return;
  const auto t1 = nlohmann::json::parse(slurp(one + "/timings.json"));
  const auto tp = nlohmann::json::parse(slurp(all + "/timings.json"));
  ASSERT_EQ(t1.at("rebuilds"), tp.at("rebuilds"));
  const auto& r1 = t1.at("per_rank").at(0);
  EXPECT_EQ(r1.at("cut_pairs").get<double>(), 0.0);
  double pairs = 0, cut = 0;
  for (const auto& r : tp.at("per_rank")) {
    pairs += r.at("pairs").get<double>();
    cut += r.at("cut_pairs").get<double>();
    EXPECT_GT(r.at("cut_pairs").get<double>(), 0.0);
  }
  EXPECT_EQ(pairs - cut / 2, r1.at("pairs").get<double>());
}

TEST(Determinism, ImplicitContactsAgreeBetweenOneRankAndAllRanks) {
  // integrator.implicit_contacts at a sheared contact network (bench/testdata/states/N500_s1,
  // kn fixed at its 403.5 F0/a): the implicit share is a per-pair scaling of the dashpot,
  // computed alike on every rank, so 1 rank and the whole communicator agree to solver
  // tolerance, as the explicit step does.
  const std::string one = scratch("implicit_one"), all = scratch("implicit_all");
  const std::string state = std::string(JAMFLOW_SOURCE_DIR) + "/bench/testdata/states/N500_s1/final_configuration.dat";
  auto scene =
      simulation::load_scene(std::string(JAMFLOW_SOURCE_DIR) + "/scenes/validation.toml",
                             {"particles.configuration=" + state, "contact.stiffness=fixed", "contact.kn=403.53607",
                              "shear.strain=0.0003", "output.data_interval=0.0001", "output.checkpoint_interval=0",
                              "solver.ksp_rtol=1e-10", "integrator.implicit_contacts=true"});
  ASSERT_TRUE(run_one_rank_then_all(scene, one, all));
  if (world_rank() != 0) return;
  expect_same_rows(read_rows(all), read_rows(one));
}

TEST(TargetError, ARunEndsOnceItsErrorIsReachedAndNotBefore) {
  // statistics.target_error ends a flowing run early, with end_reason "target_error" and the
  // summary's error bar within the target; a target it cannot reach lets it run to its strain.
  const std::string early = scratch("target_early"), full = scratch("target_full");
  const std::vector<std::string> common = {"shear.strain=0.004", "output.data_interval=0.0001", "statistics.blocks=4",
                                           "statistics.min_strain=0.002"};
  auto with = [&](const std::string& target) {
    auto o = common;
    o.push_back("statistics.target_error=" + target);
    return reference_scene(o);
  };
  ASSERT_EQ(run(MPI_COMM_WORLD, with("0.5"), early), simulation::kFinished);
  ASSERT_EQ(run(MPI_COMM_WORLD, with("1e-12"), full), simulation::kFinished);
  if (world_rank() != 0) return;
  const auto a = nlohmann::json::parse(slurp(early + "/summary.json"));
  const auto b = nlohmann::json::parse(slurp(full + "/summary.json"));
  EXPECT_EQ(a.at("end_reason"), "target_error");
  EXPECT_EQ(a.at("state"), "flowing");
  EXPECT_GE(a.at("strain").get<double>(), 0.002 - 1e-9);
  EXPECT_LT(a.at("strain").get<double>(), 0.004 - 1e-6);
  const double mean = a.at("eta_r").at("mean"), err = a.at("eta_r").at("stderr");
  EXPECT_LE(err, 0.5 * mean);
  EXPECT_EQ(b.at("end_reason"), "strain");
  EXPECT_NEAR(b.at("strain").get<double>(), 0.004, 1e-6);
}

TEST(Continuation, ARunStartsFromTheShiftedConfigurationAnotherEndedWith) {
  // A stress sweep starts each point from its neighbour's final_configuration.dat, whose
  // Lees-Edwards shift must be kept: the continued run's first row is the same configuration
  // (same minimum gap, no overlap) as the last row of the run it continues.
  const std::string a = scratch("cont_a"), b = scratch("cont_b");
  auto first = reference_scene({"shear.strain=0.003", "lubrication.drag=1"});
  ASSERT_EQ(run(MPI_COMM_WORLD, first, a), simulation::kFinished);
  auto second = reference_scene({"shear.strain=0.002", "lubrication.drag=1", "shear.stress=20",
                                 "particles.configuration=\"" + a + "/final_configuration.dat\""});
  ASSERT_EQ(run(MPI_COMM_WORLD, second, b), simulation::kFinished);
  if (world_rank() == 0) {
    const auto ra = read_rows(a), rb = read_rows(b);
    EXPECT_NEAR(rb.front().strain, 0.0, 1e-15);
    EXPECT_NEAR(rb.front().min_gap, ra.back().min_gap, 1e-9);
    EXPECT_NEAR(rb.back().strain, 0.002, 1e-5);  // end point passed by O(dt^2) after the stress step
  }
}
