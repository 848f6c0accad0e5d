// Tests of the decomposition predictor (bench/decomposition_predictor.hpp).
// - parallel::owners_near (shared by the halo and the predictor) agrees with ColumnDecomposition::ranks_near (the code
// the real halo uses) for
//   several 4-part owner tables on a 4-rank communicator (registered under mpiexec -np 4);
// - owners_near agrees with a brute-force periodic interval-overlap test of every column;
// - ghost / partner / column counts of a two-stripe split of a particle lattice equal the
//   counts derived by hand from the halo geometry;
// - the summary and the ideal halo ratios reproduce hand-computed values.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "decomposition_predictor.hpp"

namespace {
using namespace jamflow;
using jamflow::parallel::ColumnDecomposition;
using jamflow::parallel::ColumnGrid;

const Box kBox{20.0, 17.0, 23.0};  // ny = 8, nz = 11 columns of width 2.125 x 2.0909

std::vector<std::vector<int>> owner_tables(const ColumnGrid& grid, int nparts) {
  std::vector<std::vector<int>> tables;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, nparts - 1);
  std::vector<int> random(grid.count()), stripes(grid.count()), checker(grid.count());
  for (int iy = 0; iy < grid.ny; ++iy)
    for (int iz = 0; iz < grid.nz; ++iz) {
      const int c = grid.index(iy, iz);
      random[c] = pick(rng);
      stripes[c] = iy * nparts / grid.ny;
      checker[c] = (iy + 2 * iz) % nparts;
    }
  std::vector<int> weights(grid.count());
  for (int& w : weights) w = pick(rng) * 5;
  tables = {random, stripes, checker, parallel::partition_columns(grid, weights, nparts)};
  return tables;
}

std::vector<Vec3> probe_points(const ColumnGrid& grid, const Box& box) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uy(0.0, box.ly), uz(0.0, box.lz);
  std::vector<Vec3> pts;
  for (int k = 0; k < 3000; ++k) pts.push_back({1.0, uy(rng), uz(rng)});
  // Points exactly on column edges and at the box origin: floor() ties.
  for (int iy = 0; iy < grid.ny; ++iy) pts.push_back({0.0, iy * grid.wy, 0.5 * grid.wz});
  for (int iz = 0; iz < grid.nz; ++iz) pts.push_back({0.0, 0.5 * grid.wy, iz * grid.wz});
  pts.push_back({0.0, 0.0, 0.0});
  return pts;
}

const std::vector<double> kHalfWidths{0.3, 1.0, 2.0909090909090908, 3.9, 9.0, 30.0};

TEST(PartsNear, MatchesColumnDecompositionRanksNear) {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size != 4) GTEST_SKIP() << "the cross-check needs 4 ranks (registered under mpiexec -np 4)";
  ColumnDecomposition dec(MPI_COMM_WORLD, kBox, 2.0);
  const ColumnGrid& grid = dec.grid();
  ASSERT_EQ(grid.ny, 8);
  ASSERT_EQ(grid.nz, 11);
  std::vector<int> expected, got;
  for (const auto& table : owner_tables(grid, 4)) {
    dec.assign_owners(table);
    for (const Vec3& x : probe_points(grid, kBox))
      for (double h : kHalfWidths) {
        dec.ranks_near(x, h, expected);
        parallel::owners_near(grid, table, x, h, got);
        ASSERT_EQ(got, expected) << "y=" << x.y << " z=" << x.z << " h=" << h;
      }
  }
}

/// Does the closed interval [c-h, c+h] meet the half-open cell [i w, (i+1) w) of a period L?
bool interval_meets_cell(double c, double h, int i, double w, double period) {
  const int images = static_cast<int>(std::ceil(h / period)) + 1;
  for (int k = -images; k <= images; ++k) {
    const double lo = i * w + k * period, hi = (i + 1) * w + k * period;
    if (c - h < hi && c + h >= lo) return true;
  }
  return false;
}

TEST(PartsNear, MatchesBruteForceOverlapOfEveryColumn) {
  const ColumnGrid grid = ColumnGrid::for_box(kBox, 2.0);
  std::vector<int> got;
  for (const auto& table : owner_tables(grid, 5))
    for (const Vec3& x : probe_points(grid, kBox))
      for (double h : kHalfWidths) {
        std::set<int> expected;
        for (int iy = 0; iy < grid.ny; ++iy)
          for (int iz = 0; iz < grid.nz; ++iz)
            if (interval_meets_cell(x.y, h, iy, grid.wy, kBox.ly) && interval_meets_cell(x.z, h, iz, grid.wz, kBox.lz))
              expected.insert(table[grid.index(iy, iz)]);
        parallel::owners_near(grid, table, x, h, got);
        ASSERT_EQ(got, std::vector<int>(expected.begin(), expected.end())) << "y=" << x.y << " z=" << x.z << " h=" << h;
      }
}

TEST(PartStatistics, TwoStripesOfALatticeMatchTheHaloGeometry) {
  // Cube L = 20, 10 x 10 columns of width 2; part 0 owns y in [0, 10), part 1 y in [10, 20).
  // Lattice: y layers at 0.25 + 0.5 j (40 layers), 2 x values x 4 z values = 8 per layer.
  // With h = 1.3 a part-1 particle is a ghost of part 0 when y - h < 10 or y + h >= 20,
  // i.e. y in [10, 11.3) or [18.7, 20): 3 + 3 layers = 48 ghosts; the same for part 1 by
  // symmetry. Each part owns 20 layers = 160 particles and 50 columns; 1 partner each.
  const Box box{20.0, 20.0, 20.0};
  const ColumnGrid grid = ColumnGrid::for_box(box, 2.0);
  std::vector<int> owners(grid.count());
  for (int iy = 0; iy < grid.ny; ++iy)
    for (int iz = 0; iz < grid.nz; ++iz) owners[grid.index(iy, iz)] = iy < 5 ? 0 : 1;
  std::vector<Vec3> pts;
  for (int j = 0; j < 40; ++j)
    for (int ix = 0; ix < 2; ++ix)
      for (int iz = 0; iz < 4; ++iz) pts.push_back({1.0 + 10.0 * ix, 0.25 + 0.5 * j, 2.5 + 5.0 * iz});
  const auto stats = bench::part_statistics(grid, owners, 2, pts, 1.3);
  for (const auto& s : stats) {
    EXPECT_EQ(s.owned, 160u);
    EXPECT_EQ(s.ghosts, 48u);
    EXPECT_EQ(s.sent, 48u);
    EXPECT_EQ(s.partners, 1u);
    EXPECT_EQ(s.columns, 50u);
  }
  // A third, unused part owns nothing, receives nothing and talks to nobody.
  const auto three = bench::part_statistics(grid, owners, 3, pts, 1.3);
  EXPECT_EQ(three[2].owned, 0u);
  EXPECT_EQ(three[2].ghosts, 0u);
  EXPECT_EQ(three[2].partners, 0u);
  // One part: no ghosts at all, whatever the halo.
  const auto one = bench::part_statistics(grid, std::vector<int>(grid.count(), 0), 1, pts, 30.0);
  EXPECT_EQ(one[0].owned, pts.size());
  EXPECT_EQ(one[0].ghosts, 0u);
  EXPECT_EQ(one[0].partners, 0u);
}

TEST(PartStatistics, RejectsBadOwnerTables) {
  const ColumnGrid grid = ColumnGrid::for_box(Box{20.0, 20.0, 20.0}, 2.0);
  const std::vector<Vec3> pts{{1.0, 1.0, 1.0}};
  EXPECT_THROW(bench::part_statistics(grid, std::vector<int>(3, 0), 1, pts, 1.0), std::invalid_argument);
  EXPECT_THROW(bench::part_statistics(grid, std::vector<int>(grid.count(), 2), 2, pts, 1.0), std::invalid_argument);
  EXPECT_THROW(bench::part_statistics(grid, std::vector<int>(grid.count(), 0), 0, pts, 1.0), std::invalid_argument);
}

TEST(Summarize, HandComputedAggregates) {
  // owned 10, 30, 0, 40 -> mean 20, imbalance 2; ghosts 5, 15, 0, 20 -> ratio 40/80 = 0.5.
  std::vector<bench::PartStats> parts(4);
  const std::size_t owned[] = {10, 30, 0, 40}, ghosts[] = {5, 15, 0, 20}, partners[] = {1, 2, 0, 3};
  const std::size_t columns[] = {2, 3, 1, 4};
  for (int k = 0; k < 4; ++k) parts[k] = {owned[k], ghosts[k], ghosts[k], partners[k], columns[k]};
  const auto q = bench::summarize(parts, 80, 10);
  EXPECT_DOUBLE_EQ(q.owned_mean, 20.0);
  EXPECT_EQ(q.owned_max, 40u);
  EXPECT_DOUBLE_EQ(q.imbalance, 2.0);
  EXPECT_DOUBLE_EQ(q.ghosts_mean, 10.0);
  EXPECT_EQ(q.ghosts_max, 20u);
  EXPECT_DOUBLE_EQ(q.ghost_ratio, 0.5);
  EXPECT_DOUBLE_EQ(q.ghost_ratio_max, 0.5);
  EXPECT_DOUBLE_EQ(q.work_imbalance, 60.0 / 30.0);
  EXPECT_DOUBLE_EQ(q.partners_mean, 1.5);
  EXPECT_EQ(q.partners_max, 3u);
  EXPECT_EQ(q.columns_min, 1u);
  EXPECT_EQ(q.columns_max, 4u);
  EXPECT_EQ(q.empty_parts, 1);
  EXPECT_EQ(q.parts_seeing_all, 0);
}

TEST(IdealHaloRatios, HandComputedValues) {
  EXPECT_DOUBLE_EQ(bench::cubic_halo_ratio(20.0, 1, 1.0), 0.0);               // one part: no halo
  EXPECT_NEAR(bench::cubic_halo_ratio(20.0, 8, 1.0), 0.728, 1e-12);           // (12^3 - 10^3) / 10^3
  EXPECT_NEAR(bench::cubic_halo_ratio(20.0, 1000, 3.9), 116.649, 1e-9);       // (9.8^3 - 2^3) / 2^3
  EXPECT_NEAR(bench::cubic_halo_ratio(20.0, 1000, 10.0), 999.0, 1e-9);        // l + 2h > L: P - 1
  EXPECT_NEAR(bench::square_column_halo_ratio(20.0, 4, 1.0), 0.44, 1e-12);    // (12^2 - 10^2) / 10^2
  EXPECT_NEAR(bench::square_column_halo_ratio(20.0, 100, 3.9), 23.01, 1e-9);  // (9.8^2 - 2^2) / 2^2
  EXPECT_NEAR(bench::square_column_halo_ratio(20.0, 100, 10.0), 99.0, 1e-9);  // saturated: P - 1
}

}  // namespace
