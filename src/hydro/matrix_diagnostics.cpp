// Inspection of the assembled R_FU (docs/solver.md, "Diagnostics").
#include "jamflow/hydro/matrix_diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <petscksp.h>

#include "petsc_check.hpp"

namespace jamflow::hydro {
namespace {

// Copies the matrix into an AIJ matrix that the caller destroys (MatIsTranspose, MatGetRow on
// all stored entries work on AIJ for every source type; docs/solver.md).
Mat aij_copy(Mat source) {
  Mat copy = nullptr;
  JF_PETSC(MatConvert(source, MATAIJ, MAT_INITIAL_MATRIX, &copy));
  return copy;
}

// Deterministic start vector, independent of the rank count: component i of the global vector.
double probe_component(PetscInt global_index) {
  return 1.0 + 0.5 * std::sin(0.7 * static_cast<double>(global_index) + 0.3);
}

KSP lanczos_ksp(const BlockMatrix& m) {
  KSP k = nullptr;
  JF_PETSC(KSPCreate(m.comm(), &k));
  JF_PETSC(KSPSetOptionsPrefix(k, (m.options_prefix() + "eig_").c_str()));
  JF_PETSC(KSPSetOperators(k, m.handle(), m.handle()));
  JF_PETSC(KSPSetType(k, KSPCG));
  PC pc = nullptr;
  JF_PETSC(KSPGetPC(k, &pc));
  JF_PETSC(PCSetType(pc, PCNONE));
  JF_PETSC(KSPSetNormType(k, KSP_NORM_UNPRECONDITIONED));
  JF_PETSC(KSPSetTolerances(k, 1e-12, PETSC_DEFAULT, PETSC_DEFAULT, std::min<PetscInt>(m.global_size(), 2000)));
  JF_PETSC(KSPSetComputeEigenvalues(k, PETSC_TRUE));
  JF_PETSC(KSPSetFromOptions(k));
  return k;
}

}  // namespace

std::pair<double, double> eigenvalue_estimates(const BlockMatrix& m) {
  // Lanczos through unpreconditioned CG: the Ritz values of the CG tridiagonal matrix estimate
  // the spectrum of R itself. A non-positive curvature p.Rp <= 0 proves lambda_min <= 0.
  m.require_structure("eigenvalue_estimates");
  KSP k = lanczos_ksp(m);
  Vec b = nullptr, x = nullptr;
  JF_PETSC(MatCreateVecs(m.handle(), &x, &b));
  PetscInt lo = 0, hi = 0;
  JF_PETSC(VecGetOwnershipRange(b, &lo, &hi));
  PetscScalar* a = nullptr;
  JF_PETSC(VecGetArrayWrite(b, &a));
  for (PetscInt i = lo; i < hi; ++i) a[i - lo] = probe_component(i);
  JF_PETSC(VecRestoreArrayWrite(b, &a));
  JF_PETSC(KSPSolve(k, b, x));
  KSPConvergedReason reason;
  PetscInt its = 0;
  JF_PETSC(KSPGetConvergedReason(k, &reason));
  JF_PETSC(KSPGetIterationNumber(k, &its));
  std::vector<PetscReal> re(static_cast<std::size_t>(its) + 2), im(static_cast<std::size_t>(its) + 2);
  PetscInt n_eig = 0;
  JF_PETSC(KSPComputeEigenvalues(k, its + 2, re.data(), im.data(), &n_eig));
  VecDestroy(&b);
  VecDestroy(&x);
  KSPDestroy(&k);
  double lmin = 0.0, lmax = 0.0;
  if (n_eig > 0) {
    lmin = *std::min_element(re.begin(), re.begin() + n_eig);
    lmax = *std::max_element(re.begin(), re.begin() + n_eig);
  }
  if (reason == KSP_DIVERGED_INDEFINITE_MAT) lmin = std::min(lmin, 0.0);
  return {lmin, lmax};
}

bool is_symmetric(const BlockMatrix& m, double tol) {
  m.require_structure("is_symmetric");
  // MatIsTranspose(A, A) compares the entries; MatIsSymmetric would just return the
  // MAT_SYMMETRIC flag that the matrix carries.
  Mat copy = aij_copy(m.handle());
  PetscBool symmetric = PETSC_FALSE;
  JF_PETSC(MatIsTranspose(copy, copy, tol, &symmetric));
  MatDestroy(&copy);
  return symmetric == PETSC_TRUE;
}

MatrixTriplets gather_triplets(const BlockMatrix& m, int root) {
  m.require_structure("gather_triplets");
  Mat copy = aij_copy(m.handle());  // MatGetRow of SBAIJ gives only the upper triangle
  PetscInt lo = 0, hi = 0;
  JF_PETSC(MatGetOwnershipRange(copy, &lo, &hi));
  std::vector<PetscInt> rows, cols;
  std::vector<double> vals;
  for (PetscInt i = lo; i < hi; ++i) {
    PetscInt n = 0;
    const PetscInt* c = nullptr;
    const PetscScalar* v = nullptr;
    JF_PETSC(MatGetRow(copy, i, &n, &c, &v));
    for (PetscInt k = 0; k < n; ++k) {
      rows.push_back(i);
      cols.push_back(c[k]);
      vals.push_back(v[k]);
    }
    JF_PETSC(MatRestoreRow(copy, i, &n, &c, &v));
  }
  MatDestroy(&copy);
  const MPI_Comm comm = m.comm();
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int count = static_cast<int>(rows.size());
  std::vector<int> counts(size), displs(size);
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, root, comm);
  int total = 0;
  if (rank == root) {
    for (int p = 0; p < size; ++p) {
      displs[p] = total;
      total += counts[p];
    }
  }
  MatrixTriplets all;
  all.size = m.global_size();
  std::vector<PetscInt> r_all(rank == root ? total : 0), c_all(rank == root ? total : 0);
  std::vector<double> v_all(rank == root ? total : 0);
  MPI_Gatherv(rows.data(), count, MPIU_INT, r_all.data(), counts.data(), displs.data(), MPIU_INT, root, comm);
  MPI_Gatherv(cols.data(), count, MPIU_INT, c_all.data(), counts.data(), displs.data(), MPIU_INT, root, comm);
  MPI_Gatherv(vals.data(), count, MPI_DOUBLE, v_all.data(), counts.data(), displs.data(), MPI_DOUBLE, root, comm);
  if (rank != root) return all;
  std::vector<std::size_t> order(static_cast<std::size_t>(total));
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return r_all[a] != r_all[b] ? r_all[a] < r_all[b] : c_all[a] < c_all[b];
  });
  for (std::size_t k : order) {
    all.rows.push_back(r_all[k]);
    all.cols.push_back(c_all[k]);
    all.values.push_back(v_all[k]);
  }
  return all;
}

std::vector<double> gather_dense(const BlockMatrix& m, int root) {
  MatrixTriplets t = gather_triplets(m, root);
  int rank = 0;
  MPI_Comm_rank(m.comm(), &rank);
  if (rank != root) return {};
  const std::size_t n = static_cast<std::size_t>(t.size);
  std::vector<double> dense(n * n, 0.0);
  for (std::size_t k = 0; k < t.values.size(); ++k) {
    dense[static_cast<std::size_t>(t.rows[k]) * n + static_cast<std::size_t>(t.cols[k])] = t.values[k];
  }
  return dense;
}

}  // namespace jamflow::hydro
