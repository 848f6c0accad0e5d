#pragma once
// Typed all-to-all exchange of variable-length messages: the one communication primitive
// that migration, halo building and contact-history transfer are built on.
#include <mpi.h>

#include <cstddef>
#include <cstring>
#include <type_traits>
#include <vector>

namespace jamflow::parallel {

int rank_of(MPI_Comm comm);
int size_of(MPI_Comm comm);

/// Collective. outgoing[r] is sent to rank r; returns incoming[r] received from rank r.
/// T must be trivially copyable (it travels as bytes).
template <class T>
std::vector<std::vector<T>> exchange_all_to_all(MPI_Comm comm, const std::vector<std::vector<T>>& outgoing);

/// Same, but only with the ranks listed in `partners` (symmetric: every partner also
/// lists us). Sizes are exchanged first; no all-to-all traffic. Collective over partners.
template <class T>
std::vector<std::vector<T>> exchange_with_partners(MPI_Comm comm, const std::vector<int>& partners,
                                                   const std::vector<std::vector<T>>& outgoing);

// ---- implementation ------------------------------------------------------------------
namespace detail {
std::vector<std::vector<std::byte>> exchange_bytes(MPI_Comm comm, const std::vector<std::vector<std::byte>>& out,
                                                   std::size_t element_size);
std::vector<std::vector<std::byte>> exchange_bytes_partners(MPI_Comm comm, const std::vector<int>& partners,
                                                            const std::vector<std::vector<std::byte>>& out,
                                                            std::size_t element_size);

template <class T>
std::vector<std::vector<std::byte>> to_bytes(const std::vector<std::vector<T>>& v) {
  std::vector<std::vector<std::byte>> b(v.size());
  for (std::size_t r = 0; r < v.size(); ++r) {
    const auto* p = reinterpret_cast<const std::byte*>(v[r].data());
    b[r].assign(p, p + v[r].size() * sizeof(T));
  }
  return b;
}
template <class T>
std::vector<std::vector<T>> from_bytes(const std::vector<std::vector<std::byte>>& b) {
  std::vector<std::vector<T>> v(b.size());
  for (std::size_t r = 0; r < b.size(); ++r) {
    v[r].resize(b[r].size() / sizeof(T));
    if (!b[r].empty()) std::memcpy(v[r].data(), b[r].data(), b[r].size());
  }
  return v;
}
}  // namespace detail

template <class T>
std::vector<std::vector<T>> exchange_all_to_all(MPI_Comm comm, const std::vector<std::vector<T>>& outgoing) {
  static_assert(std::is_trivially_copyable_v<T>);
  return detail::from_bytes<T>(detail::exchange_bytes(comm, detail::to_bytes(outgoing), sizeof(T)));
}

template <class T>
std::vector<std::vector<T>> exchange_with_partners(MPI_Comm comm, const std::vector<int>& partners,
                                                   const std::vector<std::vector<T>>& outgoing) {
  static_assert(std::is_trivially_copyable_v<T>);
  return detail::from_bytes<T>(detail::exchange_bytes_partners(comm, partners, detail::to_bytes(outgoing), sizeof(T)));
}

}  // namespace jamflow::parallel
