// Tests of the distributed resistance system (module hydro). Every check compares with an
// independent computation (serial dense assembly, dense Cholesky), an exact property
// (symmetry, lambda_min = drag) or a documented behaviour (structure reuse, error policy).
#include <gtest/gtest.h>
#include <mpi.h>
#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "support/reference_solver_options.hpp"
#include "synthetic_system.hpp"

namespace jamflow::hydro {
namespace {

using testing::assemble;
using testing::assemble_values;
using testing::dense_reference;
using testing::make_synthetic;
using testing::owned_range;
using testing::SyntheticSystem;

using testing::comm_rank;
using testing::comm_size;

// Deterministic right-hand side, a function of the global dof index only.
std::vector<double> local_rhs(const SyntheticSystem& sys, double phase = 0.0) {
  auto [lo, hi] = owned_range(sys.n_particles, comm_rank(), comm_size());
  std::vector<double> b;
  for (PetscInt i = 6 * lo; i < 6 * hi; ++i) b.push_back(std::cos(0.37 * i + phase) + 0.1 * (i % 7));
  return b;
}

// Gathers a distributed vector (local parts in rank order) onto rank 0.
std::vector<double> gather_vector(const std::vector<double>& local) {
  const int size = comm_size();
  int n = static_cast<int>(local.size());
  std::vector<int> counts(size), displs(size, 0);
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, PETSC_COMM_WORLD);
  int total = 0;
  for (int p = 0; p < size; ++p) {
    displs[p] = total;
    total += counts[p];
  }
  std::vector<double> all(comm_rank() == 0 ? total : 0);
  MPI_Gatherv(local.data(), n, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, 0, PETSC_COMM_WORLD);
  return all;
}

// Dense Cholesky solve (row-major SPD matrix), written out here as an independent reference.
std::vector<double> dense_cholesky_solve(std::vector<double> a, std::vector<double> b) {
  const std::size_t n = b.size();
  for (std::size_t j = 0; j < n; ++j) {
    double diag = a[j * n + j];
    for (std::size_t k = 0; k < j; ++k) diag -= a[j * n + k] * a[j * n + k];
    if (diag <= 0) throw std::runtime_error("dense Cholesky: matrix not positive definite");
    a[j * n + j] = std::sqrt(diag);
    for (std::size_t i = j + 1; i < n; ++i) {
      double s = a[i * n + j];
      for (std::size_t k = 0; k < j; ++k) s -= a[i * n + k] * a[j * n + k];
      a[i * n + j] = s / a[j * n + j];
    }
  }
  for (std::size_t i = 0; i < n; ++i) {  // L y = b
    for (std::size_t k = 0; k < i; ++k) b[i] -= a[i * n + k] * b[k];
    b[i] /= a[i * n + i];
  }
  for (std::size_t i = n; i-- > 0;) {  // L^T x = y
    for (std::size_t k = i + 1; k < n; ++k) b[i] -= a[k * n + i] * b[k];
    b[i] /= a[i * n + i];
  }
  return b;
}

// On rank 0: how many entries of the gathered dense matrix `a` differ from the serial dense
// assembly of `sys` (0 on other ranks).
std::size_t entries_differing_from_dense(const std::vector<double>& a, const SyntheticSystem& sys) {
  if (comm_rank() != 0) return 0;
  const auto ref = dense_reference(sys);
  if (a.size() != ref.size()) return std::max(a.size(), ref.size());
  std::size_t differing = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) differing += a[k] != ref[k];
  return differing;
}

double relative_difference(const std::vector<double>& x, const std::vector<double>& ref) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    num += (x[i] - ref[i]) * (x[i] - ref[i]);
    den += ref[i] * ref[i];
  }
  return std::sqrt(num / den);
}

// Sets a prefixed PETSc option for the lifetime of the object.
class ScopedOption {
 public:
  ScopedOption(std::string name, const char* value) : name_(std::move(name)) {
    PetscOptionsSetValue(nullptr, name_.c_str(), value);
  }
  ~ScopedOption() { PetscOptionsClearValue(nullptr, name_.c_str()); }

 private:
  std::string name_;
};

TEST(ResistanceSystem, AssembledMatrixIsExactlySymmetric) {
  const auto sys = make_synthetic(300, 1.0);
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options());
  assemble(rs, sys, PETSC_COMM_WORLD);
  const auto a = gather_dense(rs.blocks());
  if (comm_rank() == 0) {
    const std::size_t n = 6 * 300;
    ASSERT_EQ(a.size(), n * n);
    std::size_t asymmetric = 0;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < i; ++j) asymmetric += a[i * n + j] != a[j * n + i];
    EXPECT_EQ(asymmetric, 0u);
  }
  EXPECT_TRUE(is_symmetric(rs.blocks(), 0.0));
}

TEST(ResistanceSystem, IsSymmetricDetectsAnAsymmetricBlock) {
  // Negative control for is_symmetric: one off-diagonal block perturbed on one side only.
  const auto sys = make_synthetic(40, 1.0);
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options());
  assemble(rs, sys, PETSC_COMM_WORLD);
  rs.begin_assembly();
  const auto& p = sys.pairs.back();
  auto [lo, hi] = owned_range(sys.n_particles, comm_rank(), comm_size());
  Block6 bump{};
  bump[1] = 1e-3;
  if (p.i >= lo && p.i < hi) rs.add_block(p.i, p.j, bump);
  rs.end_assembly();
  EXPECT_FALSE(is_symmetric(rs.blocks(), 1e-10));
}

TEST(ResistanceSystem, GatheredMatrixEqualsSerialDenseAssemblyBitwise) {
  const auto sys = make_synthetic(300, 1.0, 2, 30);
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options());
  assemble(rs, sys, PETSC_COMM_WORLD);
  EXPECT_EQ(entries_differing_from_dense(gather_dense(rs.blocks()), sys), 0u)
      << "entries differing from the serial dense assembly";
  // The sorted triplets store exactly the declared block pattern (36 entries per block).
  const auto t = gather_triplets(rs.blocks());
  if (comm_rank() == 0) {
    std::size_t blocks = 0;
    for (const auto& row : sys.columns()) blocks += row.size();
    EXPECT_EQ(t.values.size(), 36 * blocks);
    for (std::size_t k = 1; k < t.rows.size(); ++k)
      ASSERT_TRUE(t.rows[k - 1] < t.rows[k] || (t.rows[k - 1] == t.rows[k] && t.cols[k - 1] < t.cols[k]));
  }
}

TEST(ResistanceSystem, DirectValueWritesGiveTheSerialDenseAssemblyBitwise) {
  // assemble_all writes BAIJ's value arrays itself (no MatSetValuesBlocked); the matrix must be
  // the serial dense assembly to the last bit, again after a second assembly with other values.
  for (int pass = 0; pass < 2; ++pass) {
    const auto sys = make_synthetic(300, pass == 0 ? 1.0 : 0.3, 2 + pass, 30);
    ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options());
    if (pass == 1) assemble_values(rs, make_synthetic(300, 1.0, 3, 0), PETSC_COMM_WORLD);
    // pass 1: the same structure (same seed), new values
    assemble_values(rs, sys, PETSC_COMM_WORLD, pass == 0);
    EXPECT_TRUE(rs.blocks().writes_values_directly()) << rs.blocks().type();
    EXPECT_EQ(entries_differing_from_dense(gather_dense(rs.blocks()), sys), 0u) << "pass " << pass;
  }
}

TEST(ResistanceSystem, DirectValueWritesPutEveryEntryOfAsymmetricBlocksInPlace) {
  // Resistance blocks of unequal spheres are not symmetric (only R_ij = R_ji^T is), so a block
  // written transposed or into a neighbour's slot must show: every entry gets its own value.
  const auto sys = make_synthetic(40, 1.0);
  const auto all = sys.columns();
  auto value = [](PetscInt row, PetscInt col, int i, int j) { return 1000.0 * row + 10.0 * col + 6 * i + j + 0.5; };
  auto [lo, hi] = owned_range(sys.n_particles, comm_rank(), comm_size());
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options());
  rs.set_structure(hi - lo, lo, std::vector<std::vector<PetscInt>>(all.begin() + lo, all.begin() + hi), {});
  std::vector<double> values(36 * rs.blocks().structure_blocks());
  for (PetscInt r = lo; r < hi; ++r)
    for (PetscInt c : all[r])
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) values[36 * rs.blocks().structure_slot(r, c) + 6 * i + j] = value(r, c, i, j);
  rs.assemble_all(values);
  EXPECT_TRUE(rs.blocks().writes_values_directly());
  const auto a = gather_dense(rs.blocks());
  if (comm_rank() != 0) return;
  const std::size_t n = 6 * static_cast<std::size_t>(sys.n_particles);
  std::vector<double> expected(n * n, 0.0);
  for (PetscInt r = 0; r < sys.n_particles; ++r)
    for (PetscInt c : all[r])
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) expected[(6 * r + i) * n + 6 * c + j] = value(r, c, i, j);
  ASSERT_EQ(a.size(), expected.size());
  std::size_t differing = 0;
  for (std::size_t k = 0; k < a.size(); ++k) differing += a[k] != expected[k];
  EXPECT_EQ(differing, 0u);
}

TEST(ResistanceSystem, OtherMatrixTypesThroughOptionsGiveTheSameMatrixAndSolution) {
  const auto sys = make_synthetic(60, 1.0);
  const auto b = local_rhs(sys);
  const auto ref_a = comm_rank() == 0 ? dense_reference(sys) : std::vector<double>{};
  const auto ref_x = comm_rank() == 0 ? dense_cholesky_solve(ref_a, gather_vector(b))
                                      : (gather_vector(b), std::vector<double>{});
  for (const char* type : {"aij", "sbaij"}) {
    ScopedOption opt("-jftypes_mat_type", type);
    ResistanceSystem rs(PETSC_COMM_WORLD, "jftypes_", jamflow::testing_support::reference_solver_options(1e-12));
    assemble(rs, sys, PETSC_COMM_WORLD);
    EXPECT_NE(rs.blocks().type().find(type), std::string::npos) << rs.blocks().type();
    const auto a = gather_dense(rs.blocks());
    ResistanceSystem through_petsc(PETSC_COMM_WORLD, "jftypes_", jamflow::testing_support::reference_solver_options());
    assemble_values(through_petsc, sys, PETSC_COMM_WORLD);
    EXPECT_FALSE(through_petsc.blocks().writes_values_directly()) << type;
    const auto a_values = gather_dense(through_petsc.blocks());
    std::vector<double> x(b.size());
    rs.solve(b.data(), x.data(), 0);
    const auto x_all = gather_vector(x);
    if (comm_rank() == 0) {
      std::size_t differing = 0;
      for (std::size_t k = 0; k < ref_a.size(); ++k) differing += (a[k] != ref_a[k]) + (a_values[k] != ref_a[k]);
      EXPECT_EQ(differing, 0u) << type;
      EXPECT_LT(relative_difference(x_all, ref_x), 1e-7) << type;
    }
  }
}

TEST(ResistanceSystem, MinimumEigenvalueIsTheDrag) {
  // Pair terms form a PSD "Laplacian" (sum over pairs of (u_i-u_j).K(u_i-u_j) >= 0) that vanishes
  // on a uniform motion of all particles, so lambda_min(R) = d exactly (6-fold).
  const double d = 0.5;
  const auto sys = make_synthetic(60, d);
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options());
  assemble(rs, sys, PETSC_COMM_WORLD);
  const auto [lmin, lmax] = eigenvalue_estimates(rs.blocks());
  EXPECT_GT(lmin, 0.0);
  EXPECT_GE(lmin, d * (1 - 1e-8));  // Ritz values cannot undershoot lambda_min
  EXPECT_LT(lmin, d * 1.01);
  // Gershgorin upper bound on lambda_max, from the dense reference.
  double gershgorin = 0;
  if (comm_rank() == 0) {
    const auto a = dense_reference(sys);
    const std::size_t n = 360;
    for (std::size_t i = 0; i < n; ++i) {
      double s = 0;
      for (std::size_t j = 0; j < n; ++j) s += std::abs(a[i * n + j]);
      gershgorin = std::max(gershgorin, s);
    }
  }
  MPI_Bcast(&gershgorin, 1, MPI_DOUBLE, 0, PETSC_COMM_WORLD);
  EXPECT_LE(lmax, gershgorin * (1 + 1e-12));
  EXPECT_GT(lmax, lmin);
}

TEST(ResistanceSystem, SolutionMatchesDenseCholesky) {
  const auto sys = make_synthetic(60, 1.0, 2, 5);
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options(1e-12));
  assemble(rs, sys, PETSC_COMM_WORLD);
  const auto b = local_rhs(sys);
  std::vector<double> x(b.size()), y(b.size());
  const SolveStats stats = rs.solve(b.data(), x.data(), 0);
  EXPECT_GT(stats.reason, 0);
  rs.multiply(x.data(), y.data());
  const auto b_all = gather_vector(b), x_all = gather_vector(x), y_all = gather_vector(y);
  if (comm_rank() == 0) {
    const auto a = dense_reference(sys);
    const auto x_ref = dense_cholesky_solve(a, b_all);
    EXPECT_LT(relative_difference(x_all, x_ref), 1e-7);
    // multiply() against the dense product.
    std::vector<double> ax(b_all.size(), 0.0);
    for (std::size_t i = 0; i < ax.size(); ++i)
      for (std::size_t j = 0; j < ax.size(); ++j) ax[i] += a[i * ax.size() + j] * x_all[j];
    EXPECT_LT(relative_difference(y_all, ax), 1e-13);
  }
}

TEST(ResistanceSystem, SameStructureKeepsTheMatrixAndANewOneRebuildsIt) {
  auto sys = make_synthetic(100, 1.0);
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options());
  assemble(rs, sys, PETSC_COMM_WORLD);
  const Mat first = rs.matrix();
  EXPECT_EQ(rs.blocks().structure_builds(), 1);
  auto [lo, hi] = owned_range(sys.n_particles, comm_rank(), comm_size());
  auto all = sys.columns();
  std::vector<std::vector<PetscInt>> mine(all.begin() + lo, all.begin() + hi);
  EXPECT_FALSE(rs.set_structure(hi - lo, lo, mine));
  EXPECT_EQ(rs.matrix(), first);
  EXPECT_EQ(rs.blocks().structure_builds(), 1);
  // Reassembly on the kept structure gives the reference matrix again (values were zeroed).
  assemble(rs, sys, PETSC_COMM_WORLD, false);
  auto a = gather_dense(rs.blocks());
  if (comm_rank() == 0) {
    EXPECT_TRUE(a == dense_reference(sys));
  }

  // A block outside the structure and a row owned elsewhere are errors, not silent changes.
  rs.begin_assembly();
  const PetscInt far = (lo + sys.n_particles / 2) % sys.n_particles;
  bool far_is_neighbour = false;
  if (hi > lo)
    for (PetscInt c : mine[0]) far_is_neighbour |= c == far;
  if (hi > lo && !far_is_neighbour) {
    EXPECT_THROW(rs.add_block(lo, far, Block6{}), std::out_of_range);
  }
  if (comm_size() > 1) {
    EXPECT_THROW(rs.add_block((hi) % sys.n_particles, (hi) % sys.n_particles, Block6{}), std::out_of_range);
  }
  rs.end_assembly();

  // One more pair: new pattern, new matrix, still equal to the reference.
  sys.pairs.push_back({0, sys.n_particles - 1, testing::pair_block({0.0, 0.0, 1.0}, 1.5)});
  assemble(rs, sys, PETSC_COMM_WORLD);
  EXPECT_EQ(rs.blocks().structure_builds(), 2);
  a = gather_dense(rs.blocks());
  if (comm_rank() == 0) {
    EXPECT_TRUE(a == dense_reference(sys));
  }
}

TEST(ResistanceSystem, NonConvergenceThrowsWithTheReason) {
  ScopedOption opt("-jfnoconv_ksp_max_it", "2");
  const auto sys = make_synthetic(100, 1.0, 2, 10);
  ResistanceSystem rs(PETSC_COMM_WORLD, "jfnoconv_", jamflow::testing_support::reference_solver_options());
  assemble(rs, sys, PETSC_COMM_WORLD);
  const auto b = local_rhs(sys);
  std::vector<double> x(b.size());
  try {
    rs.solve(b.data(), x.data(), 0);
    ADD_FAILURE() << "expected SolverError";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("KSP_DIVERGED_ITS"), std::string::npos) << msg;
    EXPECT_NE(msg.find("after 2 iterations"), std::string::npos) << msg;
    EXPECT_NE(msg.find("bjacobi (sub icc)"), std::string::npos) << msg;
    if (comm_rank() == 0) std::printf("[ message  ] %s\n", msg.c_str());
  }
}

TEST(ResistanceSystem, WarmStartReducesIterations) {
  const auto sys = make_synthetic(300, 1.0, 2, 30);
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options());
  assemble(rs, sys, PETSC_COMM_WORLD);
  const auto b = local_rhs(sys);
  auto b2 = b;
  for (std::size_t k = 0; k < b2.size(); ++k) b2[k] *= 1.0 + 1e-4 * std::sin(0.1 * k);  // nearby rhs
  std::vector<double> x(b.size()), x_cold(b.size()), x_warm(b.size());
  rs.solve(b.data(), x.data(), 0);
  const auto cold = rs.solve(b2.data(), x_cold.data(), 1);  // fresh slot: zero initial guess
  const auto warm = rs.solve(b2.data(), x_warm.data(), 0);  // slot 0 starts from x
  if (comm_rank() == 0)
    std::printf("[ warm     ] cold %d iterations, warm %d iterations\n", int(cold.iterations), int(warm.iterations));
  EXPECT_LT(warm.iterations, cold.iterations);
  EXPECT_LT(relative_difference(x_warm, x_cold), 1e-6);

  // The KSPMatSolve path gives the same solutions.
  std::vector<double> y0(b.size()), y1(b.size());
  ResistanceSystem rs2(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options(1e-10)),
      separate(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options(1e-10));
  assemble(rs2, sys, PETSC_COMM_WORLD);
  assemble(separate, sys, PETSC_COMM_WORLD);
  separate.solve(b.data(), x.data(), 0);
  separate.solve(b2.data(), x_cold.data(), 1);
  rs2.solve_many({b.data(), b2.data()}, {y0.data(), y1.data()}, {0, 1}, MultiRhsMethod::kKspMatSolve);
  EXPECT_LT(relative_difference(y0, x), 1e-8);
  EXPECT_LT(relative_difference(y1, x_cold), 1e-8);
}

class ReassemblyRefresh : public ::testing::TestWithParam<jamflow::hydro::PreconditionerKind> {};

TEST_P(ReassemblyRefresh, ReassemblyRefreshesThePreconditioner) {
  // Same structure, very different values: a stale ICC factor or stale inverted diagonal blocks
  // of the soft matrix would need more iterations than a fresh solver on the stiff matrix
  // (toolchain.md: none/jacobi 40 -> 170+). Point-block Jacobi takes its blocks from PETSc's
  // cached MatInvertBlockDiagonal; a PETSc whose re-assembly with the same nonzero pattern does
  // not invalidate that cache (reported for versions after Debian's 3.18) fails here.
  const auto soft = make_synthetic(300, 1.0, 2, 0);
  const auto stiff = make_synthetic(300, 1.0, 2, 60);
  const auto b = local_rhs(soft);
  std::vector<double> x(b.size());
  auto options = jamflow::testing_support::reference_solver_options();
  options.preconditioner = GetParam();
  ResistanceSystem reused(PETSC_COMM_WORLD, "", options), fresh(PETSC_COMM_WORLD, "", options);
  assemble(reused, soft, PETSC_COMM_WORLD);
  reused.solve(b.data(), x.data(), 0);
  assemble(reused, stiff, PETSC_COMM_WORLD, false);
  const auto after = reused.solve(b.data(), x.data(), 1);
  assemble(fresh, stiff, PETSC_COMM_WORLD);
  const auto reference = fresh.solve(b.data(), x.data(), 1);
  EXPECT_EQ(after.iterations, reference.iterations);
  // The same through assemble_all's direct writes into the BAIJ arrays.
  ResistanceSystem direct(PETSC_COMM_WORLD, "", options);
  assemble_values(direct, soft, PETSC_COMM_WORLD);
  direct.solve(b.data(), x.data(), 0);
  assemble_values(direct, stiff, PETSC_COMM_WORLD, false);
  EXPECT_TRUE(direct.blocks().writes_values_directly());
  EXPECT_EQ(direct.solve(b.data(), x.data(), 1).iterations, reference.iterations);
}

INSTANTIATE_TEST_SUITE_P(Preconditioners, ReassemblyRefresh,
                         ::testing::Values(jamflow::hydro::PreconditionerKind::block_icc,
                                           jamflow::hydro::PreconditionerKind::point_block_jacobi));

TEST(ResistanceSystem, ZeroRightHandSideGivesZero) {
  const auto sys = make_synthetic(30, 1.0);
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options());
  assemble(rs, sys, PETSC_COMM_WORLD);
  std::vector<double> b(rs.local_size(), 0.0), x(rs.local_size(), 1.0);
  rs.solve(b.data(), x.data(), 0);
  rs.solve(b.data(), x.data(), 0);  // warm-started zero rhs must not run into max_it
  for (double v : x) EXPECT_EQ(v, 0.0);
}

TEST(ResistanceSystem, NearSingularStiffSystemConvergesWithDefaultPc) {
  // d = 1e-8 (LF_DEM check inputs, lfdem-method.md 2.4) with 30 pairs x1000 (toolchain.md 5).
  // The rhs is a sum of equal and opposite pair forces, as in the physics (10.3): it has no
  // component on the nearly singular uniform-motion modes.
  const auto sys = make_synthetic(300, 1e-8, 2, 30);
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options());
  assemble(rs, sys, PETSC_COMM_WORLD);
  auto [lo, hi] = owned_range(sys.n_particles, comm_rank(), comm_size());
  std::vector<double> b(6 * static_cast<std::size_t>(hi - lo), 0.0);
  testing::Lcg rng(7);
  for (const auto& p : sys.pairs) {
    double g[6];
    for (double& c : g) c = 2 * rng.uniform() - 1;
    for (int c = 0; c < 6; ++c) {
      if (p.i >= lo && p.i < hi) b[6 * (p.i - lo) + c] += g[c];
      if (p.j >= lo && p.j < hi) b[6 * (p.j - lo) + c] -= g[c];
    }
  }
  std::vector<double> x(b.size()), r(b.size());
  const SolveStats stats = rs.solve(b.data(), x.data(), 0);
  rs.multiply(x.data(), r.data());
  const double residual = testing::global_relative_difference(r, b);  // ||b - R x|| / ||b||
  if (comm_rank() == 0)
    std::printf("[ stiff    ] d=1e-8, 30 pairs x1000, %d ranks: %d iterations, true relative residual %.2e, %.1f ms\n",
                comm_size(), int(stats.iterations), residual, 1e3 * stats.seconds);
  EXPECT_GT(stats.reason, 0);
  EXPECT_LT(residual, 1e-7);
}

// The off-rank blocks coupled to this rank's rows by a pair: one layer of overlap.
std::vector<PetscInt> coupled_off_rank_blocks(const SyntheticSystem& sys) {
  auto [lo, hi] = owned_range(sys.n_particles, comm_rank(), comm_size());
  auto owned = [lo = lo, hi = hi](PetscInt b) { return b >= lo && b < hi; };
  std::vector<PetscInt> out;
  for (const auto& p : sys.pairs) {
    if (owned(p.i) && !owned(p.j)) out.push_back(p.j);
    if (owned(p.j) && !owned(p.i)) out.push_back(p.i);
  }
  return out;  // duplicates are allowed
}

TEST(ResistanceSystem, OverlapGivesAdditiveSchwarzWithTheDenseSolution) {
  // Stiff pairs (x1000) make the couplings that block Jacobi cuts matter.
  const auto sys = make_synthetic(120, 1e-3, 2, 20);
  const auto b = local_rhs(sys);
  auto solve_with = [&](const std::vector<PetscInt>& overlap, std::string& pc) {
    ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options(1e-12));
    assemble(rs, sys, PETSC_COMM_WORLD, true, overlap);
    std::vector<double> x(b.size());
    const SolveStats st = rs.solve(b.data(), x.data(), 0);
    EXPECT_GT(st.reason, 0);
    pc = rs.solver().pc_description();
    if (comm_rank() == 0)
      std::printf("[ overlap  ] %d ranks, %s: %d iterations\n", comm_size(), pc.c_str(), int(st.iterations));
    return x;
  };
  std::string pc_plain, pc_overlap;
  const auto x_plain = solve_with({}, pc_plain);
  const auto x_overlap = solve_with(coupled_off_rank_blocks(sys), pc_overlap);
  EXPECT_EQ(pc_plain.rfind("bjacobi (sub icc)", 0), 0u) << pc_plain;
  if (comm_size() > 1)
    EXPECT_EQ(pc_overlap.rfind("asm (sub icc)", 0), 0u) << pc_overlap;
  else
    EXPECT_EQ(pc_overlap, pc_plain);  // one rank: nothing is off-rank, block Jacobi stays
  const auto b_all = gather_vector(b), x_all = gather_vector(x_overlap), x_plain_all = gather_vector(x_plain);
  if (comm_rank() == 0) {
    const auto x_ref = dense_cholesky_solve(dense_reference(sys), b_all);
    EXPECT_LT(relative_difference(x_all, x_ref), 1e-7);
    EXPECT_LT(relative_difference(x_plain_all, x_ref), 1e-7);
  }
}

TEST(ResistanceSystem, IncompleteFactorisationBreakdownFallsBackToTheShiftedMatrix) {
  // A (x) I6 with this SPD A (lambda_min 0.163): its ICC(0) meets a negative pivot at row 4
  // (checked by hand with the no-fill recurrence), while ICC(0) of A + 0.05 diag(A) does not.
  // Found by a random search over this sparsity pattern (a 5-cycle plus the chord 0-2).
  const double a[5][5] = {{3, 1, -2, 0, -3}, {1, 3, -1, 0, 0}, {-2, -1, 5, -3, 0}, {0, 0, -3, 4, 2}, {-3, 0, 0, 2, 5}};
  auto [lo, hi] = owned_range(5, comm_rank(), comm_size());
  std::vector<std::vector<PetscInt>> cols;
  for (PetscInt i = lo; i < hi; ++i) {
    cols.emplace_back();
    for (PetscInt j = 0; j < 5; ++j)
      if (a[i][j] != 0) cols.back().push_back(j);
  }
  // On several ranks every block is overlapped by all the others (additive Schwarz), so each
  // rank factors the whole matrix and meets the same breakdown.
  std::vector<PetscInt> others;
  for (PetscInt j = 0; j < 5; ++j)
    if (j < lo || j >= hi) others.push_back(j);
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options(1e-12));
  std::vector<double> b(6 * static_cast<std::size_t>(hi - lo)), x(b.size()), r(b.size());
  for (std::size_t k = 0; k < b.size(); ++k) b[k] = std::cos(0.37 * static_cast<double>(6 * lo + k));
  // Twice: the second set_structure (same pattern, as at a rebuild) retries the configured PC.
  for (int round = 1; round <= 2; ++round) {
    rs.set_structure(hi - lo, lo, cols, others);
    rs.solver().clear_warm_starts();  // as after a rebuild: else the first round's answer is the guess
    rs.begin_assembly();
    for (PetscInt i = lo; i < hi; ++i)
      for (PetscInt j = 0; j < 5; ++j) {
        if (a[i][j] == 0) continue;
        Block6 blk{};
        for (int k = 0; k < 6; ++k) blk[7 * k] = a[i][j];  // a_ij I6
        rs.add_block(i, j, blk);
      }
    rs.end_assembly();
    const SolveStats st = rs.solve(b.data(), x.data(), 0);
    rs.multiply(x.data(), r.data());
    EXPECT_GT(st.reason, 0);
    EXPECT_LT(testing::global_relative_difference(r, b), 1e-10);
    EXPECT_EQ(rs.solver().preconditioner_fallbacks(), round);  // broke down again after the retry
    // Stage 1 kept the factorisation (only its matrix is shifted).
    EXPECT_EQ(rs.solver().pc_description().rfind(comm_size() == 1 ? "bjacobi (sub icc)" : "asm (sub icc)", 0), 0u)
        << rs.solver().pc_description();
  }
}

// The parts on their own: what BlockMatrix::set_structure reports, and that MobilitySolver
// refuses a matrix it was not told about. Two diagonal blocks per rank.
std::vector<std::vector<PetscInt>> diagonal_pattern(PetscInt first, PetscInt n) {
  std::vector<std::vector<PetscInt>> cols(static_cast<std::size_t>(n));
  for (PetscInt r = 0; r < n; ++r) cols[r] = {first + r};
  return cols;
}

TEST(BlockMatrix, StructureChangeSaysWhetherTheMatrixAndTheSizesChanged) {
  BlockMatrix m(PETSC_COMM_WORLD);
  const PetscInt first = 2 * comm_rank();
  StructureChange c = m.set_structure(2, first, diagonal_pattern(first, 2));
  EXPECT_TRUE(c.rebuilt);
  EXPECT_TRUE(c.sizes_changed);
  c = m.set_structure(2, first, diagonal_pattern(first, 2));
  EXPECT_FALSE(c.rebuilt);
  auto coupled = diagonal_pattern(first, 2);
  coupled[0].push_back(first + 1);
  coupled[1].push_back(first);
  c = m.set_structure(2, first, coupled);
  EXPECT_TRUE(c.rebuilt);
  EXPECT_FALSE(c.sizes_changed);
  EXPECT_EQ(m.structure_blocks(), 4u);
  EXPECT_EQ(m.structure_slot(first + 1, first), 2u);
  c = m.set_structure(3, 3 * comm_rank(), diagonal_pattern(3 * comm_rank(), 3));
  EXPECT_TRUE(c.sizes_changed);
  EXPECT_EQ(m.structure_builds(), 3);
}

TEST(MobilitySolver, SolvesOnlyAnAssemblyItWasToldAbout) {
  BlockMatrix m(PETSC_COMM_WORLD);
  MobilitySolver solver(m, jamflow::testing_support::reference_solver_options(1e-12));
  const PetscInt first = 2 * comm_rank();
  solver.set_structure(m.set_structure(2, first, diagonal_pattern(first, 2)));
  Block6 twice{};
  for (int k = 0; k < 6; ++k) twice[k * 7] = 2.0;  // R = 2 I
  m.begin_assembly();
  for (PetscInt r = first; r < first + 2; ++r) m.add_block(r, r, twice);
  m.end_assembly();
  std::vector<double> b(12), x(12);
  for (std::size_t k = 0; k < b.size(); ++k) b[k] = 1.0 + static_cast<double>(k);
  EXPECT_THROW(solver.solve(b.data(), x.data(), 0), std::logic_error);
  solver.matrix_assembled();
  solver.solve(b.data(), x.data(), 0);
  for (std::size_t k = 0; k < b.size(); ++k) EXPECT_NEAR(x[k], 0.5 * b[k], 1e-12 * b[k]);
}

TEST(ResistanceSystem, BadInputIsRejected) {
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options());
  auto bad_rtol = jamflow::testing_support::reference_solver_options(0.0),
       bad_max_it = jamflow::testing_support::reference_solver_options();
  bad_max_it.max_iterations = 0;
  EXPECT_THROW(ResistanceSystem(PETSC_COMM_WORLD, "", bad_rtol), std::invalid_argument);
  EXPECT_THROW(ResistanceSystem(PETSC_COMM_WORLD, "", bad_max_it), std::invalid_argument);
  EXPECT_THROW(rs.begin_assembly(), std::logic_error);
  // Missing diagonal.
  auto [lo, hi] = owned_range(10, comm_rank(), comm_size());
  std::vector<std::vector<PetscInt>> cols(static_cast<std::size_t>(hi - lo));
  EXPECT_THROW(rs.set_structure(hi - lo, lo, cols), std::invalid_argument);
  // Wrong first block.
  for (PetscInt r = 0; r < hi - lo; ++r) cols[r] = {lo + r};
  EXPECT_THROW(rs.set_structure(hi - lo, lo + 1, cols), std::invalid_argument);
  // An overlap block that this rank owns, or outside the matrix.
  if (hi > lo)
    EXPECT_THROW(rs.set_structure(hi - lo, lo, cols, {lo}), std::invalid_argument);
  else
    EXPECT_THROW(rs.set_structure(hi - lo, lo, cols, {-1}), std::invalid_argument);
  EXPECT_THROW(rs.set_structure(hi - lo, lo, cols, {10}), std::invalid_argument);
}

}  // namespace
}  // namespace jamflow::hydro
