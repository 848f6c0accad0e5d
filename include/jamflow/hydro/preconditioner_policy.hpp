#pragma once
// When the mobility solve sets up its preconditioner again, and which one it uses
// (docs/solver.md, "Preconditioner lag", "Breakdown fallback", "Overlap"): pure decisions,
// no PETSc object. MobilitySolver applies them to its KSP.
#include <vector>

#include <petscsys.h>

#include "jamflow/hydro/solver_options.hpp"

namespace jamflow::hydro {

/// The PC type set before the options database is read.
enum class PcType { point_block_jacobi, block_jacobi, additive_schwarz };

/// Which preconditioner serves the solves: the configured one, the factorisation of the
/// shifted copy R + 0.05 diag(R), or point-block Jacobi (always SPD).
enum class PcStage { configured = 0, shifted = 1, point_block_jacobi = 2 };

class PreconditionerPolicy {
 public:
  /// Throws std::invalid_argument for lag < 1.
  PreconditionerPolicy(PreconditionerKind kind, int lag);

  /// The PC type for a KSP: point-block Jacobi, or block Jacobi / additive Schwarz when some
  /// rank has overlap blocks.
  PcType initial_type(bool any_overlap) const;

  /// A new structure (neighbour-list rebuild, restart, checkpoint): the next assembly sets
  /// the preconditioner up, and a fallback ends. Returns whether one was active (the
  /// configured preconditioner is then to be restored).
  bool restart();

  /// Keep the current preconditioner through the next assemblies (the corrector), or follow
  /// the lag (false, the default).
  void force_reuse(bool reuse) { forced_reuse_ = reuse; }

  struct AssemblyDecision {
    bool reuse = false;          ///< keep the current setup (KSPSetReusePreconditioner)
    bool refresh_shift = false;  ///< recompute R + 0.05 diag(R) before the new setup
  };
  /// Called once per assembly: whether it keeps the preconditioner.
  AssemblyDecision on_assembly();

  struct Fallback {
    PcStage stage = PcStage::configured;
    bool warn = false;  ///< say so (the first two fallbacks of a run only)
  };
  /// The preconditioner broke down; `factored` says whether it was an incomplete
  /// factorisation (else the shifted stage is skipped). Returns false when no fallback is
  /// left (point-block Jacobi broke down: the solve fails).
  bool on_breakdown(bool factored, Fallback& next);

  PcStage stage() const { return stage_; }
  int fallbacks() const { return fallbacks_; }  ///< both stages, over the whole run
  int lag() const { return lag_; }

 private:
  PreconditionerKind kind_;
  int lag_;
  int age_;  ///< counted assemblies served by the current setup
  bool forced_reuse_ = false;
  PcStage stage_ = PcStage::configured;
  int fallbacks_ = 0;
};

/// Sorted, unique copy of a rank's overlap blocks.
std::vector<PetscInt> normalised_overlap(std::vector<PetscInt> blocks);

/// The global blocks of this rank's additive-Schwarz block: its own rows [first, first + n)
/// and its overlap blocks, sorted.
std::vector<PetscInt> schwarz_block(const std::vector<PetscInt>& overlap, PetscInt first, PetscInt n_local);

}  // namespace jamflow::hydro
