#pragma once
// The distributed particle domain: ownership (column decomposition), ghosts (halo plan),
// the pair list, and the global block numbering of the resistance matrix. `rebuild` is the
// one place where all of them change together: migrate -> (repartition) -> halo -> pairs.
#include <mpi.h>

#include <cstdint>
#include <vector>

#include "jamflow/neighbour/pair_list.hpp"
#include "jamflow/pairs/contact_book.hpp"
#include "jamflow/parallel/decomposition.hpp"
#include "jamflow/parallel/halo.hpp"

namespace jamflow::dynamics {
using pairs::ContactBook;

/// When a rebuild may repartition: on imbalance (normal), always, or never (restart,
/// where the checkpointed owner table must be kept for a bitwise-identical continuation).
enum class Repartition { on_imbalance, always, never };

struct RebuildReport {
  bool repartitioned = false;
  double imbalance = 1.0;  ///< max over ranks of owned / target particles after the rebuild
  std::size_t ghosts = 0;  ///< ghosts on this rank
  std::size_t pairs = 0;   ///< pairs in this rank's list
  double seconds_neighbour = 0.0, seconds_halo = 0.0;
};

class Domain {
 public:
  Domain(MPI_Comm comm, const Box& box, double max_pair_range, double skin, double repartition_threshold);

  /// Collective: take this rank's share of a global configuration (every rank passes the
  /// same one) after partitioning the columns by its particle counts, or with the given
  /// owner table (restart on the same rank count).
  void distribute(const Configuration& config, ParticleStore& store, const std::vector<int>& owners = {});

  /// Collective: migrate owned particles (and their contact histories), repartition when
  /// the imbalance exceeds the threshold (or `force_repartition`), rebuild ghosts, pair
  /// list and block numbering, and reset the displacement tracker.
  RebuildReport rebuild(const LeesEdwards& le, ParticleStore& store, ContactBook& contacts,
                        const neighbour::PairRange& range, Repartition policy = Repartition::on_imbalance);

  /// Fractions of the particles each rank should own at the next repartition (every rank
  /// passes the same; empty = equal). Also the reference of the imbalance test.
  void set_shares(std::vector<double> shares) { shares_ = std::move(shares); }

  /// Forward owned state (positions, velocities) to the ghosts.
  void forward_state(ParticleStore& store) const { halo_.forward_state(store); }
  template <class T>
  void forward(std::vector<T>& v) const {
    halo_.forward(v);
  }

  /// Whether the pair list may have become incomplete (collective).
  bool needs_rebuild() const;

  MPI_Comm comm() const { return comm_; }
  const std::vector<neighbour::Pair>& pairs() const { return list_.pairs(); }
  /// Global block (particle) index in the resistance matrix of every local particle.
  const std::vector<std::int64_t>& block_index() const { return block_index_; }
  std::int64_t first_block() const { return first_block_; }
  std::int64_t global_particles() const { return n_global_; }
  neighbour::DisplacementTracker& tracker() { return tracker_; }
  const parallel::ColumnDecomposition& decomposition() const { return decomposition_; }
  parallel::ColumnDecomposition& decomposition() { return decomposition_; }
  const parallel::HaloPlan& halo() const { return halo_; }
  const neighbour::VerletList& list() const { return list_; }
  /// Incremented by every rebuild (consumers cache per-list data against it).
  int generation() const { return generation_; }

 private:
  /// Collective: max/mean over ranks of owned particles / target share.
  double owned_over_target(std::size_t n_owned) const;

  MPI_Comm comm_;
  parallel::ColumnDecomposition decomposition_;
  parallel::HaloPlan halo_;
  neighbour::VerletList list_;
  neighbour::DisplacementTracker tracker_;
  double repartition_threshold_;
  std::vector<double> shares_;  ///< target particle fraction per rank (empty: equal)
  std::vector<std::int64_t> block_index_;
  std::int64_t first_block_ = 0, n_global_ = 0;
  int generation_ = 0;
};

}  // namespace jamflow::dynamics
