#pragma once
// Assembly of the global resistance matrix R_FU from the pair states (method 2.4): the
// one-body Stokes drag on the diagonal plus, for every lubricated or touching pair, its
// four 6x6 blocks. Every rank fills only the block rows of its owned particles (pairs
// split across ranks are evaluated on both), so no off-process values are ever stashed.
#include <vector>

#include "jamflow/hydro/resistance_system.hpp"
#include "jamflow/pairs/pair_state.hpp"

namespace jamflow::hydro {

/// Block sparsity pattern for the owned rows: the diagonal plus every pair marked
/// `in_matrix` (fixed between list rebuilds, so the PETSc structure is reused).
std::vector<std::vector<PetscInt>> block_structure(const ParticleStore& store,
                                                   const std::vector<neighbour::Pair>& list,
                                                   const std::vector<char>& in_matrix,
                                                   const std::vector<std::int64_t>& block_index);

/// Zero the values and add drag + pair blocks.
void assemble_resistance(ResistanceSystem& system, const ParticleStore& store,
                         const std::vector<pairs::PairState>& pairs, const std::vector<std::int64_t>& block_index,
                         double drag);

}  // namespace jamflow::hydro
