#include "decomposition_predictor.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace jamflow::bench {

namespace {

void check_owner_table(const parallel::ColumnGrid& grid, const std::vector<int>& owners, int nparts) {
  if (nparts < 1) throw std::invalid_argument("part_statistics: nparts must be >= 1, got " + std::to_string(nparts));
  if (static_cast<int>(owners.size()) != grid.count())
    throw std::invalid_argument("part_statistics: owner table has " + std::to_string(owners.size()) +
                                " entries, the grid has " + std::to_string(grid.count()) + " columns");
  for (int o : owners)
    if (o < 0 || o >= nparts)
      throw std::invalid_argument("part_statistics: owner " + std::to_string(o) + " outside [0, " +
                                  std::to_string(nparts) + ")");
}

}  // namespace

std::vector<PartStats> part_statistics(const parallel::ColumnGrid& grid, const std::vector<int>& owners, int nparts,
                                       const std::vector<Vec3>& positions, double h) {
  check_owner_table(grid, owners, nparts);
  std::vector<PartStats> stats(nparts);
  for (int o : owners) ++stats[o].columns;
  // link[a * nparts + b] = 1 when a sends to b (HaloPlan partners are senders or receivers).
  std::vector<char> link(static_cast<std::size_t>(nparts) * nparts, 0);
  std::vector<int> near;
  for (const Vec3& x : positions) {
    const int me = owners[grid.column_of(x)];
    ++stats[me].owned;
    parallel::owners_near(grid, owners, x, h, near);
    for (int r : near) {
      if (r == me) continue;
      ++stats[r].ghosts;
      ++stats[me].sent;
      link[static_cast<std::size_t>(me) * nparts + r] = 1;
    }
  }
  for (int a = 0; a < nparts; ++a)
    for (int b = 0; b < nparts; ++b)
      if (a != b && (link[static_cast<std::size_t>(a) * nparts + b] || link[static_cast<std::size_t>(b) * nparts + a]))
        ++stats[a].partners;
  return stats;
}

DecompositionQuality summarize(const std::vector<PartStats>& parts, std::size_t n_particles, int columns) {
  DecompositionQuality q;
  q.parts = static_cast<int>(parts.size());
  q.columns = columns;
  if (parts.empty()) return q;
  const double p = static_cast<double>(parts.size());
  std::size_t owned_sum = 0, ghost_sum = 0, partner_sum = 0, work_max = 0;
  q.columns_min = parts.front().columns;
  for (const PartStats& s : parts) {
    owned_sum += s.owned;
    ghost_sum += s.ghosts;
    partner_sum += s.partners;
    q.owned_max = std::max(q.owned_max, s.owned);
    q.ghosts_max = std::max(q.ghosts_max, s.ghosts);
    q.partners_max = std::max(q.partners_max, s.partners);
    q.columns_min = std::min(q.columns_min, s.columns);
    q.columns_max = std::max(q.columns_max, s.columns);
    work_max = std::max(work_max, s.owned + s.ghosts);
    if (s.owned == 0) ++q.empty_parts;
    if (s.owned > 0) q.ghost_ratio_max = std::max(q.ghost_ratio_max, static_cast<double>(s.ghosts) / s.owned);
    if (s.owned + s.ghosts == n_particles && parts.size() > 1) ++q.parts_seeing_all;
  }
  q.owned_mean = owned_sum / p;
  q.ghosts_mean = ghost_sum / p;
  q.partners_mean = partner_sum / p;
  q.imbalance = q.owned_mean > 0.0 ? q.owned_max / q.owned_mean : 1.0;
  q.ghost_ratio = owned_sum > 0 ? static_cast<double>(ghost_sum) / owned_sum : 0.0;
  const double work_mean = (owned_sum + ghost_sum) / p;
  q.work_imbalance = work_mean > 0.0 ? work_max / work_mean : 1.0;
  return q;
}

double cubic_halo_ratio(double box_length, int parts, double h) {
  const double l = box_length / std::cbrt(static_cast<double>(parts));
  const double padded = std::min(l + 2.0 * h, box_length);  // a halo wraps onto itself beyond L
  return (padded * padded * padded - l * l * l) / (l * l * l);
}

double square_column_halo_ratio(double box_length, int parts, double h) {
  const double s = box_length / std::sqrt(static_cast<double>(parts));
  const double padded = std::min(s + 2.0 * h, box_length);
  return (padded * padded - s * s) / (s * s);
}

}  // namespace jamflow::bench
