#pragma once
// The mobility solve R_FU u = F (docs/method.md section 5.1; docs/solver.md): one PETSc KSP
// (CG) on a BlockMatrix, configured once per structure from SolverOptions and then from
// PETSc's options database (KSPSetFromOptions last, so -<prefix>ksp_* and -<prefix>pc_* win),
// with warm starts from recent solutions (SolutionHistory) and a preconditioner that follows
// PreconditionerPolicy (lag, reuse, breakdown fallbacks, additive Schwarz on overlap blocks).
// Member functions are collective over the matrix's communicator unless noted.
#include <string>
#include <vector>

#include <petscksp.h>

#include "jamflow/hydro/block_matrix.hpp"
#include "jamflow/hydro/preconditioner_policy.hpp"
#include "jamflow/hydro/solution_history.hpp"
#include "jamflow/hydro/solve_diagnostics.hpp"
#include "jamflow/hydro/solver_options.hpp"

namespace jamflow::hydro {

/// How solve_many() treats several right-hand sides.
enum class MultiRhsMethod {
  kSequentialSolves,  ///< one warm-started KSPSolve per right-hand side (measured faster, default)
  kKspMatSolve,       ///< one KSPMatSolve on a MATDENSE block of right-hand sides
};

class MobilitySolver {
 public:
  /// Solves with `matrix` (which must outlive this object); options are validated here.
  MobilitySolver(const BlockMatrix& matrix, const SolverOptions& options);
  ~MobilitySolver();
  MobilitySolver(const MobilitySolver&) = delete;
  MobilitySolver& operator=(const MobilitySolver&) = delete;

  /// After every matrix.set_structure(): a new KSP when the matrix or the overlap blocks
  /// changed (warm starts dropped when the sizes did), the preconditioner lag restarted and a
  /// fallback ended either way. `overlap_blocks` (global blocks owned by other ranks, e.g. the
  /// ghosts near this rank's subdomain) turn block Jacobi into additive Schwarz (PCASM, basic)
  /// whose block on this rank is its own rows plus these (docs/solver.md, "Overlap").
  void set_structure(const StructureChange& change, const std::vector<PetscInt>& overlap_blocks = {});
  /// After every assembly of the matrix (before solving): the KSP's operator changed, the
  /// preconditioner is set up again or kept (lag, reuse), the guesses' products are stale.
  void matrix_assembled();

  /// Solves R x = rhs (local parts, 6 * n_local doubles each), starting from the guess that
  /// the slot's recent solutions give (independent right-hand-side families, SolutionHistory).
  /// A breakdown of the preconditioner is retried with the fallbacks; throws SolverError when
  /// the KSP did not converge. A zero right-hand side returns x = 0 without a KSP call.
  SolveStats solve(const double* rhs_local, double* x_local, int slot);
  /// Several right-hand sides with the same matrix; rhs[k], x[k], slots[k] as in solve().
  std::vector<SolveStats> solve_many(const std::vector<const double*>& rhs_local, const std::vector<double*>& x_local,
                                     const std::vector<int>& slots,
                                     MultiRhsMethod method = MultiRhsMethod::kSequentialSolves);
  void clear_warm_starts();  ///< call when the particle numbering changed but the sizes did not

  /// Keep the current preconditioner through the next assemblies (true), or follow the lag
  /// (false, the default). The integrator reuses the predictor's for the corrector. Not collective.
  void reuse_preconditioner(bool reuse) { policy_.force_reuse(reuse); }

  const SolverOptions& options() const { return options_; }
  KSP ksp() const { return ksp_; }  ///< the PETSc handle (null before set_structure)
  std::string pc_type() const;
  std::string pc_description() const;  ///< e.g. "bjacobi (sub icc)" once the solver was set up
  /// How often the preconditioner broke down and the solve was redone with a fallback (both
  /// stages; docs/solver.md, "Breakdown fallback").
  int preconditioner_fallbacks() const { return policy_.fallbacks(); }

 private:
  std::vector<PetscInt> checked_overlap(const std::vector<PetscInt>& overlap_blocks, bool& any_overlap) const;
  void rebuild_ksp();
  void configure_ksp();
  void configure_pc(PC pc);
  void norm_type_for_preonly();
  void set_overlap_subdomain(PC pc);
  std::vector<KSP> sub_ksps() const;  ///< the block solvers of bjacobi or asm (empty otherwise)
  void apply_default_sub_pc();
  bool switch_to_fallback_pc();
  void refresh_shifted_matrix();
  void require_assembled(const char* caller) const;
  [[noreturn]] void throw_not_converged(Vec rhs, Vec x, KSPConvergedReason reason, PetscInt its) const;
  std::vector<SolveStats> solve_block(const std::vector<const double*>& rhs_local, const std::vector<double*>& x_local,
                                      const std::vector<int>& slots);

  const BlockMatrix& matrix_;
  SolverOptions options_;
  PreconditionerPolicy policy_;
  SolutionHistory history_;
  KSP ksp_ = nullptr;
  Vec rhs_ = nullptr;               ///< work vector for the right-hand side
  Vec x_ = nullptr;                 ///< work vector for the solution
  Mat shifted_ = nullptr;           ///< R + 0.05 diag(R) while the policy is at PcStage::shifted
  std::vector<PetscInt> overlap_;   ///< sorted, unique off-rank blocks of this rank's ASM block
  bool any_overlap_ = false;        ///< some rank has overlap blocks: the block_icc PC is ASM
  bool sub_pc_configured_ = false;  ///< default ICC(0) sub-PC applied to the current KSP
  long seen_assemblies_ = 0;        ///< the matrix assembly the KSP's operator reflects
};

}  // namespace jamflow::hydro
