#include "jamflow/parallel/balance.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace jamflow::parallel {

std::vector<double> shares_from_speeds(const std::vector<double>& seconds, const std::vector<double>& work) {
  if (seconds.size() != work.size() || seconds.empty())
    throw std::invalid_argument("shares_from_speeds: one time and one work figure per rank");
  const double total_work = std::accumulate(work.begin(), work.end(), 0.0);
  std::vector<double> speed(seconds.size());
  for (std::size_t r = 0; r < seconds.size(); ++r) speed[r] = seconds[r] > 0.0 ? work[r] / seconds[r] : 0.0;
  const double total_speed = std::accumulate(speed.begin(), speed.end(), 0.0);
  std::vector<double> shares(seconds.size());
  for (std::size_t r = 0; r < seconds.size(); ++r) {
    if (total_speed > 0.0 && seconds[r] > 0.0) {
      shares[r] = speed[r] / total_speed;
    } else {
      shares[r] = total_work > 0.0 ? work[r] / total_work : 1.0 / seconds.size();
    }
  }
  const double sum = std::accumulate(shares.begin(), shares.end(), 0.0);
  for (double& s : shares) s /= sum;
  return shares;
}

TimeBalancer::TimeBalancer(MPI_Comm comm, int interval, double threshold)
    : comm_(comm), interval_(interval), threshold_(threshold) {
  if (interval < 1) throw std::invalid_argument("TimeBalancer: interval must be >= 1 step");
  if (!(threshold >= 1.0)) throw std::invalid_argument("TimeBalancer: threshold must be >= 1");
}

void TimeBalancer::record(double seconds, double particles) {
  seconds_ += seconds;
  particle_steps_ += particles;
  ++steps_;
}

std::vector<double> TimeBalancer::check() {
  if (steps_ < interval_) return {};
  int size = 1;
  MPI_Comm_size(comm_, &size);
  const double mine[2] = {seconds_, particle_steps_};
  std::vector<double> all(2 * size);
  MPI_Allgather(mine, 2, MPI_DOUBLE, all.data(), 2, MPI_DOUBLE, comm_);
  steps_ = 0;
  seconds_ = particle_steps_ = 0.0;
  std::vector<double> seconds(size), work(size);
  for (int r = 0; r < size; ++r) {
    seconds[r] = all[2 * r];
    work[r] = all[2 * r + 1];
  }
  const double mean = std::accumulate(seconds.begin(), seconds.end(), 0.0) / size;
  last_imbalance_ = mean > 0.0 ? *std::max_element(seconds.begin(), seconds.end()) / mean : 1.0;
  if (!(last_imbalance_ > threshold_)) return {};
  return shares_from_speeds(seconds, work);
}

}  // namespace jamflow::parallel
