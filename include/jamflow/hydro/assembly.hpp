#pragma once
// Assembly of the global resistance matrix R_FU from the pair states (docs/method.md section 2.4): the
// one-body Stokes drag on the diagonal plus, for every lubricated or touching pair, its
// four 6x6 blocks. Every rank fills only the block rows of its owned particles (pairs
// split across ranks are evaluated on both), so no off-process values are ever stashed.
#include <vector>

#include "jamflow/hydro/resistance_system.hpp"
#include "jamflow/pairs/pair_state.hpp"

namespace jamflow::hydro {

/// Block sparsity pattern for the owned rows: the diagonal plus every pair marked
/// `in_matrix` (fixed between list rebuilds, so the PETSc structure is reused).
std::vector<std::vector<PetscInt>> block_structure(const ParticleStore& store, const std::vector<neighbour::Pair>& list,
                                                   const std::vector<char>& in_matrix,
                                                   const std::vector<std::int64_t>& block_index);

/// Repeated assembly for one structure: where every pair's blocks go is computed once
/// (`prepare`, after each rebuild); `assemble` then accumulates drag and pair blocks into a
/// flat buffer in structure order and hands it to PETSc one block row at a time.
class ResistanceAssembler {
 public:
  /// `list` is the pair list the pair states will be evaluated from (same order).
  void prepare(const BlockMatrix& matrix, const ParticleStore& store, const std::vector<neighbour::Pair>& list,
               const std::vector<char>& in_matrix, const std::vector<std::int64_t>& block_index);
  /// The blocks of every owned row from the pair states, locally (no communication).
  void fill(const ParticleStore& store, const std::vector<pairs::PairState>& pairs, double drag);
  /// Hand the filled values to the matrix (collective: ends the assembly; a MobilitySolver on
  /// it then needs matrix_assembled()).
  void submit(BlockMatrix& matrix) const;

 private:
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::vector<std::size_t> diag_;                                   ///< slot of (i, i) for owned i
  std::vector<std::size_t> slot_ii_, slot_ij_, slot_ji_, slot_jj_;  ///< per pair; kNone if not owned
  std::vector<double> values_;
};

/// One-off assembly (tests, benchmarks): prepare, fill and submit for the pairs given, after
/// system.set_structure().
void assemble_resistance(ResistanceSystem& system, const ParticleStore& store,
                         const std::vector<pairs::PairState>& pairs, const std::vector<std::int64_t>& block_index,
                         double drag);

}  // namespace jamflow::hydro
