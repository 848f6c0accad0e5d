// Tests of the projected initial guesses and the preconditioner lag (module hydro,
// solution_history.hpp, docs/solver.md). References: exact algebra (a combination of stored
// solutions is reproduced exactly; the Galerkin guess minimises the energy-norm error over
// the span, so it beats each stored vector and zero), an independent tight CG solve, and the
// documented refactorisation pattern.
#include <gtest/gtest.h>
#include <mpi.h>
#include <petscksp.h>

#include <cmath>
#include <vector>

#include "jamflow/hydro/solution_history.hpp"
#include "support/reference_solver_options.hpp"
#include "synthetic_system.hpp"

namespace jamflow::hydro {
namespace {

using testing::assemble;
using testing::make_synthetic;
using testing::owned_range;

using testing::comm_rank;

// A distributed Vec with the matrix's layout holding `local`.
Vec make_vec(Mat R, const std::vector<double>& local) {
  Vec v = nullptr;
  MatCreateVecs(R, &v, nullptr);
  PetscScalar* a = nullptr;
  VecGetArrayWrite(v, &a);
  for (std::size_t k = 0; k < local.size(); ++k) a[k] = local[k];
  VecRestoreArrayWrite(v, &a);
  return v;
}

std::vector<double> local_wave(const ResistanceSystem& rs, double freq, double phase) {
  std::vector<double> b(static_cast<std::size_t>(rs.local_size()));
  const PetscInt first = 6 * rs.first_block();
  for (std::size_t k = 0; k < b.size(); ++k) b[k] = std::cos(freq * static_cast<double>(first + k) + phase);
  return b;
}

// Energy norm ||x - y||_R (collective).
double energy_distance(Mat R, Vec x, Vec y) {
  Vec d = nullptr, Rd = nullptr;
  VecDuplicate(x, &d);
  VecDuplicate(x, &Rd);
  VecWAXPY(d, -1.0, y, x);
  MatMult(R, d, Rd);
  PetscScalar e = 0;
  VecDot(d, Rd, &e);
  VecDestroy(&d);
  VecDestroy(&Rd);
  return std::sqrt(e);
}

double relative_distance(Vec x, Vec y) {
  Vec d = nullptr;
  VecDuplicate(x, &d);
  VecWAXPY(d, -1.0, y, x);
  PetscReal nd = 0, ny = 0;
  VecNorm(d, NORM_2, &nd);
  VecNorm(y, NORM_2, &ny);
  VecDestroy(&d);
  return nd / ny;
}

// Tight solve of R x = b into a new Vec.
Vec tight_solution(ResistanceSystem& rs, const std::vector<double>& b, int slot) {
  std::vector<double> x(b.size());
  rs.solve(b.data(), x.data(), slot);
  return make_vec(rs.matrix(), x);
}

TEST(SolveSemidefinite, MatchesTheExactSolutionOfAnSpdSystem) {
  // G = A^T A + I for a fixed A; c_exact chosen, r = G c_exact.
  const std::size_t m = 4;
  const double A[4][4] = {{2, -1, 0, 0.5}, {1, 3, -1, 0}, {0, 1, 4, 1}, {0.2, 0, -1, 1}};
  std::vector<double> G(m * m, 0.0);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = 0; j < m; ++j) {
      for (std::size_t k = 0; k < m; ++k) G[i * m + j] += A[k][i] * A[k][j];
      if (i == j) G[i * m + j] += 1.0;
    }
  const std::vector<double> c_exact = {1.0, -2.0, 0.5, 3.0};
  std::vector<double> r(m, 0.0);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = 0; j < m; ++j) r[i] += G[i * m + j] * c_exact[j];
  const auto c = solve_semidefinite(G, r);
  for (std::size_t i = 0; i < m; ++i) EXPECT_NEAR(c[i], c_exact[i], 1e-12);
}

TEST(SolveSemidefinite, DropsADependentDirection) {
  // Vectors v1, v2 = 2 v1 (dependent), v3 with Gram matrix G = V^T V; r = V^T b for b = v1 + v3.
  // Any solution reproduces V c = b; the dependent direction gets no coefficient of its own.
  const std::vector<std::vector<double>> v = {{1, 0, 1}, {2, 0, 2}, {0, 1, -1}};
  const std::vector<double> b = {1, 1, 0};
  std::vector<double> G(9), r(3);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) G[i * 3 + j] = v[i][0] * v[j][0] + v[i][1] * v[j][1] + v[i][2] * v[j][2];
    r[i] = v[i][0] * b[0] + v[i][1] * b[1] + v[i][2] * b[2];
  }
  const auto c = solve_semidefinite(G, r);
  for (int k = 0; k < 3; ++k) {
    double vc = 0;
    for (int i = 0; i < 3; ++i) vc += c[i] * v[i][k];
    EXPECT_NEAR(vc, b[k], 1e-12);
  }
  EXPECT_TRUE(c[0] == 0.0 || c[1] == 0.0);
  EXPECT_EQ(solve_semidefinite(std::vector<double>(4, 0.0), {0.0, 0.0}), (std::vector<double>{0.0, 0.0}));
}

TEST(SolutionHistory, ReproducesACombinationOfStoredSolutions) {
  const auto sys = make_synthetic(80, 1.0, 2, 8);
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options(1e-13));
  assemble(rs, sys, PETSC_COMM_WORLD);
  const auto b1 = local_wave(rs, 0.37, 0.0), b2 = local_wave(rs, 0.11, 1.0);
  Vec x1 = tight_solution(rs, b1, 0), x2 = tight_solution(rs, b2, 1);
  SolutionHistory h(3);
  h.record(0, x1);
  h.record(0, x2);
  // b3 = 0.3 b1 - 1.7 b2 has the solution 0.3 x1 - 1.7 x2 exactly.
  std::vector<double> b3(b1.size());
  for (std::size_t k = 0; k < b3.size(); ++k) b3[k] = 0.3 * b1[k] - 1.7 * b2[k];
  Vec b = make_vec(rs.matrix(), b3), guess = nullptr, expected = nullptr;
  VecDuplicate(b, &guess);
  VecDuplicate(b, &expected);
  VecSet(expected, 0.0);
  VecAXPY(expected, 0.3, x1);
  VecAXPY(expected, -1.7, x2);
  EXPECT_TRUE(h.form_guess(rs.matrix(), 0, b, guess));
  EXPECT_LT(relative_distance(guess, expected), 1e-9);
  EXPECT_FALSE(h.form_guess(rs.matrix(), 7, b, guess));  // an empty slot: zero guess
  PetscReal n = 1;
  VecNorm(guess, NORM_2, &n);
  EXPECT_EQ(n, 0.0);
  for (Vec* v : {&x1, &x2, &b, &guess, &expected}) VecDestroy(v);
}

TEST(SolutionHistory, GuessBeatsEveryStoredVectorAndZeroInTheEnergyNorm) {
  const auto sys = make_synthetic(120, 1.0, 2, 12);
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options(1e-13));
  assemble(rs, sys, PETSC_COMM_WORLD);
  std::vector<Vec> stored;
  std::vector<std::vector<double>> rhs;
  SolutionHistory h(3);
  for (int k = 0; k < 4; ++k) {  // depth 3: the first of the four is dropped
    rhs.push_back(local_wave(rs, 0.2 + 0.05 * k, 0.3 * k));
    stored.push_back(tight_solution(rs, rhs.back(), 0));
    h.record(0, stored.back());
  }
  // Near, not in, the span of the kept solutions' right-hand sides.
  std::vector<double> b_new = local_wave(rs, 0.9, 0.45);
  for (std::size_t i = 0; i < b_new.size(); ++i) b_new[i] = 0.6 * rhs[2][i] + 0.5 * rhs[3][i] + 0.1 * b_new[i];
  Vec exact = tight_solution(rs, b_new, 1), b = make_vec(rs.matrix(), b_new), guess = nullptr, zero = nullptr;
  VecDuplicate(b, &guess);
  VecDuplicate(b, &zero);
  VecSet(zero, 0.0);
  ASSERT_TRUE(h.form_guess(rs.matrix(), 0, b, guess));
  const double e_guess = energy_distance(rs.matrix(), guess, exact);
  const double e_zero = energy_distance(rs.matrix(), zero, exact);  // collective: outside the if
  if (comm_rank() == 0) std::printf("[ energy   ] projection error %.3e, zero %.3e\n", e_guess, e_zero);
  EXPECT_LT(e_guess, 0.5 * e_zero);
  for (std::size_t k = 1; k < stored.size(); ++k)
    EXPECT_LE(e_guess, energy_distance(rs.matrix(), stored[k], exact) * (1 + 1e-12)) << "stored vector " << k;
  for (Vec& v : stored) VecDestroy(&v);
  for (Vec* v : {&exact, &b, &guess, &zero}) VecDestroy(v);
}

TEST(SolutionHistory, UsesTheCurrentMatrixAfterAReassembly) {
  // After new values, b = R_new x1 must give x1 back: with stale products R_old x_i it would not.
  const auto soft = make_synthetic(60, 1.0, 2, 0);
  const auto stiff = make_synthetic(60, 1.0, 2, 30);
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options(1e-13));
  assemble(rs, soft, PETSC_COMM_WORLD);
  Vec x1 = tight_solution(rs, local_wave(rs, 0.3, 0.0), 0);
  Vec x2 = tight_solution(rs, local_wave(rs, 0.7, 0.2), 1);
  SolutionHistory h(2);
  h.record(0, x1);
  h.record(0, x2);
  Vec b = nullptr, guess = nullptr;
  VecDuplicate(x1, &b);
  VecDuplicate(x1, &guess);
  ASSERT_TRUE(h.form_guess(rs.matrix(), 0, b, guess));  // products for the soft matrix
  assemble(rs, stiff, PETSC_COMM_WORLD, false);
  h.matrix_changed();
  MatMult(rs.matrix(), x1, b);
  ASSERT_TRUE(h.form_guess(rs.matrix(), 0, b, guess));
  EXPECT_LT(relative_distance(guess, x1), 1e-10);
  for (Vec* v : {&x1, &x2, &b, &guess}) VecDestroy(v);
}

TEST(SolutionHistory, DepthOneIsThePreviousSolution) {
  const auto sys = make_synthetic(40, 1.0);
  ResistanceSystem rs(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options());
  assemble(rs, sys, PETSC_COMM_WORLD);
  Vec x1 = tight_solution(rs, local_wave(rs, 0.3, 0.0), 0), x2 = tight_solution(rs, local_wave(rs, 0.5, 0.0), 0);
  SolutionHistory h(1);
  h.record(0, x1);
  h.record(0, x2);
  Vec guess = nullptr;
  VecDuplicate(x1, &guess);
  ASSERT_TRUE(h.form_guess(rs.matrix(), 0, x1 /* any b */, guess));
  EXPECT_EQ(relative_distance(guess, x2), 0.0);
  EXPECT_THROW(h.set_depth(0), std::invalid_argument);
  for (Vec* v : {&x1, &x2, &guess}) VecDestroy(v);
}

TEST(ResistanceSystem, ProjectedGuessSolvesToTheSameTolerance) {
  // The full path: depth 3 gives the same solutions (to the tolerance) as depth 1.
  const auto sys = make_synthetic(150, 1.0, 2, 15);
  auto depth3 = jamflow::testing_support::reference_solver_options(1e-10);
  depth3.guess_depth = 3;
  ResistanceSystem plain(PETSC_COMM_WORLD, "", jamflow::testing_support::reference_solver_options(1e-10)),
      projected(PETSC_COMM_WORLD, "", depth3);
  for (auto* rs : {&plain, &projected}) assemble(*rs, sys, PETSC_COMM_WORLD);
  int its_plain = 0, its_projected = 0;
  for (int k = 0; k < 6; ++k) {
    const auto b = local_wave(plain, 0.2, 0.1 * k);
    std::vector<double> x_plain(b.size()), x_proj(b.size());
    its_plain += static_cast<int>(plain.solve(b.data(), x_plain.data(), 0).iterations);
    its_projected += static_cast<int>(projected.solve(b.data(), x_proj.data(), 0).iterations);
    EXPECT_LT(testing::global_relative_difference(x_proj, x_plain), 1e-7) << "solve " << k;
  }
  if (comm_rank() == 0) std::printf("[ its      ] depth 1: %d, depth 3: %d\n", its_plain, its_projected);
  EXPECT_LT(its_projected, its_plain);  // right-hand sides on a smooth path: extrapolation helps
}

TEST(ResistanceSystem, PreconditionerLagRefactorsEveryLagAssemblies) {
  const auto sys = make_synthetic(50, 1.0);
  auto lag3 = jamflow::testing_support::reference_solver_options();
  lag3.pc_lag = 3;
  ResistanceSystem rs(PETSC_COMM_WORLD, "", lag3);
  auto reused = [&rs]() {
    PetscBool flag = PETSC_FALSE;
    KSPGetReusePreconditioner(rs.ksp(), &flag);
    return flag == PETSC_TRUE;
  };
  std::vector<bool> pattern;
  assemble(rs, sys, PETSC_COMM_WORLD);  // set_structure: a fresh factorisation
  pattern.push_back(reused());
  for (int k = 0; k < 5; ++k) {
    assemble(rs, sys, PETSC_COMM_WORLD, false);
    pattern.push_back(reused());
  }
  EXPECT_EQ(pattern, (std::vector<bool>{false, true, true, false, true, true}));
  // A forced reuse (the corrector) does not count; a structure call restarts the count.
  rs.solver().reuse_preconditioner(true);
  assemble(rs, sys, PETSC_COMM_WORLD, false);
  EXPECT_TRUE(reused());
  rs.solver().reuse_preconditioner(false);
  assemble(rs, sys, PETSC_COMM_WORLD, false);
  EXPECT_FALSE(reused());
  assemble(rs, sys, PETSC_COMM_WORLD, false);
  EXPECT_TRUE(reused());
  assemble(rs, sys, PETSC_COMM_WORLD, true);  // same structure, kept matrix: still refactors
  EXPECT_FALSE(reused());
  lag3.pc_lag = 0;
  EXPECT_THROW(ResistanceSystem(PETSC_COMM_WORLD, "", lag3), std::invalid_argument);
}

}  // namespace
}  // namespace jamflow::hydro
