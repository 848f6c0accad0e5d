// Bitwise symmetry of R_FU, as the physics issue requires (A_ij == A_ji exactly), at the level
// of one pair's blocks and of the assembled N = 500, phi = 0.60 matrix.
//
// This test found that detail::put_translation evaluated (xa - ya) * n[k] * n[l] left to right,
// which differs in the last bit from the mirrored entry; it now brackets (n[k] * n[l]).
#include <gtest/gtest.h>

#include <cstring>

#include "physics_support.hpp"
#include "support/reference_solver_options.hpp"

namespace jamflow::physics_test {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

TEST(ExactSymmetry, PairBlocksAreTransposesBitwise) {
  std::size_t bad = 0;
  for (int t = 0; t < 200; ++t) {
    Vec3 n{std::sin(1.3 * t), std::cos(0.7 * t), std::sin(2.1 * t + 1.0)};
    n = n / norm(n);
    const auto c = interactions::scale(interactions::bare_coefficients(1.0, 1.4),
                                       interactions::lubrication_factors(0.01 + 1e-3 * t, 1e-3));
    const auto b = interactions::pair_resistance(c, n, interactions::LubricationModel::tangential);
    for (int k = 0; k < 6; ++k)
      for (int l = 0; l < 6; ++l) {
        bad += !same_bits(b.ii[k * 6 + l], b.ii[l * 6 + k]);
        bad += !same_bits(b.jj[k * 6 + l], b.jj[l * 6 + k]);
        bad += !same_bits(b.ij[k * 6 + l], b.ji[l * 6 + k]);
      }
  }
  EXPECT_EQ(bad, 0u) << "pair-block entries differing from their mirror";
}

TEST(ExactSymmetry, AssembledMatrixIsSymmetricBitwise) {
  pairs::InteractionModel m;
  m.drag = 1.0;
  m.contact.mu = 1.0;
  m.set_normal_stiffness(1e4);
  const DistributedSystem sys(compressed_configuration(500, 0.60, 1.0, 7), m);
  hydro::ResistanceSystem R(MPI_COMM_WORLD, "", jamflow::testing_support::reference_solver_options());
  sys.assemble(R);
  EXPECT_TRUE(is_symmetric(R.blocks(), 0.0));
  const auto t = gather_triplets(R.blocks(), 0);
  if (comm_rank() != 0) return;
  const auto n = static_cast<std::int64_t>(t.size);
  std::unordered_map<std::int64_t, double> entry;
  for (std::size_t k = 0; k < t.values.size(); ++k) entry[t.rows[k] * n + t.cols[k]] = t.values[k];
  std::size_t different = 0;
  for (std::size_t k = 0; k < t.values.size(); ++k) {
    const auto it = entry.find(static_cast<std::int64_t>(t.cols[k]) * n + t.rows[k]);
    ASSERT_NE(it, entry.end());
    if (!same_bits(it->second, t.values[k]) && different++ < 3)
      ADD_FAILURE() << "A(" << t.rows[k] << "," << t.cols[k] << ") = " << t.values[k] << " but A(" << t.cols[k] << ","
                    << t.rows[k] << ") = " << it->second;
  }
  EXPECT_EQ(different, 0u) << "entries differing from their transpose";
}

}  // namespace
}  // namespace jamflow::physics_test
