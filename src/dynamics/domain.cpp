#include "jamflow/dynamics/domain.hpp"

#include <mpi.h>

#include "jamflow/parallel/migration.hpp"

namespace jamflow::dynamics {

Domain::Domain(MPI_Comm comm, const Box& box, double max_pair_range, double skin, double repartition_threshold)
    // Columns about one small diameter wide: fine enough to balance any rank count up to
    // about (L/2)^2 ranks, coarse enough that the column graph stays small for METIS.
    : comm_(comm), decomposition_(comm, box, 2.0), list_(max_pair_range, skin),
      repartition_threshold_(repartition_threshold) {
  list_.check_box(box);
}

void Domain::distribute(const Configuration& config, ParticleStore& store, const std::vector<int>& owners) {
  if (!owners.empty()) {
    decomposition_.assign_owners(owners);
  } else {
    decomposition_.partition_configuration(config.position);
  }
  store.clear();
  for (std::size_t k = 0; k < config.size(); ++k)
    if (decomposition_.owner_of(config.position[k]) == decomposition_.rank())
      store.push_back(static_cast<GlobalId>(k), config.radius[k], config.position[k]);
  store.n_owned = store.size();
}

double Domain::owned_over_target(std::size_t n_owned) const {
  // Equal shares: max/mean of the owned counts. Otherwise the same against each rank's target.
  const int rank = decomposition_.rank(), size = decomposition_.size();
  const double share = shares_.empty() ? 1.0 / size : shares_[rank];
  return parallel::load_imbalance(comm_, static_cast<double>(n_owned) / (share * size));
}

RebuildReport Domain::rebuild(const LeesEdwards& le, ParticleStore& store, ContactBook& contacts,
                              const neighbour::PairRange& range, Repartition policy) {
  RebuildReport rep;
  double t0 = MPI_Wtime();
  auto moved = parallel::migrate(decomposition_, store);
  contacts.follow_migration(comm_, moved, store);
  rep.imbalance = owned_over_target(store.n_owned);
  if (policy == Repartition::always ||
      (policy == Repartition::on_imbalance && rep.imbalance > repartition_threshold_)) {
    decomposition_.partition(decomposition_.count_per_column(store.position, store.n_owned), shares_);
    moved = parallel::migrate(decomposition_, store);
    contacts.follow_migration(comm_, moved, store);
    rep.repartitioned = true;
    rep.imbalance = owned_over_target(store.n_owned);
  }
  halo_ = parallel::HaloPlan::build(decomposition_, store, list_.list_range());
  double t1 = MPI_Wtime();
  rep.seconds_halo = t1 - t0;
  // Block numbering: owned particles (gid order) get consecutive indices after lower ranks.
  long long n_local = static_cast<long long>(store.n_owned), offset = 0, total = 0;
  MPI_Exscan(&n_local, &offset, 1, MPI_LONG_LONG, MPI_SUM, comm_);
  if (decomposition_.rank() == 0) offset = 0;
  MPI_Allreduce(&n_local, &total, 1, MPI_LONG_LONG, MPI_SUM, comm_);
  first_block_ = offset;
  n_global_ = total;
  block_index_.assign(store.size(), -1);
  for (std::size_t i = 0; i < store.n_owned; ++i) block_index_[i] = offset + static_cast<std::int64_t>(i);
  halo_.forward(block_index_);
  list_.build(le, store, range);
  rep.seconds_neighbour = MPI_Wtime() - t1;
  tracker_.reset(store.n_owned);
  rep.ghosts = store.n_ghost();
  rep.pairs = list_.pairs().size();
  ++generation_;
  return rep;
}

bool Domain::needs_rebuild() const {
  return list_.needs_rebuild(tracker_.global_max_displacement(comm_), tracker_.abs_strain());
}

}  // namespace jamflow::dynamics
