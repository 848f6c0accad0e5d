// Load balancing by measured speed (decomposition.balance = "time"): shares proportional to
// the speeds, METIS partitions that meet unequal target shares, and the collective check.
#include <gtest/gtest.h>
#include <mpi.h>

#include <numeric>

#include "jamflow/parallel/balance.hpp"
#include "jamflow/parallel/decomposition.hpp"

using namespace jamflow;

TEST(Balance, SharesAreProportionalToTheMeasuredSpeeds) {
  // Equal work, rank 1 twice as slow: it should own a third.
  auto s = parallel::shares_from_speeds({1.0, 2.0}, {100.0, 100.0});
  EXPECT_NEAR(s[0], 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(s[1], 1.0 / 3.0, 1e-12);
  // Speeds 300/1, 100/1, 100/2: shares 300:100:50 of 450.
  s = parallel::shares_from_speeds({1.0, 1.0, 2.0}, {300.0, 100.0, 100.0});
  EXPECT_NEAR(s[0], 300.0 / 450.0, 1e-12);
  EXPECT_NEAR(s[1], 100.0 / 450.0, 1e-12);
  EXPECT_NEAR(s[2], 50.0 / 450.0, 1e-12);
  // No time measured anywhere: keep the work shares.
  s = parallel::shares_from_speeds({0.0, 0.0}, {30.0, 10.0});
  EXPECT_NEAR(s[0], 0.75, 1e-12);
}

TEST(Balance, PartitionMeetsUnequalTargetShares) {
  Box box{20.0, 24.0, 24.0};
  const auto grid = parallel::ColumnGrid::for_box(box, 2.0);
  const std::vector<int> weights(grid.count(), 9);  // uniform columns
  const double total = std::accumulate(weights.begin(), weights.end(), 0.0) + grid.count();
  for (const std::vector<double>& shares :
       {std::vector<double>{0.3, 0.7}, std::vector<double>{0.5, 0.5}, std::vector<double>{0.2, 0.3, 0.5}}) {
    const auto part = parallel::partition_columns(grid, weights, static_cast<int>(shares.size()), shares);
    std::vector<double> got(shares.size(), 0.0);
    for (int c = 0; c < grid.count(); ++c) got[part[c]] += weights[c] + 1.0;
    for (std::size_t p = 0; p < shares.size(); ++p)
      EXPECT_NEAR(got[p] / total, shares[p], 0.03) << "part " << p << " of " << shares.size();
  }
}

TEST(Balance, CheckWaitsForTheIntervalAndProposesSharesFromTimes) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  parallel::TimeBalancer b(MPI_COMM_WORLD, 4, 1.05);
  // Rank r takes (1 + r) ms per step for 100 particles: its speed is 100 / (1 + r).
  for (int step = 0; step < 3; ++step) {
    b.record(1e-3 * (1 + rank), 100.0);
    EXPECT_TRUE(b.check().empty()) << "before the interval";
  }
  b.record(1e-3 * (1 + rank), 100.0);
  const auto shares = b.check();
  if (size == 1) {
    EXPECT_TRUE(shares.empty()) << "one rank is never unbalanced";
    return;
  }
  ASSERT_EQ(static_cast<int>(shares.size()), size);
  double inv_sum = 0.0;
  for (int r = 0; r < size; ++r) inv_sum += 1.0 / (1 + r);
  for (int r = 0; r < size; ++r) EXPECT_NEAR(shares[r], (1.0 / (1 + r)) / inv_sum, 1e-12);
  EXPECT_NEAR(b.last_imbalance(), size / (0.5 * (size + 1)) * 1.0, 1e-12);  // max (size) / mean ((size+1)/2)
  // Equal times afterwards: under the threshold, no new shares.
  for (int step = 0; step < 4; ++step) b.record(1e-3, 100.0);
  EXPECT_TRUE(b.check().empty());
  EXPECT_NEAR(b.last_imbalance(), 1.0, 1e-12);
}
