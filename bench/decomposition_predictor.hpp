#pragma once
// Decomposition-quality predictor: evaluates the column decomposition that the real runs
// would use (parallel::partition_columns on the same ColumnGrid) for any part count P
// without MPI ranks and without the physics. Per part it counts owned particles, ghosts
// (by the same square-in-y-z rule as ColumnDecomposition::ranks_near), communication
// partners (as HaloPlan::build: ranks sent to or received from) and columns.
#include <cstddef>
#include <vector>

#include "jamflow/geometry/vec3.hpp"
#include "jamflow/parallel/decomposition.hpp"

namespace jamflow::bench {

struct PartStats {
  std::size_t owned = 0;     ///< particles in the part's columns
  std::size_t ghosts = 0;    ///< particles of other parts the part receives
  std::size_t sent = 0;      ///< copies of its own particles the part sends
  std::size_t partners = 0;  ///< parts it sends to or receives from (HaloPlan::partners)
  std::size_t columns = 0;   ///< columns owned
};

/// Per-part statistics of an owner table (values in [0, nparts)) for the given positions
/// and halo width h. Throws std::invalid_argument for a table of the wrong size or with
/// owners outside [0, nparts).
std::vector<PartStats> part_statistics(const parallel::ColumnGrid& grid, const std::vector<int>& owners, int nparts,
                                       const std::vector<Vec3>& positions, double h);

/// Aggregate quality of one decomposition.
struct DecompositionQuality {
  int parts = 1;
  int columns = 1;
  int empty_parts = 0;  ///< parts owning no particle
  double owned_mean = 0.0;
  std::size_t owned_max = 0;
  double imbalance = 1.0;  ///< max/mean owned
  double ghosts_mean = 0.0;
  std::size_t ghosts_max = 0;
  double ghost_ratio = 0.0;      ///< total ghosts / total owned
  double ghost_ratio_max = 0.0;  ///< max over non-empty parts of ghosts/owned
  double work_imbalance = 1.0;   ///< max/mean of (owned + ghosts): the pair-list load
  double partners_mean = 0.0;
  std::size_t partners_max = 0;
  std::size_t columns_min = 0, columns_max = 0;
  int parts_seeing_all = 0;  ///< parts whose ghosts are every other particle
};
DecompositionQuality summarize(const std::vector<PartStats>& parts, std::size_t n_particles, int columns);

/// Halo/owned volume ratio of the ideal cubic 3-D decomposition of a cube of edge L into P
/// cubes of edge l = L / P^(1/3): ((l + 2h)^3 - l^3) / l^3. Saturates at (L^3 - l^3)/l^3 = P - 1
/// once l + 2h exceeds L (a halo cannot hold more than every other particle).
double cubic_halo_ratio(double box_length, int parts, double h);

/// Same for ideal square columns of side s = L / sqrt(P) spanning x: ((s + 2h)^2 - s^2) / s^2,
/// saturating at P - 1: the best the column design can do without the column quantisation.
double square_column_halo_ratio(double box_length, int parts, double h);

}  // namespace jamflow::bench
