#include "jamflow/parallel/decomposition.hpp"

#include <metis.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "jamflow/parallel/exchange.hpp"

namespace jamflow::parallel {

ColumnGrid ColumnGrid::for_box(const Box& box, double target_width) {
  ColumnGrid g;
  g.ny = std::max(1, static_cast<int>(std::floor(box.ly / target_width)));
  g.nz = std::max(1, static_cast<int>(std::floor(box.lz / target_width)));
  g.wy = box.ly / g.ny;
  g.wz = box.lz / g.nz;
  return g;
}

int ColumnGrid::index(int iy, int iz) const {
  iy %= ny;
  if (iy < 0) iy += ny;
  iz %= nz;
  if (iz < 0) iz += nz;
  return iy * nz + iz;
}

int ColumnGrid::column_of(const Vec3& x) const {
  int iy = std::min(ny - 1, std::max(0, static_cast<int>(std::floor(x.y / wy))));
  int iz = std::min(nz - 1, std::max(0, static_cast<int>(std::floor(x.z / wz))));
  return iy * nz + iz;
}

ColumnDecomposition::ColumnDecomposition(MPI_Comm comm, const Box& box, double target_column_width)
    : comm_(comm), rank_(rank_of(comm)), size_(size_of(comm)), grid_(ColumnGrid::for_box(box, target_column_width)),
      owner_(grid_.count(), 0) {}

std::vector<int> ColumnDecomposition::count_per_column(const std::vector<Vec3>& positions, std::size_t n) const {
  std::vector<int> counts(grid_.count(), 0);
  for (std::size_t i = 0; i < n; ++i) ++counts[grid_.column_of(positions[i])];
  return counts;
}

void ColumnDecomposition::partition(const std::vector<int>& local_counts, const std::vector<double>& shares) {
  std::vector<int> global(grid_.count(), 0);
  MPI_Allreduce(local_counts.data(), global.data(), grid_.count(), MPI_INT, MPI_SUM, comm_);
  if (rank_ == 0) owner_ = partition_columns(grid_, global, size_, shares);
  MPI_Bcast(owner_.data(), grid_.count(), MPI_INT, 0, comm_);
}

void ColumnDecomposition::partition_configuration(const std::vector<Vec3>& positions) {
  std::vector<int> counts(grid_.count(), 0);
  if (rank_ == 0)
    for (const Vec3& x : positions) ++counts[grid_.column_of(x)];
  partition(counts);
}

void ColumnDecomposition::assign_owners(std::vector<int> owners) {
  if (owners.size() != owner_.size())
    throw std::invalid_argument("decomposition: owner table has the wrong number of columns");
  for (int o : owners)
    if (o < 0 || o >= size_) throw std::invalid_argument("decomposition: owner rank out of range");
  owner_ = std::move(owners);
}

void owners_near(const ColumnGrid& grid, const std::vector<int>& owners, const Vec3& x, double h,
                 std::vector<int>& out) {
  out.clear();
  const int iy0 = static_cast<int>(std::floor((x.y - h) / grid.wy));
  const int iy1 = static_cast<int>(std::floor((x.y + h) / grid.wy));
  const int iz0 = static_cast<int>(std::floor((x.z - h) / grid.wz));
  const int iz1 = static_cast<int>(std::floor((x.z + h) / grid.wz));
  // Clamp the spans to one period: a wider square covers every column anyway.
  const int ny_span = std::min(iy1 - iy0, grid.ny - 1);
  const int nz_span = std::min(iz1 - iz0, grid.nz - 1);
  for (int dy = 0; dy <= ny_span; ++dy)
    for (int dz = 0; dz <= nz_span; ++dz) out.push_back(owners[grid.index(iy0 + dy, iz0 + dz)]);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

void ColumnDecomposition::ranks_near(const Vec3& x, double h, std::vector<int>& out) const {
  owners_near(grid_, owner_, x, h, out);
}

double load_imbalance(MPI_Comm comm, double local_load) {
  double max_load = 0.0, sum_load = 0.0;
  MPI_Allreduce(&local_load, &max_load, 1, MPI_DOUBLE, MPI_MAX, comm);
  MPI_Allreduce(&local_load, &sum_load, 1, MPI_DOUBLE, MPI_SUM, comm);
  const double mean = sum_load / size_of(comm);
  return mean > 0.0 ? max_load / mean : 1.0;
}

namespace {

/// Contiguous stripes of columns in row-major order, part p taking shares[p] of the weight:
/// the fallback.
std::vector<int> stripe_partition(const std::vector<int>& weights, const std::vector<double>& shares) {
  const double total = std::accumulate(weights.begin(), weights.end(), 0.0) + weights.size();
  const int nparts = static_cast<int>(shares.size());
  std::vector<int> part(weights.size(), 0);
  double acc = 0.0, bound = shares[0];
  int p = 0;
  for (std::size_t c = 0; c < weights.size(); ++c) {
    while (p < nparts - 1 && acc / total >= bound) bound += shares[++p];
    part[c] = p;
    acc += weights[c] + 1.0;
  }
  return part;
}

/// Equal shares when none are given; otherwise `shares`, checked and normalised.
std::vector<double> target_shares(const std::vector<double>& shares, int nparts) {
  if (shares.empty()) return std::vector<double>(nparts, 1.0 / nparts);
  if (static_cast<int>(shares.size()) != nparts) throw std::invalid_argument("partition: expected one share per part");
  const double sum = std::accumulate(shares.begin(), shares.end(), 0.0);
  for (double x : shares)
    if (!(x > 0.0) || !std::isfinite(x)) throw std::invalid_argument("partition: shares must be positive");
  std::vector<double> out(shares);
  for (double& x : out) x /= sum;
  return out;
}

bool every_part_used(const std::vector<int>& part, int nparts) {
  std::vector<char> used(nparts, 0);
  for (int p : part) used[p] = 1;
  return std::all_of(used.begin(), used.end(), [](char u) { return u != 0; });
}

}  // namespace

std::vector<int> partition_columns(const ColumnGrid& grid, const std::vector<int>& weights, int nparts,
                                   const std::vector<double>& shares) {
  const int nc = grid.count();
  if (nparts <= 1) return std::vector<int>(nc, 0);
  const std::vector<double> target = target_shares(shares, nparts);
  std::vector<real_t> tpwgts(target.begin(), target.end());
  if (nc < nparts) {
    // Fewer columns than ranks: some ranks own nothing (correct, but wasteful).
    std::vector<int> part(nc);
    std::iota(part.begin(), part.end(), 0);
    return part;
  }
  // CSR graph of the periodic 4-neighbour column lattice, without duplicates/self loops.
  std::vector<idx_t> xadj{0}, adjncy, vwgt(nc);
  for (int iy = 0; iy < grid.ny; ++iy)
    for (int iz = 0; iz < grid.nz; ++iz) {
      const int c = grid.index(iy, iz);
      std::vector<idx_t> nb = {grid.index(iy + 1, iz), grid.index(iy - 1, iz), grid.index(iy, iz + 1),
                               grid.index(iy, iz - 1)};
      std::sort(nb.begin(), nb.end());
      nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
      for (idx_t n : nb)
        if (n != c) adjncy.push_back(n);
      xadj.push_back(static_cast<idx_t>(adjncy.size()));
      // +1: empty columns still carry a cost (cells, halo) and METIS needs positive weights.
      vwgt[c] = static_cast<idx_t>(weights[c]) + 1;
    }
  idx_t nvtxs = nc, ncon = 1, np = nparts, objval = 0;
  std::vector<idx_t> part(nc, 0);
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED] = 20191;  // deterministic partitions
  options[METIS_OPTION_CONTIG] = 0;
  // Load imbalance tolerance 1 % (METIS default 3 %): at 2 ranks a 3 % heavier rank sets the
  // pace of every CG iteration; columns hold ~10 particles, so 1 % is reachable.
  options[METIS_OPTION_UFACTOR] = 10;
  const int status = METIS_PartGraphKway(&nvtxs, &ncon, xadj.data(), adjncy.data(), vwgt.data(), nullptr, nullptr, &np,
                                         tpwgts.data(), nullptr, options, &objval, part.data());
  std::vector<int> result(part.begin(), part.end());
  if (status != METIS_OK || !every_part_used(result, nparts)) return stripe_partition(weights, target);
  return result;
}

}  // namespace jamflow::parallel
