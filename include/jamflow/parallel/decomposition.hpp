#pragma once
// Spatial domain decomposition into columns that span the whole flow direction x.
//
// Why columns: the Lees-Edwards image shift acts along x only. A rank that owns whole
// x-columns therefore sees the same neighbour ranks at every strain: the y-z plane is a
// fixed periodic torus of columns, and the shift never enters the rank topology
// (docs/architecture.md, "Decomposition"). METIS partitions the graph of columns
// (vertex weight = particles in the column, edges = periodic y-z adjacency) into one part
// per rank, so any rank count gets balanced, compact subdomains.
#include <mpi.h>

#include <vector>

#include "jamflow/geometry/lees_edwards.hpp"

namespace jamflow::parallel {

/// Regular ny x nz grid of x-spanning columns over the y-z plane of the box.
struct ColumnGrid {
  int ny = 1, nz = 1;
  double wy = 0.0, wz = 0.0;  ///< column widths

  /// Grid whose columns are as close as possible to `target_width` wide (at least one).
  static ColumnGrid for_box(const Box& box, double target_width);
  int count() const { return ny * nz; }
  int index(int iy, int iz) const;  ///< periodic in both indices
  int column_of(const Vec3& x) const;
};

/// Ownership of columns by ranks. Every rank holds the same (replicated, small) table.
class ColumnDecomposition {
 public:
  /// All columns on rank 0 until `partition` is called. Collective.
  ColumnDecomposition(MPI_Comm comm, const Box& box, double target_column_width);

  /// Repartition with METIS from the global per-column particle counts (collective:
  /// `local_counts` are this rank's counts per column, summed over ranks). Deterministic:
  /// METIS runs on rank 0 with a fixed seed and the result is broadcast. `shares`: the
  /// fraction of the particles each rank should own (empty: equal; every rank passes the same).
  void partition(const std::vector<int>& local_counts, const std::vector<double>& shares = {});

  /// Partition from a whole configuration that every rank holds (counted once, on rank 0).
  /// Collective.
  void partition_configuration(const std::vector<Vec3>& positions);

  /// Set the owner of every column directly (tests, and the partition predictor).
  /// Every rank must pass the same table; values in [0, size).
  void assign_owners(std::vector<int> owners);

  /// Per-column counts of the given owned positions (the input of `partition`).
  std::vector<int> count_per_column(const std::vector<Vec3>& positions, std::size_t n) const;

  int owner_of_column(int column) const { return owner_[column]; }
  int owner_of(const Vec3& x) const { return owner_[grid_.column_of(x)]; }

  /// Ranks (sorted, unique, possibly including this rank) owning a column that
  /// overlaps the square [y-h, y+h] x [z-h, z+h] of the periodic y-z plane: the ranks
  /// that need a particle at x as a ghost for pair range h. Works for any column width,
  /// including columns thinner than h (the ghost goes directly to every such rank).
  void ranks_near(const Vec3& x, double h, std::vector<int>& out) const;

  const ColumnGrid& grid() const { return grid_; }
  const std::vector<int>& owners() const { return owner_; }
  MPI_Comm comm() const { return comm_; }
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  ColumnGrid grid_;
  std::vector<int> owner_;
};

/// The owners (sorted, unique) of the columns of `grid` that overlap the square
/// [y-h, y+h] x [z-h, z+h] of the periodic y-z plane, from an owner table: the rule by which
/// ghosts are sent (ColumnDecomposition::ranks_near) and by which the partition predictor
/// counts them. Spans are clamped to one period of the torus.
void owners_near(const ColumnGrid& grid, const std::vector<int>& owners, const Vec3& x, double h,
                 std::vector<int>& out);

/// Load imbalance max/mean of a per-rank quantity (collective). 1 is perfect balance.
double load_imbalance(MPI_Comm comm, double local_load);

/// Pure, serial partitioner (used by `partition` on rank 0 and by the scaling predictor):
/// parts per column for `nparts` parts from per-column weights, METIS k-way on the
/// periodic column graph; falls back to contiguous stripes when METIS leaves a part empty
/// or there are fewer columns than parts... in which case some parts stay empty. `shares`:
/// target fraction of the weight per part (METIS tpwgts; normalised; empty = equal parts).
std::vector<int> partition_columns(const ColumnGrid& grid, const std::vector<int>& weights, int nparts,
                                   const std::vector<double>& shares = {});

}  // namespace jamflow::parallel
