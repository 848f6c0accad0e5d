// Migration and halo exchange: conservation of particles and ids under many random moves
// across every boundary (the sheared one included), completeness and exactness of the
// ghosts, reverse accumulation, and subdomains thinner than the halo.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "jamflow/neighbour/pair_list.hpp"
#include "jamflow/parallel/decomposition.hpp"
#include "jamflow/parallel/halo.hpp"
#include "jamflow/parallel/migration.hpp"
#include "jamflow/particles/initial_configuration.hpp"
#include "support/random_configuration.hpp"

using namespace jamflow;

namespace {

std::vector<long long> all_gather_gids(const ParticleStore& s, std::size_t begin, std::size_t end) {
  std::vector<long long> mine(s.gid.begin() + begin, s.gid.begin() + end);
  int n = static_cast<int>(mine.size()), size = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  std::vector<int> counts(size), displs(size, 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  for (int r = 1; r < size; ++r) displs[r] = displs[r - 1] + counts[r - 1];
  std::vector<long long> all(displs.back() + counts.back());
  MPI_Allgatherv(mine.data(), n, MPI_LONG_LONG, all.data(), counts.data(), displs.data(), MPI_LONG_LONG,
                 MPI_COMM_WORLD);
  return all;
}

Vec3 tag_velocity(GlobalId g) { return {0.5 * g, -1.0 * g, 1e-3 * g * g}; }

/// Periodic distance in the y-z plane from a point to the nearest column owned by `rank`.
bool within_halo_of_rank(const parallel::ColumnDecomposition& dec, const Vec3& x, double h, int rank) {
  const auto& g = dec.grid();
  const double ly = g.wy * g.ny, lz = g.wz * g.nz;
  for (int iy = 0; iy < g.ny; ++iy)
    for (int iz = 0; iz < g.nz; ++iz) {
      if (dec.owner_of_column(g.index(iy, iz)) != rank) continue;
      // distance from x.y to the interval [iy wy, (iy+1) wy) on the circle of length ly
      auto gap = [](double v, double lo, double hi, double L) {
        double best = 1e300;
        for (int k = -1; k <= 1; ++k) {
          double vv = v + k * L;
          double d = vv < lo ? lo - vv : (vv > hi ? vv - hi : 0.0);
          best = std::min(best, d);
        }
        return best;
      };
      if (gap(x.y, iy * g.wy, (iy + 1) * g.wy, ly) < h - 1e-9 && gap(x.z, iz * g.wz, (iz + 1) * g.wz, lz) < h - 1e-9)
        return true;
    }
  return false;
}

void check_ghosts_complete_and_exact(const parallel::ColumnDecomposition& dec, const Configuration& c, ParticleStore& s,
                                     double h) {
  for (std::size_t i = 0; i < s.n_owned; ++i) s.velocity[i] = tag_velocity(s.gid[i]);
  parallel::HaloPlan plan = parallel::HaloPlan::build(dec, s, h);
  // forward: ghosts carry their owner's values
  for (std::size_t g = s.n_owned; g < s.size(); ++g) s.velocity[g] = Vec3{-7, -7, -7};
  plan.forward(s.velocity);
  std::set<GlobalId> local;
  for (std::size_t k = 0; k < s.size(); ++k) {
    local.insert(s.gid[k]);
    if (k >= s.n_owned) {
      const Vec3 t = tag_velocity(s.gid[k]);
      EXPECT_EQ(s.velocity[k].x, t.x);
      EXPECT_EQ(s.velocity[k].z, t.z);
      EXPECT_EQ(s.position[k].x, c.position[s.gid[k]].x);
      EXPECT_NE(dec.owner_of(s.position[k]), dec.rank()) << "a ghost of our own particle";
    }
  }
  EXPECT_EQ(local.size(), s.size()) << "a particle appears twice on one rank";
  // completeness: every particle within h of one of our columns is here
  for (std::size_t k = 0; k < c.size(); ++k)
    if (within_halo_of_rank(dec, c.position[k], h, dec.rank())) {
      EXPECT_TRUE(local.count(static_cast<GlobalId>(k))) << "missing ghost " << k;
    }
  // reverse: each ghost copy sends 1; the owner receives the number of its copies
  std::vector<double> one(s.size(), 0.0);
  for (std::size_t g = s.n_owned; g < s.size(); ++g) one[g] = 1.0;
  plan.reverse_add(one);
  std::vector<long long> ghosts = all_gather_gids(s, s.n_owned, s.size());
  std::map<long long, int> copies;
  for (long long g : ghosts) ++copies[g];
  for (std::size_t i = 0; i < s.n_owned; ++i) EXPECT_EQ(one[i], copies[s.gid[i]]) << "gid " << s.gid[i];
}

}  // namespace

TEST(Migration, ConservesParticlesAndIdsUnderRandomMovesAcrossAllBoundaries) {
  const std::size_t n = 500;
  Configuration c = test_support::random_bidisperse(n, 0.56, 42);
  LeesEdwards le(c.box, 0.0);
  parallel::ColumnDecomposition dec(MPI_COMM_WORLD, c.box, 1.0);
  ParticleStore s = test_support::owned_part(c, dec);  // all on rank 0 initially (one owner)
  std::mt19937_64 rng(3 + dec.rank());
  std::uniform_real_distribution<double> step(-4.0, 4.0);
  for (int round = 0; round < 30; ++round) {
    le.advance(step(rng) * 0.1);  // independent per rank: strain differs, which is fine here
    double strain = le.strain();
    MPI_Bcast(&strain, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    le.set_strain(strain);
    for (std::size_t i = 0; i < s.n_owned; ++i) {
      s.position[i] += Vec3{step(rng), step(rng), step(rng)};
      le.wrap(s.position[i]);
    }
    if (round % 5 == 0) dec.partition(dec.count_per_column(s.position, s.n_owned));
    parallel::migrate(dec, s);
    for (std::size_t i = 0; i < s.n_owned; ++i) ASSERT_EQ(dec.owner_of(s.position[i]), dec.rank());
    for (std::size_t i = 1; i < s.n_owned; ++i) ASSERT_LT(s.gid[i - 1], s.gid[i]) << "owned not sorted";
    ASSERT_EQ(parallel::global_count(MPI_COMM_WORLD, s), static_cast<long long>(n));
    std::vector<long long> gids = all_gather_gids(s, 0, s.n_owned);
    std::sort(gids.begin(), gids.end());
    for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(gids[k], static_cast<long long>(k));
  }
}

TEST(Halo, GhostsAreCompleteExactAndReverseSums) {
  Configuration c = test_support::random_bidisperse(500, 0.56, 5);
  parallel::ColumnDecomposition dec(MPI_COMM_WORLD, c.box, 1.0);
  dec.partition_configuration(c.position);
  ParticleStore s = test_support::owned_part(c, dec);
  check_ghosts_complete_and_exact(dec, c, s, 3.9);
}

TEST(Halo, SubdomainsThinnerThanTheHaloStillGetEveryGhost) {
  // Round-robin single-column stripes: every subdomain is 1 a wide, the halo 3.9 a.
  Configuration c = test_support::random_bidisperse(500, 0.56, 6);
  parallel::ColumnDecomposition dec(MPI_COMM_WORLD, c.box, 1.0);
  std::vector<int> owners(dec.grid().count());
  for (int k = 0; k < dec.grid().count(); ++k) owners[k] = (k / dec.grid().nz) % dec.size();
  dec.assign_owners(owners);
  ParticleStore s = test_support::owned_part(c, dec);
  check_ghosts_complete_and_exact(dec, c, s, 3.9);
}

TEST(Halo, GhostSeenAcrossTheShearPlaneCarriesShiftAndVelocityJump) {
  Configuration c = test_support::random_bidisperse(500, 0.56, 8);
  const double strain = 0.37, rate = 1.9;
  LeesEdwards le(c.box, strain);
  parallel::ColumnDecomposition dec(MPI_COMM_WORLD, c.box, 1.0);
  dec.partition_configuration(c.position);
  ParticleStore s = test_support::owned_part(c, dec);
  for (std::size_t i = 0; i < s.n_owned; ++i) s.velocity[i] = tag_velocity(s.gid[i]);
  neighbour::VerletList list(3.5, 0.4);
  parallel::HaloPlan plan = parallel::HaloPlan::build(dec, s, list.list_range());
  plan.forward(s.velocity);
  list.build(le, s, [](double a, double b) { return 1.25 * (a + b); });
  int crossing = 0;
  for (const auto& p : list.pairs()) {
    Separation sep = le.minimum_image(s.position[p.i], s.position[p.j]);
    if (sep.y_image == 0) continue;
    ++crossing;
    // The image of j is displaced by the shift in x and by Ly in y ...
    Vec3 image = le.y_image(s.position[p.j], sep.y_image);
    Vec3 d = image - s.position[p.i];
    EXPECT_NEAR(d.y, sep.r.y, 1e-12);
    double mx = (d.x - sep.r.x) / c.box.lx;
    EXPECT_NEAR(mx, std::round(mx), 1e-10);
    // ... and moves with j's velocity plus the jump rate*Ly (total velocities).
    Vec3 u_image = s.velocity[p.j] + LeesEdwards::affine_velocity(s.position[p.j], rate) +
                   Vec3{sep.y_image * rate * c.box.ly, 0, 0};
    Vec3 u_i = s.velocity[p.i] + LeesEdwards::affine_velocity(s.position[p.i], rate);
    Vec3 rel = s.velocity[p.j] - s.velocity[p.i] + LeesEdwards::affine_relative_velocity(sep.r, rate);
    EXPECT_NEAR((u_image - u_i).x, rel.x, 1e-10);
    EXPECT_EQ(s.velocity[p.j].x, tag_velocity(s.gid[p.j]).x);
  }
  int total = 0;
  MPI_Allreduce(&crossing, &total, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  EXPECT_GT(total, 10) << "the test must exercise pairs across the shear plane";
}

TEST(InitialConfiguration, IsTheSameOnEveryRankAndSurvivesDistribution) {
  // generate_configuration is serial and deterministic: every rank must hold the same
  // configuration bitwise, and distributing it over any number of ranks and gathering it back
  // must return it unchanged (so the start does not depend on the rank count).
  InitSpec spec;
  spec.count = 500;
  spec.volume_fraction = 0.60;
  spec.seed = 17;
  const Configuration c = generate_configuration(spec);
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a over the bytes of positions and radii
  auto mix = [&h](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ULL;
  };
  mix(c.position.data(), c.position.size() * sizeof(Vec3));
  mix(c.radius.data(), c.radius.size() * sizeof(double));
  unsigned long long lo = h, hi = h;
  MPI_Allreduce(MPI_IN_PLACE, &lo, 1, MPI_UNSIGNED_LONG_LONG, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &hi, 1, MPI_UNSIGNED_LONG_LONG, MPI_MAX, MPI_COMM_WORLD);
  EXPECT_EQ(lo, hi) << "ranks generated different configurations";
  parallel::ColumnDecomposition dec(MPI_COMM_WORLD, c.box, 1.0);
  dec.partition_configuration(c.position);
  ParticleStore s = test_support::owned_part(c, dec);
  std::vector<long long> gids = all_gather_gids(s, 0, s.n_owned);
  std::sort(gids.begin(), gids.end());
  ASSERT_EQ(gids.size(), c.size());
  for (std::size_t i = 0; i < s.n_owned; ++i) {
    EXPECT_EQ(s.position[i].x, c.position[s.gid[i]].x);
    EXPECT_EQ(s.radius[i], c.radius[s.gid[i]]);
  }
}
