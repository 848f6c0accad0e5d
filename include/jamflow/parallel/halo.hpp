#pragma once
// Halo (ghost) exchange as plan/apply: `HaloPlan::build` decides, on a rebuild, which
// owned particles every other rank needs; `forward` then copies owner data into the
// ghost slots and `reverse_add` sums ghost contributions back into the owners, as often
// as needed until the next rebuild. Ghosts are exact copies of their owner's state
// (wrapped position, non-affine velocities); periodic and Lees-Edwards images are
// resolved at pair evaluation by LeesEdwards::minimum_image, so nothing here depends on
// the strain.
#include <mpi.h>

#include <cstddef>
#include <type_traits>
#include <vector>

#include "jamflow/parallel/decomposition.hpp"
#include "jamflow/particles/particle_store.hpp"

namespace jamflow::parallel {

class HaloPlan {
 public:
  HaloPlan() = default;

  /// Collective. Drops the current ghosts of `store` and appends, after the owned
  /// particles, a ghost for every particle of another rank within `halo_width` (in the
  /// periodic y-z plane) of a column this rank owns. Ghost order: by source rank, then
  /// by the source's owned order (deterministic).
  static HaloPlan build(const ColumnDecomposition& decomposition, ParticleStore& store, double halo_width);

  /// Fill v[n_owned, n_owned + n_ghost) from the owners' entries. v.size() must be
  /// n_owned + n_ghost. Collective over the partners.
  template <class T>
  void forward(std::vector<T>& v) const;

  /// Add v[ghost] into the owner's entry and leave the ghost entries untouched.
  /// T needs operator+=. Collective over the partners.
  template <class T>
  void reverse_add(std::vector<T>& v) const;

  /// Forward the particle state fields (positions and velocities) of a store.
  void forward_state(ParticleStore& store) const;

  std::size_t n_owned() const { return n_owned_; }
  std::size_t n_ghost() const { return n_ghost_; }
  /// Number of particle copies this rank sends per forward (its share of the halo volume).
  std::size_t n_sent() const;
  const std::vector<int>& partners() const { return partners_; }

 private:
  MPI_Comm comm_ = MPI_COMM_NULL;
  std::size_t n_owned_ = 0, n_ghost_ = 0;
  std::vector<int> partners_;                          ///< ranks we send to or receive from
  std::vector<std::vector<std::size_t>> send_;         ///< per partner: owned indices to send
  std::vector<std::size_t> recv_offset_, recv_count_;  ///< per partner: ghost slot range

  void exchange_bytes(std::vector<std::vector<std::byte>>& out, std::vector<std::byte*>& in_ptr,
                      std::size_t element_size, bool reverse) const;
};

// ---- implementation ------------------------------------------------------------------

template <class T>
void HaloPlan::forward(std::vector<T>& v) const {
  static_assert(std::is_trivially_copyable_v<T>);
  std::vector<std::vector<std::byte>> out(partners_.size());
  std::vector<std::byte*> in(partners_.size());
  for (std::size_t k = 0; k < partners_.size(); ++k) {
    out[k].resize(send_[k].size() * sizeof(T));
    T* dst = reinterpret_cast<T*>(out[k].data());
    for (std::size_t s = 0; s < send_[k].size(); ++s) dst[s] = v[send_[k][s]];
    in[k] = reinterpret_cast<std::byte*>(v.data() + n_owned_ + recv_offset_[k]);
  }
  exchange_bytes(out, in, sizeof(T), /*reverse=*/false);
}

template <class T>
void HaloPlan::reverse_add(std::vector<T>& v) const {
  static_assert(std::is_trivially_copyable_v<T>);
  std::vector<std::vector<std::byte>> out(partners_.size()), in_buf(partners_.size());
  std::vector<std::byte*> in(partners_.size());
  for (std::size_t k = 0; k < partners_.size(); ++k) {
    const auto* src = reinterpret_cast<const std::byte*>(v.data() + n_owned_ + recv_offset_[k]);
    out[k].assign(src, src + recv_count_[k] * sizeof(T));
    in_buf[k].resize(send_[k].size() * sizeof(T));
    in[k] = in_buf[k].data();
  }
  exchange_bytes(out, in, sizeof(T), /*reverse=*/true);
  for (std::size_t k = 0; k < partners_.size(); ++k) {
    const T* add = reinterpret_cast<const T*>(in_buf[k].data());
    for (std::size_t s = 0; s < send_[k].size(); ++s) v[send_[k][s]] += add[s];
  }
}

}  // namespace jamflow::parallel
