#include "jamflow/parallel/exchange.hpp"

#include <climits>
#include <stdexcept>

namespace jamflow::parallel {

int rank_of(MPI_Comm comm) {
  int r = 0;
  MPI_Comm_rank(comm, &r);
  return r;
}

int size_of(MPI_Comm comm) {
  int s = 1;
  MPI_Comm_size(comm, &s);
  return s;
}

namespace detail {

namespace {
int checked_count(std::size_t n) {
  if (n > static_cast<std::size_t>(INT_MAX)) throw std::runtime_error("exchange: message larger than 2 GiB");
  return static_cast<int>(n);
}
}  // namespace

std::vector<std::vector<std::byte>> exchange_bytes(MPI_Comm comm, const std::vector<std::vector<std::byte>>& out,
                                                   std::size_t /*element_size*/) {
  const int p = size_of(comm);
  std::vector<int> send_counts(p, 0), recv_counts(p, 0), send_displs(p, 0), recv_displs(p, 0);
  for (int r = 0; r < p && r < static_cast<int>(out.size()); ++r) send_counts[r] = checked_count(out[r].size());
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm);
  std::size_t send_total = 0, recv_total = 0;
  for (int r = 0; r < p; ++r) {
    send_displs[r] = checked_count(send_total);
    recv_displs[r] = checked_count(recv_total);
    send_total += send_counts[r];
    recv_total += recv_counts[r];
  }
  std::vector<std::byte> send(send_total), recv(recv_total);
  for (int r = 0; r < p && r < static_cast<int>(out.size()); ++r)
    std::copy(out[r].begin(), out[r].end(), send.begin() + send_displs[r]);
  MPI_Alltoallv(send.data(), send_counts.data(), send_displs.data(), MPI_BYTE, recv.data(), recv_counts.data(),
                recv_displs.data(), MPI_BYTE, comm);
  std::vector<std::vector<std::byte>> in(p);
  for (int r = 0; r < p; ++r)
    in[r].assign(recv.begin() + recv_displs[r], recv.begin() + recv_displs[r] + recv_counts[r]);
  return in;
}

std::vector<std::vector<std::byte>> exchange_bytes_partners(MPI_Comm comm, const std::vector<int>& partners,
                                                            const std::vector<std::vector<std::byte>>& out,
                                                            std::size_t /*element_size*/) {
  const int p = size_of(comm);
  const int n = static_cast<int>(partners.size());
  constexpr int kSizeTag = 7101, kDataTag = 7102;
  std::vector<unsigned long long> send_sizes(n), recv_sizes(n);
  std::vector<MPI_Request> req;
  req.reserve(2 * n);
  for (int k = 0; k < n; ++k) {
    send_sizes[k] = out[partners[k]].size();
    req.emplace_back();
    MPI_Irecv(&recv_sizes[k], 1, MPI_UNSIGNED_LONG_LONG, partners[k], kSizeTag, comm, &req.back());
  }
  for (int k = 0; k < n; ++k) {
    req.emplace_back();
    MPI_Isend(&send_sizes[k], 1, MPI_UNSIGNED_LONG_LONG, partners[k], kSizeTag, comm, &req.back());
  }
  MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
  req.clear();
  std::vector<std::vector<std::byte>> in(p);
  for (int k = 0; k < n; ++k) {
    in[partners[k]].resize(recv_sizes[k]);
    req.emplace_back();
    MPI_Irecv(in[partners[k]].data(), checked_count(recv_sizes[k]), MPI_BYTE, partners[k], kDataTag, comm, &req.back());
  }
  for (int k = 0; k < n; ++k) {
    req.emplace_back();
    MPI_Isend(out[partners[k]].data(), checked_count(send_sizes[k]), MPI_BYTE, partners[k], kDataTag, comm,
              &req.back());
  }
  MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
  return in;
}

}  // namespace detail
}  // namespace jamflow::parallel
