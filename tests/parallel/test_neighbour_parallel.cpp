// The parallel neighbour search (column decomposition + halo + LE-aware cell lists) must
// find exactly the pairs of a brute-force O(N^2) search over the sheared lattice of
// images, on any rank count and at any strain.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <limits>
#include <set>
#include <utility>

#include "jamflow/neighbour/pair_list.hpp"
#include "jamflow/parallel/decomposition.hpp"
#include "jamflow/parallel/halo.hpp"
#include "support/random_configuration.hpp"

using namespace jamflow;

namespace {

constexpr double kMaxGap = 0.5;  // lubrication cut-off in reduced gap
double lubrication_range(double ai, double aj) { return 0.5 * (ai + aj) * (2.0 + kMaxGap); }

/// Shortest separation over the explicit lattice of sheared images (independent of
/// LeesEdwards::minimum_image).
double brute_distance(const Box& b, double strain, const Vec3& xi, const Vec3& xj) {
  double best = std::numeric_limits<double>::max();
  const int nx_max = 3 + static_cast<int>(std::abs(strain) * b.ly / b.lx);
  for (int ny = -1; ny <= 1; ++ny)
    for (int nz = -1; nz <= 1; ++nz)
      for (int nx = -nx_max; nx <= nx_max; ++nx) {
        Vec3 img{xj.x + nx * b.lx + ny * strain * b.ly, xj.y + ny * b.ly, xj.z + nz * b.lz};
        best = std::min(best, norm(img - xi));
      }
  return best;
}

using GidPair = std::pair<GlobalId, GlobalId>;

struct BruteResult {
  std::set<GidPair> pairs;
  std::set<GidPair> borderline;  // within 1e-9 of the cut-off: either answer is right
};

BruteResult brute_pairs(const Configuration& c, double strain, double skin) {
  BruteResult res;
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = i + 1; j < c.size(); ++j) {
      const double d = brute_distance(c.box, strain, c.position[i], c.position[j]);
      const double cut = lubrication_range(c.radius[i], c.radius[j]) + skin;
      const GidPair p{static_cast<GlobalId>(i), static_cast<GlobalId>(j)};
      if (std::abs(d - cut) < 1e-9)
        res.borderline.insert(p);
      else if (d < cut)
        res.pairs.insert(p);
    }
  return res;
}

/// Gather the gid pairs found on all ranks to every rank.
std::multiset<GidPair> gather_pairs(MPI_Comm comm, const std::vector<GidPair>& local) {
  std::vector<long long> flat;
  for (auto& p : local) {
    flat.push_back(p.first);
    flat.push_back(p.second);
  }
  int n = static_cast<int>(flat.size()), size = 0;
  MPI_Comm_size(comm, &size);
  std::vector<int> counts(size), displs(size, 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
  std::vector<long long> all(displs.back() + counts.back());
  MPI_Allgatherv(flat.data(), n, MPI_LONG_LONG, all.data(), counts.data(), displs.data(), MPI_LONG_LONG, comm);
  std::multiset<GidPair> out;
  for (std::size_t k = 0; k < all.size(); k += 2) out.insert({all[k], all[k + 1]});
  return out;
}

void check_against_brute_force(std::size_t n, double phi, double strain) {
  const double skin = 0.4;
  Configuration c = test_support::random_bidisperse(n, phi, 1000 + n);
  LeesEdwards le(c.box, strain);
  neighbour::VerletList list(lubrication_range(1.4, 1.4), skin);
  parallel::ColumnDecomposition dec(MPI_COMM_WORLD, c.box, 1.0);
  // Partition from the true counts, then take this rank's share.
  ParticleStore all;
  for (std::size_t k = 0; k < c.size(); ++k) all.push_back(k, c.radius[k], c.position[k]);
  all.n_owned = all.size();
  std::vector<int> counts = dec.count_per_column(all.position, all.n_owned);
  if (dec.rank() != 0) std::fill(counts.begin(), counts.end(), 0);  // counted once
  dec.partition(counts);
  ParticleStore s = test_support::owned_part(c, dec);
  parallel::HaloPlan::build(dec, s, list.list_range());
  list.build(le, s, lubrication_range);

  std::vector<GidPair> local;
  for (const auto& p : list.pairs()) {
    ASSERT_LT(s.gid[p.i], s.gid[p.j]);
    ASSERT_LT(std::min(p.i, p.j), s.n_owned) << "every listed pair has an owned particle";
    local.push_back({s.gid[p.i], s.gid[p.j]});
  }
  std::multiset<GidPair> found = gather_pairs(MPI_COMM_WORLD, local);
  // Remove the duplicates of pairs split across two ranks (each rank lists its own).
  std::set<GidPair> unique(found.begin(), found.end());
  BruteResult ref = brute_pairs(c, strain, skin);
  std::set<GidPair> found_clean;
  for (const auto& p : unique)
    if (!ref.borderline.count(p)) found_clean.insert(p);
  EXPECT_EQ(found_clean.size(), ref.pairs.size()) << "N=" << n << " phi=" << phi << " strain=" << strain;
  std::vector<GidPair> missing, extra;
  std::set_difference(ref.pairs.begin(), ref.pairs.end(), found_clean.begin(), found_clean.end(),
                      std::back_inserter(missing));
  std::set_difference(found_clean.begin(), found_clean.end(), ref.pairs.begin(), ref.pairs.end(),
                      std::back_inserter(extra));
  EXPECT_TRUE(missing.empty()) << missing.size() << " pairs missed, first (" << missing[0].first << ","
                               << missing[0].second << ")";
  EXPECT_TRUE(extra.empty()) << extra.size() << " spurious pairs";
  // A pair appears at most twice in total (once on each of two ranks), never twice on one.
  for (const auto& p : unique) EXPECT_LE(found.count(p), 2u);
  std::set<GidPair> local_set(local.begin(), local.end());
  EXPECT_EQ(local_set.size(), local.size()) << "duplicate pair within one rank";
}

}  // namespace

class NeighbourAgainstBruteForce : public ::testing::TestWithParam<std::tuple<int, double, double>> {};

TEST_P(NeighbourAgainstBruteForce, SamePairs) {
  auto [n, phi, strain] = GetParam();
  check_against_brute_force(n, phi, strain);
}

INSTANTIATE_TEST_SUITE_P(Strains, NeighbourAgainstBruteForce,
                         ::testing::Combine(::testing::Values(500, 2000), ::testing::Values(0.56, 0.60),
                                            ::testing::Values(0.0, 0.3, 0.5, 1.7, -0.4)));

TEST(VerletList, RefusesBoxSmallerThanTwiceTheListRange) {
  neighbour::VerletList list(3.5, 0.4);
  EXPECT_THROW(list.check_box(Box{7.5, 20, 20}), std::invalid_argument);
  EXPECT_NO_THROW(list.check_box(Box{8.0, 8.0, 8.0}));
}

TEST(VerletList, RebuildCriterionBoundsTheWorstCaseApproach) {
  neighbour::VerletList list(3.5, 0.4);
  EXPECT_FALSE(list.needs_rebuild(0.0, 0.0));
  // Rebuilt before the bound reaches the skin, with a 5 % margin for the next step.
  EXPECT_FALSE(list.needs_rebuild(0.18, 0.0));
  EXPECT_TRUE(list.needs_rebuild(0.19, 0.0));
  // Pure affine motion: a pair at r_y = 3.5 approaches by dgamma * 3.5 at most.
  EXPECT_FALSE(list.needs_rebuild(0.0, 0.38 / 3.5 * 0.99));
  EXPECT_TRUE(list.needs_rebuild(0.0, 0.38 / 3.5 * 1.01));
}
