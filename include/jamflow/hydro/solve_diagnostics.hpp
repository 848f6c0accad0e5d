#pragma once
// What a mobility solve reports (iterations, residual, time) and how a failed one is described
// (docs/solver.md, "Convergence policy").
#include <stdexcept>
#include <string>

#include <petscksp.h>

namespace jamflow::hydro {

/// Thrown when a solve does not converge (message: one line with the diagnosis).
class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SolveStats {
  PetscInt iterations = 0;
  double residual_norm = 0.0;  ///< KSP's final residual norm (true residual with the default norm type)
  KSPConvergedReason reason = KSP_CONVERGED_ITERATING;
  double seconds = 0.0;  ///< wall time of the KSP call (includes a PC setup after a new assembly)
};

/// The KSP's report on its last solve, with `seconds` as given. Not collective.
SolveStats solve_stats(KSP ksp, double seconds);

/// One line: reason name and code, iterations, true residual ||b - A x||, ||b||, their ratio,
/// matrix size and type, KSP type and `pc_description`. Collective (computes A x).
std::string convergence_failure(Mat a, KSP ksp, Vec b, Vec x, KSPConvergedReason reason, PetscInt iterations,
                                const std::string& pc_description);

}  // namespace jamflow::hydro
