// R_FU of a dense configuration (N = 500, phi = 0.60, tangential lubrication, drag 1), assembled
// by the engine on 1, 2 or 3 ranks, is (a) exactly symmetric, (b) positive definite, and (c) the
// same matrix as an independent serial brute-force assembly over all pairs done on rank 0
// (rows and columns mapped through the gid of each block, since the block numbering depends on
// the rank count).
#include <gtest/gtest.h>

#include <unordered_map>

#include "physics_support.hpp"

namespace jamflow::physics_test {
namespace {

pairs::InteractionModel dense_model() {
  pairs::InteractionModel m;
  m.lubrication = interactions::LubricationModel::tangential;
  m.drag = 1.0;
  m.contact.mu = 1.0;
  m.set_normal_stiffness(1e4);
  return m;
}

class DenseMatrix : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    config_ = new Configuration(compressed_configuration(500, 0.60, 1.0, 7));
    system_ = new DistributedSystem(*config_, dense_model());
    matrix_ = new hydro::ResistanceSystem(MPI_COMM_WORLD);
    system_->assemble(*matrix_);
  }
  static void TearDownTestSuite() {
    delete matrix_;
    delete system_;
    delete config_;
  }
  static Configuration* config_;
  static DistributedSystem* system_;
  static hydro::ResistanceSystem* matrix_;
};
Configuration* DenseMatrix::config_ = nullptr;
DistributedSystem* DenseMatrix::system_ = nullptr;
hydro::ResistanceSystem* DenseMatrix::matrix_ = nullptr;

// Symmetric structure, and values symmetric to rounding (a few ulp). The bitwise check the
// physics issue asks for is test_physics_exact_symmetry (LABELS long): it fails, see there.
TEST_F(DenseMatrix, IsSymmetric) {
  const auto t = gather_triplets(matrix_->blocks(), 0);
  EXPECT_TRUE(is_symmetric(matrix_->blocks(), 1e-13));
  if (comm_rank() != 0) return;
  const auto n = static_cast<std::int64_t>(t.size);
  std::unordered_map<std::int64_t, double> entry;
  for (std::size_t k = 0; k < t.values.size(); ++k) entry[t.rows[k] * n + t.cols[k]] = t.values[k];
  std::size_t missing = 0, different = 0;
  for (std::size_t k = 0; k < t.values.size(); ++k) {
    auto it = entry.find(static_cast<std::int64_t>(t.cols[k]) * n + t.rows[k]);
    if (it == entry.end()) {
      ++missing;
    } else if (std::fabs(it->second - t.values[k]) > 1e-14 * (std::fabs(t.values[k]) + 1.0)) {
      if (different++ < 5)
        ADD_FAILURE() << "A(" << t.rows[k] << "," << t.cols[k] << ") = " << t.values[k] << " but A(" << t.cols[k] << ","
                      << t.rows[k] << ") = " << it->second;
    }
  }
  EXPECT_EQ(missing, 0u) << "stored entries without a stored transpose";
  EXPECT_EQ(different, 0u) << "entries differing from their transpose";
}

// Lanczos Ritz values lie inside [lambda_min, lambda_max]. The drag part is diag(a, 4/3 a^3) >= 1
// and every pair adds a positive semi-definite 12x12 block (method 2.4), so lambda_min >= 1 and
// lambda_max <= the Gershgorin bound of the reference matrix.
TEST_F(DenseMatrix, IsPositiveDefinite) {
  const auto [lo, hi] = eigenvalue_estimates(matrix_->blocks());
  double gershgorin = 0.0;
  if (comm_rank() == 0) {
    const auto ref = reference_blocks(*config_, reference_pairs(*config_, system_->model), system_->model.drag);
    std::vector<double> row_sum(6 * config_->size(), 0.0);
    for (const auto& [key, b] : ref)
      for (int k = 0; k < 6; ++k)
        for (int l = 0; l < 6; ++l) row_sum[6 * key.first + k] += std::fabs(b[k * 6 + l]);
    gershgorin = max_abs(row_sum);
  }
  MPI_Bcast(&gershgorin, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  EXPECT_GT(lo, 0.0);
  EXPECT_GE(lo, 1.0 - 1e-8) << "smallest Ritz value below the drag bound";
  EXPECT_LE(hi, gershgorin * (1.0 + 1e-12));
  EXPECT_GT(hi, 100.0) << "the configuration should contain near-contact pairs";
}

TEST_F(DenseMatrix, EqualsSerialBruteForceAssembly) {
  const auto t = gather_triplets(matrix_->blocks(), 0);
  const auto& s = system_->store;
  std::vector<double> block_of(s.n_owned);
  for (std::size_t i = 0; i < s.n_owned; ++i) block_of[i] = static_cast<double>(system_->domain.block_index()[i]);
  const auto block_by_gid = gather_by_gid(s, block_of, 1, config_->size());
  if (comm_rank() != 0) return;

  const std::size_t n = config_->size();
  ASSERT_EQ(t.size, static_cast<PetscInt>(6 * n));
  std::vector<std::size_t> gid_of_block(n);
  for (std::size_t g = 0; g < n; ++g) gid_of_block[static_cast<std::size_t>(block_by_gid[g])] = g;

  const auto ref = reference_blocks(*config_, reference_pairs(*config_, system_->model), system_->model.drag);
  std::size_t off_blocks = 0;
  for (const auto& kv : ref) off_blocks += kv.first.first != kv.first.second;
  ASSERT_GT(off_blocks, n) << "expected a dense lubrication network";

  // Every stored entry against the reference (absent reference block = 0).
  std::unordered_map<std::int64_t, double> stored;
  std::size_t bad = 0;
  double worst = 0.0;
  for (std::size_t k = 0; k < t.values.size(); ++k) {
    const std::size_t gr = gid_of_block[t.rows[k] / 6], gc = gid_of_block[t.cols[k] / 6];
    const int kr = static_cast<int>(t.rows[k] % 6), kc = static_cast<int>(t.cols[k] % 6);
    stored[static_cast<std::int64_t>(6 * gr + kr) * static_cast<std::int64_t>(6 * n) + 6 * gc + kc] = t.values[k];
    const auto it = ref.find({gr, gc});
    const double want = it == ref.end() ? 0.0 : it->second[kr * 6 + kc];
    // Relative to the entry, with the drag (1) as the floor for entries that vanish by symmetry.
    const double err = std::fabs(t.values[k] - want) / (std::fabs(want) + 1.0);
    worst = std::max(worst, err);
    if (err > 1e-12 && bad++ < 5)
      ADD_FAILURE() << "entry (gid " << gr << "." << kr << ", gid " << gc << "." << kc << "): " << t.values[k]
                    << " vs reference " << want;
  }
  EXPECT_EQ(bad, 0u) << "worst relative difference " << worst;
  // Every nonzero reference entry must be stored.
  std::size_t absent = 0;
  for (const auto& [key, b] : ref)
    for (int k = 0; k < 6; ++k)
      for (int l = 0; l < 6; ++l) {
        if (b[k * 6 + l] == 0.0) continue;
        const auto idx = static_cast<std::int64_t>(6 * key.first + k) * static_cast<std::int64_t>(6 * n) +
                         static_cast<std::int64_t>(6 * key.second + l);
        if (!stored.count(idx) && absent++ < 5)
          ADD_FAILURE() << "reference entry (gid " << key.first << "." << k << ", gid " << key.second << "." << l
                        << ") = " << b[k * 6 + l] << " not stored";
      }
  EXPECT_EQ(absent, 0u);
}

}  // namespace
}  // namespace jamflow::physics_test
