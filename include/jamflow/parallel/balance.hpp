#pragma once
// Load balancing by measured speed ("decomposition.balance = time", docs/architecture.md):
// ranks on cores of unequal speed (a shared or virtual host, a throttled socket) finish
// equal shares of the particles at different times, and every rank then waits for the
// slowest at each reduction. The balancer measures each rank's time for its purely local
// work (no communication inside the timed span) per owned particle and step, and proposes
// particle shares proportional to the measured speeds, the idea of LAMMPS'
// `balance ... weight time`. Repartitioning on measured times makes the partition, and hence
// the order of floating-point sums, depend on the host: runs agree to solver tolerance but
// are no longer bitwise reproducible, which is why it is not the default.
#include <mpi.h>

#include <vector>

namespace jamflow::parallel {

/// Shares of the particles proportional to the measured speeds work[r] / seconds[r]
/// (normalised to sum to 1). A rank with no measured time keeps its share of the work.
std::vector<double> shares_from_speeds(const std::vector<double>& seconds, const std::vector<double>& work);

/// Accumulates this rank's local work and its time; every `interval` steps (collective)
/// compares the ranks. Identical decisions on every rank: they come from allgathered values.
class TimeBalancer {
 public:
  TimeBalancer(MPI_Comm comm, int interval, double threshold);

  /// One step's local work: `seconds` spent on `particles` owned particles.
  void record(double seconds, double particles);

  /// Collective at every `interval`-th recorded step (otherwise returns at once, no
  /// communication; every rank records the same steps): the new shares when the ranks'
  /// local-work times differ by more than `threshold` (max/mean), else empty. Restarts the
  /// measurement either way.
  std::vector<double> check();

  /// Last measured max/mean of the ranks' local-work times (1 before the first check).
  double last_imbalance() const { return last_imbalance_; }

 private:
  MPI_Comm comm_;
  int interval_;
  double threshold_;
  int steps_ = 0;
  double seconds_ = 0.0, particle_steps_ = 0.0;
  double last_imbalance_ = 1.0;
};

}  // namespace jamflow::parallel
