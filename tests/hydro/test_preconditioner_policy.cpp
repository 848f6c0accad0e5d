// PreconditionerPolicy's decisions (docs/solver.md, "Preconditioner lag", "Breakdown fallback",
// "Overlap") and SolverOptions' checks: no PETSc solve, the expected sequences written out.
#include <gtest/gtest.h>
#include <petscsys.h>

#include <stdexcept>
#include <vector>

#include "jamflow/hydro/preconditioner_policy.hpp"
#include "jamflow/hydro/solver_options.hpp"

using jamflow::hydro::PcStage;
using jamflow::hydro::PcType;
using jamflow::hydro::PreconditionerKind;
using jamflow::hydro::PreconditionerPolicy;
using jamflow::hydro::SolverOptions;

namespace {
// Reuse decisions of `n` successive assemblies.
std::vector<bool> reuses(PreconditionerPolicy& p, int n) {
  std::vector<bool> out;
  for (int k = 0; k < n; ++k) out.push_back(p.on_assembly().reuse);
  return out;
}
}  // namespace

TEST(PreconditionerPolicy, LagSetsUpAtEveryLagthAssemblyAndRestartSetsUpNext) {
  PreconditionerPolicy p(PreconditionerKind::block_icc, 3);
  EXPECT_EQ(reuses(p, 7), (std::vector<bool>{false, true, true, false, true, true, false}));
  p.restart();  // a new structure: the next assembly sets up, whatever the count
  EXPECT_EQ(reuses(p, 4), (std::vector<bool>{false, true, true, false}));
  PreconditionerPolicy every(PreconditionerKind::point_block_jacobi, 1);
  EXPECT_EQ(reuses(every, 3), (std::vector<bool>{false, false, false}));
}

TEST(PreconditionerPolicy, ForcedReuseKeepsTheSetupAndDoesNotAdvanceTheLag) {
  PreconditionerPolicy p(PreconditionerKind::block_icc, 2);
  EXPECT_FALSE(p.on_assembly().reuse);  // predictor: set up
  p.force_reuse(true);
  EXPECT_TRUE(p.on_assembly().reuse);  // corrector: the predictor's
  p.force_reuse(false);
  EXPECT_TRUE(p.on_assembly().reuse);   // next predictor: lagged (the corrector did not count)
  EXPECT_FALSE(p.on_assembly().reuse);  // and the one after sets up
}

TEST(PreconditionerPolicy, BreakdownFallsBackToTheShiftedFactorThenPointBlockJacobiUntilRestart) {
  PreconditionerPolicy p(PreconditionerKind::block_icc, 2);
  PreconditionerPolicy::Fallback f;
  ASSERT_TRUE(p.on_breakdown(true, f));
  EXPECT_EQ(f.stage, PcStage::shifted);
  EXPECT_TRUE(f.warn);
  // In the shifted stage a new setup refreshes the shifted copy first.
  const auto d = p.on_assembly();
  EXPECT_FALSE(d.reuse);
  EXPECT_TRUE(d.refresh_shift);
  ASSERT_TRUE(p.on_breakdown(true, f));
  EXPECT_EQ(f.stage, PcStage::point_block_jacobi);
  EXPECT_FALSE(p.on_breakdown(true, f));  // nothing is left: the solve fails
  p.force_reuse(true);
  EXPECT_FALSE(p.on_assembly().reuse);  // point-block Jacobi is always set up again (cheap)
  p.force_reuse(false);
  EXPECT_EQ(p.fallbacks(), 2);
  EXPECT_TRUE(p.restart());  // a fallback was active: the configured PC comes back
  EXPECT_EQ(p.stage(), PcStage::configured);
  EXPECT_FALSE(p.restart());
}

TEST(PreconditionerPolicy, AnUnfactoredPreconditionerSkipsTheShiftedStageAndOnlyTwoFallbacksWarn) {
  PreconditionerPolicy p(PreconditionerKind::block_icc, 1);
  PreconditionerPolicy::Fallback f;
  ASSERT_TRUE(p.on_breakdown(false, f));
  EXPECT_EQ(f.stage, PcStage::point_block_jacobi);
  EXPECT_TRUE(f.warn);
  p.restart();
  ASSERT_TRUE(p.on_breakdown(true, f));
  EXPECT_TRUE(f.warn);  // the second fallback of the run
  p.restart();
  ASSERT_TRUE(p.on_breakdown(true, f));
  EXPECT_FALSE(f.warn);  // near jamming it recurs at every rebuild: said twice only
  EXPECT_EQ(p.fallbacks(), 3);
}

TEST(PreconditionerPolicy, InitialTypeFollowsTheKindAndTheOverlap) {
  EXPECT_EQ(PreconditionerPolicy(PreconditionerKind::point_block_jacobi, 1).initial_type(true),
            PcType::point_block_jacobi);
  EXPECT_EQ(PreconditionerPolicy(PreconditionerKind::block_icc, 1).initial_type(false), PcType::block_jacobi);
  EXPECT_EQ(PreconditionerPolicy(PreconditionerKind::block_icc, 1).initial_type(true), PcType::additive_schwarz);
  EXPECT_THROW(PreconditionerPolicy(PreconditionerKind::block_icc, 0), std::invalid_argument);
}

TEST(PreconditionerPolicy, SchwarzBlockIsTheOwnRowsAndTheOverlapSorted) {
  const auto overlap = jamflow::hydro::normalised_overlap({9, 2, 9, 7, 2});
  EXPECT_EQ(overlap, (std::vector<PetscInt>{2, 7, 9}));
  EXPECT_EQ(jamflow::hydro::schwarz_block(overlap, 4, 3), (std::vector<PetscInt>{2, 4, 5, 6, 7, 9}));
}

TEST(SolverOptions, DefaultsAreValidAndOutOfRangeValuesAreRefused) {
  const SolverOptions defaults;
  EXPECT_NO_THROW(defaults.validate());
  auto refused = [](auto change) {
    SolverOptions o;
    change(o);
    EXPECT_THROW(o.validate(), std::invalid_argument);
  };
  refused([](SolverOptions& o) { o.rtol = 0.0; });
  refused([](SolverOptions& o) { o.rtol = 1.0; });
  refused([](SolverOptions& o) { o.max_iterations = 0; });
  refused([](SolverOptions& o) { o.guess_depth = 0; });
  refused([](SolverOptions& o) { o.pc_lag = 0; });
  refused([](SolverOptions& o) { o.overlap_width = -1.0; });
  refused([](SolverOptions& o) { o.overlap_width = 1.5; });  // needs block_icc
  SolverOptions schwarz;
  schwarz.preconditioner = PreconditionerKind::block_icc;
  schwarz.overlap_width = 1.5;
  EXPECT_NO_THROW(schwarz.validate());
}
