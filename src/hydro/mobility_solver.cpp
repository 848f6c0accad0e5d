// The KSP of the mobility solve: configuration, solves, warm starts (docs/solver.md).
#include "jamflow/hydro/mobility_solver.hpp"

#include <algorithm>
#include <cstring>

#include "petsc_check.hpp"
#include "vec_copy.hpp"

namespace jamflow::hydro {
namespace {

bool any_rank(MPI_Comm comm, bool here) {
  int local = here ? 1 : 0, global = 0;
  MPI_Allreduce(&local, &global, 1, MPI_INT, MPI_MAX, comm);
  return global != 0;
}

const char* options_prefix_or_null(const BlockMatrix& m) {
  return m.options_prefix().empty() ? nullptr : m.options_prefix().c_str();
}

}  // namespace

MobilitySolver::MobilitySolver(const BlockMatrix& matrix, const SolverOptions& options)
    : matrix_(matrix), options_((options.validate(), options)), policy_(options.preconditioner, options.pc_lag),
      history_(options.guess_depth) {}

MobilitySolver::~MobilitySolver() {
  // Destructors must not throw: ignore PETSc error codes here.
  history_.clear_noexcept();
  VecDestroy(&rhs_);
  VecDestroy(&x_);
  KSPDestroy(&ksp_);
  MatDestroy(&shifted_);
}

std::vector<PetscInt> MobilitySolver::checked_overlap(const std::vector<PetscInt>& overlap_blocks,
                                                      bool& any_overlap) const {
  std::vector<PetscInt> overlap = normalised_overlap(overlap_blocks);
  const PetscInt n_global = matrix_.global_size() / kBlockSize, first = matrix_.first_block();
  const PetscInt last = first + matrix_.local_blocks();
  int flags[2] = {0, overlap.empty() ? 0 : 1};  // {a bad block, any block}, max over ranks
  for (PetscInt b : overlap)
    if (b < 0 || b >= n_global || (b >= first && b < last)) flags[0] = 1;
  MPI_Allreduce(MPI_IN_PLACE, flags, 2, MPI_INT, MPI_MAX, matrix_.comm());
  if (flags[0] != 0) {
    throw std::invalid_argument("MobilitySolver::set_structure: overlap blocks must lie in [0, " +
                                std::to_string(n_global) + ") and be owned by other ranks");
  }
  any_overlap = flags[1] != 0;
  return overlap;
}

void MobilitySolver::set_structure(const StructureChange& change, const std::vector<PetscInt>& overlap_blocks) {
  matrix_.require_structure("MobilitySolver::set_structure");
  bool any_overlap = false;
  std::vector<PetscInt> overlap = checked_overlap(overlap_blocks, any_overlap);
  const bool overlap_changed = any_rank(matrix_.comm(), overlap != overlap_);
  const bool retry_configured_pc = policy_.restart();
  JF_PETSC(MatDestroy(&shifted_));
  if (ksp_ != nullptr && !change.rebuilt && !overlap_changed) {
    if (retry_configured_pc) configure_ksp();
    return;
  }
  // Collective: every rank drops its warm starts together. A rank that kept its history while
  // another dropped it would skip (or alone enter) the guess's reduction, and it would keep
  // PETSc's inner communicator alive while the others free it, so that the next MatCreate
  // duplicates the communicator on some ranks only (a deadlock seen with 3 ranks when a
  // repartition left one rank's size unchanged).
  if (change.sizes_changed) clear_warm_starts();
  overlap_ = std::move(overlap);
  any_overlap_ = any_overlap;
  rebuild_ksp();
}

void MobilitySolver::rebuild_ksp() {
  // A fresh KSP: PCs cannot change the local size of their operator after use.
  VecDestroy(&rhs_);
  VecDestroy(&x_);
  JF_PETSC(KSPDestroy(&ksp_));
  JF_PETSC(KSPCreate(matrix_.comm(), &ksp_));
  configure_ksp();
  JF_PETSC(MatCreateVecs(matrix_.handle(), &x_, &rhs_));
  seen_assemblies_ = matrix_.assemblies();
}

void MobilitySolver::configure_ksp() {
  // The options (docs/solver.md, "Defaults"): CG stopping on the unpreconditioned residual,
  // so that every PC stops at the same true residual; then the options database on top.
  const std::string& prefix = matrix_.options_prefix();
  if (!prefix.empty()) JF_PETSC(KSPSetOptionsPrefix(ksp_, prefix.c_str()));
  JF_PETSC(KSPSetType(ksp_, KSPCG));
  JF_PETSC(KSPSetNormType(ksp_, KSP_NORM_UNPRECONDITIONED));
  JF_PETSC(KSPSetTolerances(ksp_, options_.rtol, PETSC_DEFAULT, PETSC_DEFAULT, options_.max_iterations));
  PC pc = nullptr;
  JF_PETSC(KSPGetPC(ksp_, &pc));
  configure_pc(pc);
  JF_PETSC(KSPSetFromOptions(ksp_));
  norm_type_for_preonly();
  JF_PETSC(KSPSetOperators(ksp_, matrix_.handle(), matrix_.handle()));
  set_overlap_subdomain(pc);
  sub_pc_configured_ = false;
}

void MobilitySolver::configure_pc(PC pc) {
  PCType current = nullptr;
  JF_PETSC(PCGetType(pc, &current));
  switch (policy_.initial_type(any_overlap_)) {
    case PcType::point_block_jacobi: JF_PETSC(PCSetType(pc, PCPBJACOBI)); break;
    case PcType::block_jacobi: JF_PETSC(PCSetType(pc, PCBJACOBI)); break;
    case PcType::additive_schwarz:
      // Basic (symmetric) additive Schwarz on the caller's overlapping blocks; PETSc's own
      // overlap (-pc_asm_overlap) extends them by matrix-graph layers if asked for. An ASM PC
      // that exists already (a retry after a fallback) keeps its settings: PCASM refuses
      // them after setup.
      if (current == nullptr || std::strcmp(current, PCASM) != 0) {
        JF_PETSC(PCSetType(pc, PCASM));
        JF_PETSC(PCASMSetType(pc, PC_ASM_BASIC));
        JF_PETSC(PCASMSetOverlap(pc, 0));
      }
      break;
  }
}

void MobilitySolver::norm_type_for_preonly() {
  // preonly (e.g. with a direct PC) supports no residual norm; keep the user's choice if given.
  KSPType type = nullptr;
  JF_PETSC(KSPGetType(ksp_, &type));
  PetscBool norm_given = PETSC_FALSE;
  JF_PETSC(PetscOptionsHasName(nullptr, options_prefix_or_null(matrix_), "-ksp_norm_type", &norm_given));
  if (std::strcmp(type, KSPPREONLY) == 0 && !norm_given) JF_PETSC(KSPSetNormType(ksp_, KSP_NORM_NONE));
}

void MobilitySolver::set_overlap_subdomain(PC pc) {
  PCType type = nullptr;
  JF_PETSC(PCGetType(pc, &type));
  if (!any_overlap_ || type == nullptr || std::strcmp(type, PCASM) != 0) return;
  // A PC that already has its subdomains (retrying the configured PC after a fallback) keeps
  // them: PCASM takes them only before setup.
  PetscInt n_set = 0;
  JF_PETSC(PCASMGetLocalSubdomains(pc, &n_set, nullptr, nullptr));
  if (n_set > 0) return;
  const std::vector<PetscInt> blocks = schwarz_block(overlap_, matrix_.first_block(), matrix_.local_blocks());
  IS is = nullptr;
  JF_PETSC(ISCreateBlock(PETSC_COMM_SELF, kBlockSize, static_cast<PetscInt>(blocks.size()), blocks.data(),
                         PETSC_COPY_VALUES, &is));
  JF_PETSC(PCASMSetLocalSubdomains(pc, 1, &is, nullptr));
  JF_PETSC(ISDestroy(&is));
}

std::vector<KSP> MobilitySolver::sub_ksps() const {
  PC pc = nullptr;
  PCType type = nullptr;
  JF_PETSC(KSPGetPC(ksp_, &pc));
  JF_PETSC(PCGetType(pc, &type));
  PetscInt n_sub = 0;
  KSP* sub = nullptr;
  if (type != nullptr && std::strcmp(type, PCBJACOBI) == 0)
    JF_PETSC(PCBJacobiGetSubKSP(pc, &n_sub, nullptr, &sub));
  else if (type != nullptr && std::strcmp(type, PCASM) == 0)
    JF_PETSC(PCASMGetSubKSP(pc, &n_sub, nullptr, &sub));
  return std::vector<KSP>(sub, sub + n_sub);
}

void MobilitySolver::apply_default_sub_pc() {
  // bjacobi's own default sub-PC is ILU; we want ICC(0) on the symmetric diagonal blocks
  // (docs/solver.md: 15 iterations, insensitive to x1000 pairs), unless the user chose one.
  if (sub_pc_configured_) return;
  JF_PETSC(KSPSetUp(ksp_));
  PetscBool sub_given = PETSC_FALSE;
  JF_PETSC(PetscOptionsHasName(nullptr, options_prefix_or_null(matrix_), "-sub_pc_type", &sub_given));
  if (!sub_given) {
    for (KSP sub : sub_ksps()) {  // bjacobi's or asm's blocks
      PC sub_pc = nullptr;
      JF_PETSC(KSPGetPC(sub, &sub_pc));
      JF_PETSC(PCSetType(sub_pc, PCICC));
      // Incomplete Cholesky of a block (non-M-)matrix can meet a non-positive pivot; the
      // positive-definite shift keeps the preconditioner SPD (seen with ICC(1) on sheared
      // N = 500 configurations: KSP_DIVERGED_INDEFINITE_PC).
      JF_PETSC(PCFactorSetShiftType(sub_pc, MAT_SHIFT_POSITIVE_DEFINITE));
    }
  }
  sub_pc_configured_ = true;
}

void MobilitySolver::matrix_assembled() {
  matrix_.require_structure("MobilitySolver::matrix_assembled");
  // The operator changed, so the next solve sets the preconditioner up again (same nonzero
  // pattern: numeric setup only) unless the policy keeps it.
  const bool shifted = policy_.stage() == PcStage::shifted;
  JF_PETSC(KSPSetOperators(ksp_, matrix_.handle(), shifted ? shifted_ : matrix_.handle()));
  const PreconditionerPolicy::AssemblyDecision d = policy_.on_assembly();
  JF_PETSC(KSPSetReusePreconditioner(ksp_, d.reuse ? PETSC_TRUE : PETSC_FALSE));
  if (d.refresh_shift) refresh_shifted_matrix();  // the next setup factors it
  history_.matrix_changed();
  seen_assemblies_ = matrix_.assemblies();
}

bool MobilitySolver::switch_to_fallback_pc() {
  // docs/solver.md, "Breakdown fallback": the stages and why; PreconditionerPolicy decides.
  PC pc = nullptr;
  PCType type = nullptr;
  JF_PETSC(KSPGetPC(ksp_, &pc));
  JF_PETSC(PCGetType(pc, &type));
  const bool factored = !sub_ksps().empty() || (type != nullptr && std::strstr(type, PCICC) != nullptr);
  PreconditionerPolicy::Fallback next;
  if (!policy_.on_breakdown(factored, next)) return false;
  JF_PETSC(KSPSetReusePreconditioner(ksp_, PETSC_FALSE));
  if (next.stage == PcStage::shifted) {
    refresh_shifted_matrix();
    JF_PETSC(KSPSetOperators(ksp_, matrix_.handle(), shifted_));
  } else {
    JF_PETSC(PCSetType(pc, PCPBJACOBI));
    JF_PETSC(KSPSetOperators(ksp_, matrix_.handle(), matrix_.handle()));
  }
  int rank = 0;
  MPI_Comm_rank(matrix_.comm(), &rank);
  if (rank == 0 && next.warn)
    std::fprintf(
        stderr, "%s",
        next.stage == PcStage::shifted
            ? "jamflow: warning: the incomplete factorisation broke down (indefinite); factoring R + 0.05 diag(R) "
              "instead until the next neighbour-list rebuild\n"
            : "jamflow: warning: the preconditioner broke down (indefinite); continuing with point-block Jacobi "
              "(-pc_type pbjacobi) until the next neighbour-list rebuild\n");
  return true;
}

void MobilitySolver::refresh_shifted_matrix() {
  // alpha of R + alpha diag(R) (T. A. Manteuffel, Math. Comp. 34, 473 (1980)); 0.05 is enough
  // for the breakdown at bench/testdata/states/N500_s1 (docs/solver.md, "Breakdown fallback").
  constexpr double kShift = 0.05;
  Mat r = matrix_.handle();
  if (shifted_ == nullptr) {
    JF_PETSC(MatDuplicate(r, MAT_COPY_VALUES, &shifted_));
    JF_PETSC(MatSetOption(shifted_, MAT_SYMMETRIC, PETSC_TRUE));
  } else {
    JF_PETSC(MatCopy(r, shifted_, SAME_NONZERO_PATTERN));
  }
  Vec d = nullptr;
  JF_PETSC(MatCreateVecs(r, &d, nullptr));
  JF_PETSC(MatGetDiagonal(r, d));
  JF_PETSC(VecScale(d, kShift));
  JF_PETSC(MatDiagonalSet(shifted_, d, ADD_VALUES));
  JF_PETSC(VecDestroy(&d));
}

void MobilitySolver::clear_warm_starts() { history_.clear(); }

void MobilitySolver::require_assembled(const char* caller) const {
  matrix_.require_structure(caller);
  if (!matrix_.assembled()) throw std::logic_error(std::string(caller) + ": matrix not assembled");
  if (seen_assemblies_ != matrix_.assemblies())
    throw std::logic_error(std::string(caller) + ": call matrix_assembled() after assembling the matrix");
}

SolveStats MobilitySolver::solve(const double* rhs_local, double* x_local, int slot) {
  require_assembled("MobilitySolver::solve");
  detail::copy_into_vec(rhs_local, rhs_);
  PetscReal rhs_norm = 0.0;
  JF_PETSC(VecNorm(rhs_, NORM_2, &rhs_norm));
  if (rhs_norm == 0.0) {  // R is SPD: the answer is exactly zero; CG's relative test would not stop
    std::fill(x_local, x_local + matrix_.local_size(), 0.0);
    SolveStats stats;
    stats.reason = KSP_CONVERGED_ATOL;
    return stats;
  }
  apply_default_sub_pc();
  const double t0 = MPI_Wtime();
  const bool has_guess = history_.form_guess(matrix_.handle(), slot, rhs_, x_);
  JF_PETSC(KSPSetInitialGuessNonzero(ksp_, has_guess ? PETSC_TRUE : PETSC_FALSE));
  JF_PETSC(KSPSolve(ksp_, rhs_, x_));
  KSPConvergedReason reason = KSP_CONVERGED_ITERATING;
  JF_PETSC(KSPGetConvergedReason(ksp_, &reason));
  while ((reason == KSP_DIVERGED_INDEFINITE_PC || reason == KSP_DIVERGED_PC_FAILED) && switch_to_fallback_pc()) {
    history_.form_guess(matrix_.handle(), slot, rhs_, x_);  // the same guess again
    JF_PETSC(KSPSolve(ksp_, rhs_, x_));                     // the same solve, converged or reported below
    JF_PETSC(KSPGetConvergedReason(ksp_, &reason));
  }
  const SolveStats stats = solve_stats(ksp_, MPI_Wtime() - t0);
  if (stats.reason <= 0) throw_not_converged(rhs_, x_, stats.reason, stats.iterations);
  history_.record(slot, x_);
  detail::copy_from_vec(x_, x_local);
  return stats;
}

void MobilitySolver::throw_not_converged(Vec rhs, Vec x, KSPConvergedReason reason, PetscInt its) const {
  throw SolverError(convergence_failure(matrix_.handle(), ksp_, rhs, x, reason, its, pc_description()));
}

std::vector<SolveStats> MobilitySolver::solve_many(const std::vector<const double*>& rhs_local,
                                                   const std::vector<double*>& x_local, const std::vector<int>& slots,
                                                   MultiRhsMethod method) {
  if (rhs_local.size() != x_local.size() || rhs_local.size() != slots.size()) {
    throw std::invalid_argument("MobilitySolver::solve_many: rhs, x and slots must have the same length");
  }
  if (method == MultiRhsMethod::kKspMatSolve && !rhs_local.empty()) return solve_block(rhs_local, x_local, slots);
  std::vector<SolveStats> stats;
  for (std::size_t k = 0; k < rhs_local.size(); ++k) stats.push_back(solve(rhs_local[k], x_local[k], slots[k]));
  return stats;
}

std::vector<SolveStats> MobilitySolver::solve_block(const std::vector<const double*>& rhs_local,
                                                    const std::vector<double*>& x_local,
                                                    const std::vector<int>& slots) {
  require_assembled("MobilitySolver::solve_many");
  const PetscInt n_rhs = static_cast<PetscInt>(rhs_local.size());
  const PetscInt m = matrix_.local_size(), n = matrix_.global_size();
  Mat B = nullptr, X = nullptr;
  JF_PETSC(MatCreateDense(matrix_.comm(), m, PETSC_DECIDE, n, n_rhs, nullptr, &B));
  JF_PETSC(MatCreateDense(matrix_.comm(), m, PETSC_DECIDE, n, n_rhs, nullptr, &X));
  bool any_guess = false;
  for (PetscInt k = 0; k < n_rhs; ++k) {
    Vec col = nullptr;
    JF_PETSC(MatDenseGetColumnVecWrite(B, k, &col));
    detail::copy_into_vec(rhs_local[k], col);
    JF_PETSC(MatDenseRestoreColumnVecWrite(B, k, &col));
    detail::copy_into_vec(rhs_local[k], rhs_);
    JF_PETSC(MatDenseGetColumnVecWrite(X, k, &col));
    any_guess = history_.form_guess(matrix_.handle(), slots[k], rhs_, col) || any_guess;
    JF_PETSC(MatDenseRestoreColumnVecWrite(X, k, &col));
  }
  apply_default_sub_pc();
  JF_PETSC(KSPSetInitialGuessNonzero(ksp_, any_guess ? PETSC_TRUE : PETSC_FALSE));
  const double t0 = MPI_Wtime();
  JF_PETSC(KSPMatSolve(ksp_, B, X));
  const double seconds = MPI_Wtime() - t0;
  // KSP reports on the last column only; check every column's true residual against rtol.
  PetscReal rtol = 0, abstol = 0, dtol = 0;
  PetscInt max_it = 0;
  JF_PETSC(KSPGetTolerances(ksp_, &rtol, &abstol, &dtol, &max_it));
  const SolveStats last = solve_stats(ksp_, seconds / static_cast<double>(n_rhs));
  std::vector<SolveStats> stats;
  for (PetscInt k = 0; k < n_rhs; ++k) {
    Vec bcol = nullptr, xcol = nullptr, r = nullptr;
    JF_PETSC(MatDenseGetColumnVecRead(B, k, &bcol));
    JF_PETSC(MatDenseGetColumnVecRead(X, k, &xcol));
    JF_PETSC(VecDuplicate(bcol, &r));
    JF_PETSC(MatMult(matrix_.handle(), xcol, r));
    JF_PETSC(VecAYPX(r, -1.0, bcol));
    SolveStats s = last;
    PetscReal bnorm = 0;
    JF_PETSC(VecNorm(r, NORM_2, &s.residual_norm));
    JF_PETSC(VecNorm(bcol, NORM_2, &bnorm));
    // 10x slack: CG's recursive residual and the true residual differ by rounding.
    const bool converged = last.reason > 0 && s.residual_norm <= std::max(10.0 * rtol * bnorm, abstol);
    if (!converged) {
      const KSPConvergedReason reason = last.reason > 0 ? KSP_DIVERGED_ITS : last.reason;
      const std::string message = convergence_failure(matrix_.handle(), ksp_, bcol, xcol, reason, last.iterations,
                                                      pc_description());
      MatDenseRestoreColumnVecRead(B, k, &bcol);
      MatDenseRestoreColumnVecRead(X, k, &xcol);
      VecDestroy(&r);
      MatDestroy(&B);
      MatDestroy(&X);
      clear_warm_starts();
      throw SolverError(message);
    }
    history_.record(slots[k], xcol);
    detail::copy_from_vec(xcol, x_local[k]);
    JF_PETSC(VecDestroy(&r));
    JF_PETSC(MatDenseRestoreColumnVecRead(B, k, &bcol));
    JF_PETSC(MatDenseRestoreColumnVecRead(X, k, &xcol));
    stats.push_back(s);
  }
  JF_PETSC(MatDestroy(&B));
  JF_PETSC(MatDestroy(&X));
  return stats;
}

std::string MobilitySolver::pc_type() const {
  if (ksp_ == nullptr) return "none";
  PC pc = nullptr;
  PCType type = nullptr;
  JF_PETSC(KSPGetPC(ksp_, &pc));
  JF_PETSC(PCGetType(pc, &type));
  return type ? type : "unknown";
}

std::string MobilitySolver::pc_description() const {
  std::string description = pc_type();
  const auto sub = sub_pc_configured_ ? sub_ksps() : std::vector<KSP>{};
  if (!sub.empty()) {
    PC sub_pc = nullptr;
    PCType sub_type = nullptr;
    JF_PETSC(KSPGetPC(sub[0], &sub_pc));
    JF_PETSC(PCGetType(sub_pc, &sub_type));
    description += std::string(" (sub ") + (sub_type ? sub_type : "unknown") + ")";
  }
  if (description.rfind(PCASM, 0) == 0 && any_overlap_)
    description += ", overlap blocks " + std::to_string(overlap_.size());
  return description;
}

}  // namespace jamflow::hydro
