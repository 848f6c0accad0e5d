#include "jamflow/parallel/migration.hpp"

#include <algorithm>
#include <numeric>

#include "jamflow/parallel/exchange.hpp"

namespace jamflow::parallel {

namespace {
struct ParticleRecord {
  GlobalId gid;
  double radius;
  Vec3 x, u, w;
};

void sort_owned_by_gid(ParticleStore& s) {
  std::vector<std::size_t> order(s.n_owned);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.gid[a] < s.gid[b]; });
  ParticleStore sorted;
  for (std::size_t k : order) sorted.push_back(s.gid[k], s.radius[k], s.position[k], s.velocity[k], s.omega[k]);
  sorted.n_owned = s.n_owned;
  s = std::move(sorted);
}
}  // namespace

MigrationReport migrate(const ColumnDecomposition& dec, ParticleStore& store) {
  store.drop_ghosts();
  const int p = dec.size(), me = dec.rank();
  MigrationReport report;
  report.sent_to.assign(p, {});
  std::vector<std::vector<ParticleRecord>> out(p);
  ParticleStore kept;
  for (std::size_t i = 0; i < store.n_owned; ++i) {
    const int dest = dec.owner_of(store.position[i]);
    if (dest == me) {
      kept.push_back(store.gid[i], store.radius[i], store.position[i], store.velocity[i], store.omega[i]);
    } else {
      out[dest].push_back({store.gid[i], store.radius[i], store.position[i], store.velocity[i], store.omega[i]});
      report.sent_to[dest].push_back(store.gid[i]);
    }
  }
  auto in = exchange_all_to_all(dec.comm(), out);
  for (const auto& from : in)
    for (const auto& r : from) {
      kept.push_back(r.gid, r.radius, r.x, r.u, r.w);
      ++report.received;
    }
  kept.n_owned = kept.size();
  store = std::move(kept);
  sort_owned_by_gid(store);
  return report;
}

long long global_count(MPI_Comm comm, const ParticleStore& store) {
  long long local = static_cast<long long>(store.n_owned), total = 0;
  MPI_Allreduce(&local, &total, 1, MPI_LONG_LONG, MPI_SUM, comm);
  return total;
}

}  // namespace jamflow::parallel
