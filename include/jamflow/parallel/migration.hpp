#pragma once
// Ownership by position: owned particles move to the rank owning their column.
#include <vector>

#include "jamflow/parallel/decomposition.hpp"
#include "jamflow/particles/particle_store.hpp"

namespace jamflow::parallel {

/// What migration moved, so that per-particle attachments (contact history) can follow.
struct MigrationReport {
  std::vector<std::vector<GlobalId>> sent_to;  ///< sent_to[r]: gids this rank sent to rank r
  std::size_t received = 0;
};

/// Collective. Drops ghosts, sends every owned particle whose column belongs to another
/// rank to that rank, and leaves the owned particles sorted by global id (so the local
/// order, and everything assembled from it, does not depend on the history of moves).
MigrationReport migrate(const ColumnDecomposition& decomposition, ParticleStore& store);

/// Total number of owned particles over all ranks (collective).
long long global_count(MPI_Comm comm, const ParticleStore& store);

}  // namespace jamflow::parallel
