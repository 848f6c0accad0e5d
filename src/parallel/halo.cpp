#include "jamflow/parallel/halo.hpp"

#include <algorithm>
#include <climits>
#include <numeric>

#include "jamflow/parallel/exchange.hpp"

namespace jamflow::parallel {

namespace {
struct GhostRecord {
  GlobalId gid;
  double radius;
  Vec3 x, u, w;
};
}  // namespace

HaloPlan HaloPlan::build(const ColumnDecomposition& dec, ParticleStore& store, double halo_width) {
  store.drop_ghosts();
  const int p = dec.size(), me = dec.rank();
  HaloPlan plan;
  plan.comm_ = dec.comm();
  plan.n_owned_ = store.n_owned;

  // Who needs which of my particles.
  std::vector<std::vector<std::size_t>> send_by_rank(p);
  std::vector<int> near;
  for (std::size_t i = 0; i < store.n_owned; ++i) {
    dec.ranks_near(store.position[i], halo_width, near);
    for (int r : near)
      if (r != me) send_by_rank[r].push_back(i);
  }
  // Ship the ghost records once (all-to-all at build time: rebuilds are rare).
  std::vector<std::vector<GhostRecord>> out(p);
  for (int r = 0; r < p; ++r)
    for (std::size_t i : send_by_rank[r])
      out[r].push_back({store.gid[i], store.radius[i], store.position[i], store.velocity[i], store.omega[i]});
  auto in = exchange_all_to_all(dec.comm(), out);

  for (int r = 0; r < p; ++r) {
    if (r == me || (send_by_rank[r].empty() && in[r].empty())) continue;
    plan.partners_.push_back(r);
    plan.send_.push_back(send_by_rank[r]);
    plan.recv_offset_.push_back(store.size() - store.n_owned);
    plan.recv_count_.push_back(in[r].size());
    for (const auto& g : in[r]) store.push_back(g.gid, g.radius, g.x, g.u, g.w);
  }
  plan.n_ghost_ = store.size() - store.n_owned;
  return plan;
}

void HaloPlan::forward_state(ParticleStore& store) const {
  forward(store.position);
  forward(store.velocity);
  forward(store.omega);
}

std::size_t HaloPlan::n_sent() const {
  std::size_t n = 0;
  for (const auto& s : send_) n += s.size();
  return n;
}

void HaloPlan::exchange_bytes(std::vector<std::vector<std::byte>>& out, std::vector<std::byte*>& in,
                              std::size_t element_size, bool reverse) const {
  constexpr int kTag = 7201;
  std::vector<MPI_Request> req;
  req.reserve(2 * partners_.size());
  for (std::size_t k = 0; k < partners_.size(); ++k) {
    const std::size_t n = (reverse ? send_[k].size() : recv_count_[k]) * element_size;
    req.emplace_back();
    MPI_Irecv(in[k], static_cast<int>(n), MPI_BYTE, partners_[k], kTag, comm_, &req.back());
  }
  for (std::size_t k = 0; k < partners_.size(); ++k) {
    req.emplace_back();
    MPI_Isend(out[k].data(), static_cast<int>(out[k].size()), MPI_BYTE, partners_[k], kTag, comm_, &req.back());
  }
  MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
}

}  // namespace jamflow::parallel
