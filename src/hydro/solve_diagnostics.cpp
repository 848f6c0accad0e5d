// Solve statistics and the one-line diagnosis of a failed solve (docs/solver.md, "Convergence policy").
#include "jamflow/hydro/solve_diagnostics.hpp"

#include <sstream>

#include "petsc_check.hpp"

namespace jamflow::hydro {

SolveStats solve_stats(KSP ksp, double seconds) {
  SolveStats stats;
  JF_PETSC(KSPGetConvergedReason(ksp, &stats.reason));
  JF_PETSC(KSPGetIterationNumber(ksp, &stats.iterations));
  JF_PETSC(KSPGetResidualNorm(ksp, &stats.residual_norm));
  stats.seconds = seconds;
  return stats;
}

std::string convergence_failure(Mat a, KSP ksp, Vec b, Vec x, KSPConvergedReason reason, PetscInt iterations,
                                const std::string& pc_description) {
  Vec r = nullptr;
  PetscReal true_residual = 0.0, rhs_norm = 0.0;
  JF_PETSC(VecDuplicate(b, &r));
  JF_PETSC(MatMult(a, x, r));
  JF_PETSC(VecAYPX(r, -1.0, b));  // r = b - A x
  JF_PETSC(VecNorm(r, NORM_2, &true_residual));
  JF_PETSC(VecNorm(b, NORM_2, &rhs_norm));
  JF_PETSC(VecDestroy(&r));
  PetscInt size = 0;
  MatType mat_type = nullptr;
  KSPType ksp_type = nullptr;
  JF_PETSC(MatGetSize(a, &size, nullptr));
  JF_PETSC(MatGetType(a, &mat_type));
  JF_PETSC(KSPGetType(ksp, &ksp_type));
  std::ostringstream msg;
  msg << "resistance solve did not converge: reason KSP_" << KSPConvergedReasons[reason] << " (" << reason << ") after "
      << iterations << " iterations; true residual " << true_residual << ", rhs norm " << rhs_norm << " (relative "
      << (rhs_norm > 0 ? true_residual / rhs_norm : 0.0) << "); matrix " << size << "x" << size << " "
      << (mat_type ? mat_type : "unknown") << "; ksp " << ksp_type << ", pc " << pc_description;
  return msg.str();
}

}  // namespace jamflow::hydro
