#pragma once
// Inspection of an assembled resistance matrix (docs/solver.md, "Diagnostics"): extreme
// eigenvalues, symmetry, the whole matrix on one rank for cross-rank-count comparisons.
// Tests and benchmarks use these; the engine does not. All collective.
#include <string>
#include <utility>
#include <vector>

#include "jamflow/hydro/block_matrix.hpp"

namespace jamflow::hydro {

/// Sorted (row, column, value) triplets of a gathered matrix; only filled on the root rank.
struct MatrixTriplets {
  PetscInt size = 0;  ///< global number of rows (= columns)
  std::vector<PetscInt> rows, cols;
  std::vector<double> values;
};

/// Lanczos (CG without preconditioner, options prefix `<matrix prefix>eig_`) estimates of the
/// extreme eigenvalues {min, max}. Ritz values lie inside [lambda_min, lambda_max]; if CG meets
/// a direction of non-positive curvature the minimum is reported as <= 0.
std::pair<double, double> eigenvalue_estimates(const BlockMatrix& m);
/// MatIsTranspose on an AIJ copy (MatIsSymmetric would only return the MAT_SYMMETRIC flag).
bool is_symmetric(const BlockMatrix& m, double tol);
MatrixTriplets gather_triplets(const BlockMatrix& m, int root = 0);    ///< stored entries, sorted by (row, col)
std::vector<double> gather_dense(const BlockMatrix& m, int root = 0);  ///< row-major size x size on root, else empty

}  // namespace jamflow::hydro
