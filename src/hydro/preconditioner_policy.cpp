// Preconditioner lag, reuse and breakdown fallbacks (docs/solver.md).
#include "jamflow/hydro/preconditioner_policy.hpp"

#include <algorithm>
#include <stdexcept>

namespace jamflow::hydro {

PreconditionerPolicy::PreconditionerPolicy(PreconditionerKind kind, int lag) : kind_(kind), lag_(lag), age_(lag) {
  if (lag < 1) throw std::invalid_argument("PreconditionerPolicy: lag must be >= 1, got " + std::to_string(lag));
}

PcType PreconditionerPolicy::initial_type(bool any_overlap) const {
  if (kind_ == PreconditionerKind::point_block_jacobi) return PcType::point_block_jacobi;
  return any_overlap ? PcType::additive_schwarz : PcType::block_jacobi;
}

bool PreconditionerPolicy::restart() {
  // A new structure starts a fresh setup, so that a run restarted here sets up where the
  // uninterrupted run does; and after a breakdown the configured preconditioner is tried
  // again: a breakdown near jamming belongs to that configuration, not to the run.
  age_ = lag_;
  const bool was_falling_back = stage_ != PcStage::configured;
  stage_ = PcStage::configured;
  return was_falling_back;
}

PreconditionerPolicy::AssemblyDecision PreconditionerPolicy::on_assembly() {
  // A lagged setup is still an SPD preconditioner, so CG still reaches the tolerance; only
  // the iteration count grows (docs/solver.md, "Preconditioner lag").
  const bool lagged = age_ + 1 < lag_;
  if (!forced_reuse_) age_ = lagged ? age_ + 1 : 0;
  AssemblyDecision d;
  d.reuse = (forced_reuse_ || lagged) && stage_ != PcStage::point_block_jacobi;
  d.refresh_shift = stage_ == PcStage::shifted && !d.reuse;
  return d;
}

bool PreconditionerPolicy::on_breakdown(bool factored, Fallback& next) {
  // An incomplete factorisation can break down on an SPD matrix (an indefinite 6x6 pivot
  // block). Stage 1 factors R + 0.05 diag(R) instead (Manteuffel's remedy), stage 2 is
  // point-block Jacobi, SPD by construction. Both last until restart().
  if (stage_ == PcStage::point_block_jacobi) return false;
  stage_ = static_cast<PcStage>(static_cast<int>(stage_) + 1);
  ++fallbacks_;
  if (stage_ == PcStage::shifted && !factored) stage_ = PcStage::point_block_jacobi;  // nothing to shift
  next.stage = stage_;
  next.warn = fallbacks_ <= 2;  // near jamming it can recur at every rebuild: say it once per stage
  return true;
}

std::vector<PetscInt> normalised_overlap(std::vector<PetscInt> blocks) {
  std::sort(blocks.begin(), blocks.end());
  blocks.erase(std::unique(blocks.begin(), blocks.end()), blocks.end());
  return blocks;
}

std::vector<PetscInt> schwarz_block(const std::vector<PetscInt>& overlap, PetscInt first, PetscInt n_local) {
  std::vector<PetscInt> blocks(overlap);
  for (PetscInt r = 0; r < n_local; ++r) blocks.push_back(first + r);
  std::sort(blocks.begin(), blocks.end());
  return blocks;
}

}  // namespace jamflow::hydro
