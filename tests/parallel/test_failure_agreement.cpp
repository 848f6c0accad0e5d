// The failure agreement (docs/architecture.md, "Failure protocol"): a stage that fails on one
// rank throws the same AgreedFailure on every rank (lowest failing rank, its stage and its
// message); a failure on every rank names no rank; a stage that fails nowhere returns its
// value; a rank that failed early in a stage meets the others' agreement of a finer stage.
#include <gtest/gtest.h>
#include <mpi.h>

#include <stdexcept>
#include <string>

#include "jamflow/parallel/failure_agreement.hpp"

#include "support/mpi_world.hpp"

using jamflow::parallel::AgreedFailure;
using jamflow::parallel::FailureAgreement;
using jamflow::parallel::Stage;
using jamflow::testing_support::world_rank;
using jamflow::testing_support::world_size;

TEST(FailureAgreement, NoFailureReturnsTheValueOnEveryRank) {
  FailureAgreement a(MPI_COMM_WORLD, "test");
  EXPECT_EQ(a.run(Stage::pairs, [] { return 42; }), 42);
  int calls = 0;
  a.run(Stage::output, [&] { ++calls; });
  EXPECT_EQ(calls, 1);
}

TEST(FailureAgreement, OneRankFailingStopsEveryRankWithItsMessage) {
  const int size = world_size(), me = world_rank();
  FailureAgreement a(MPI_COMM_WORLD, "jamflow run");
  a.set_position(7, 0.25);
  const int failing = size - 1;
  try {
    a.run(Stage::assembly, [&] {
      if (me == failing) throw std::runtime_error("disk on fire");
      return 1;
    });
    ADD_FAILURE() << "rank " << me << " did not throw";
  } catch (const AgreedFailure& e) {
    EXPECT_EQ(e.rank(), size > 1 ? failing : -1);  // one rank of one: every rank failed
    EXPECT_EQ(e.stage(), Stage::assembly);
    EXPECT_STREQ(e.what(), "disk on fire");
    const std::string line = a.message(e.rank(), e.stage(), e.what());
    if (size > 1)
      EXPECT_EQ(line, "jamflow run: rank " + std::to_string(failing) +
                          " failed at strain 0.25, step 7 (assembly): disk on fire");
    else
      EXPECT_EQ(line, "jamflow run: failed at strain 0.25, step 7: disk on fire");
  }
}

TEST(FailureAgreement, EveryRankFailingNamesNoRankAndTakesRankZerosMessage) {
  const int me = world_rank();
  FailureAgreement a(MPI_COMM_WORLD, "p");
  try {
    a.run(Stage::solve, [&] { throw std::runtime_error("diverged on " + std::to_string(me)); });
    ADD_FAILURE() << "no throw";
  } catch (const AgreedFailure& e) {
    EXPECT_EQ(e.rank(), -1);
    EXPECT_STREQ(e.what(), "diverged on 0");
  }
}

TEST(FailureAgreement, AnEarlyFailureMeetsTheAgreementOfAFinerStage) {
  // The last rank fails before the outer stage's work; the others reach the inner agreement
  // first. All agreements are alike, so they meet, and every rank names the failing stage.
  const int size = world_size(), me = world_rank();
  if (size == 1) GTEST_SKIP() << "needs 2 ranks";
  FailureAgreement a(MPI_COMM_WORLD, "p");
  a.set_injector([&](Stage s, bool at_start) {
    if (me == size - 1 && s == Stage::solve && at_start) throw std::runtime_error("early");
  });
  try {
    a.run(Stage::solve, [&] { a.run(Stage::assembly, [] {}); });
    ADD_FAILURE() << "no throw";
  } catch (const AgreedFailure& e) {
    EXPECT_EQ(e.rank(), size - 1);
    EXPECT_EQ(e.stage(), Stage::solve);
    EXPECT_STREQ(e.what(), "early");
  }
  // Afterwards the agreements are aligned again.
  a.set_injector({});
  EXPECT_EQ(a.run(Stage::pairs, [] { return 3; }), 3);
}
