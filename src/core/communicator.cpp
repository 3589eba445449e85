#include "core/communicator.hpp"

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <utility>

#include "core/error.hpp"

#ifdef PDAMP_MPI
#include <mpi.h>
#endif

namespace pdamp {

#ifdef PDAMP_MPI
namespace {

MPI_Comm comm_of(int handle) {
  return MPI_Comm_f2c(handle);
}

void check(int code, const char* what) {
  PDAMP_REQUIRE(code == MPI_SUCCESS, "MPI: {} failed (error code {})", what, code);
}

/// Every rank's values, in rank order, concatenated (n per rank).
template <class T>
std::vector<T> gather_all(int handle, int size, const T* values, int n, MPI_Datatype type) {
  std::vector<T> all(static_cast<std::size_t>(n) * static_cast<std::size_t>(size));
  check(MPI_Allgather(values, n, type, all.data(), n, type, comm_of(handle)), "MPI_Allgather");
  return all;
}

}  // namespace
#endif

// The sums gather every rank's values and add them in rank order: MPI_Allreduce leaves the order of the
// additions to the implementation, and a floating-point sum in another order has other bits.
double Communicator::sum(double value) const {
  std::vector<double> v{value};
  sum_in_place(v);
  return v[0];
}

std::int64_t Communicator::sum(std::int64_t value) const {
  std::vector<std::int64_t> v{value};
  sum_in_place(v);
  return v[0];
}

void Communicator::sum_in_place(std::vector<double>& values) const {
  if (is_serial()) return;
#ifdef PDAMP_MPI
  const int n = static_cast<int>(values.size());
  const std::vector<double> all = gather_all(handle_, size_, values.data(), n, MPI_DOUBLE);
  for (int k = 0; k < n; ++k) {
    double s = 0.0;
    for (int r = 0; r < size_; ++r) s += all[static_cast<std::size_t>(r) * n + k];
    values[k] = s;
  }
#endif
}

void Communicator::sum_in_place(std::vector<std::int64_t>& values) const {
  if (is_serial()) return;
#ifdef PDAMP_MPI
  check(MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_INT64_T, MPI_SUM,
                      comm_of(handle_)),
        "MPI_Allreduce");
#endif
}

void Communicator::sum_to_root(std::vector<double>& values, int root) const {
  if (is_serial()) return;
#ifdef PDAMP_MPI
  const int n = static_cast<int>(values.size());
  std::vector<double> all(rank_ == root ? static_cast<std::size_t>(n) * size_ : 0);
  check(MPI_Gather(values.data(), n, MPI_DOUBLE, all.data(), n, MPI_DOUBLE, root, comm_of(handle_)),
        "MPI_Gather");
  if (rank_ != root) return;
  for (int k = 0; k < n; ++k) {
    double s = 0.0;
    for (int r = 0; r < size_; ++r) s += all[static_cast<std::size_t>(r) * n + k];
    values[k] = s;
  }
#endif
}

void Communicator::broadcast(std::vector<double>& values, int root) const {
  if (is_serial()) return;
#ifdef PDAMP_MPI
  check(MPI_Bcast(values.data(), static_cast<int>(values.size()), MPI_DOUBLE, root, comm_of(handle_)),
        "MPI_Bcast");
#endif
}

double Communicator::max(double value) const {
  if (is_serial()) return value;
#ifdef PDAMP_MPI
  check(MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_DOUBLE, MPI_MAX, comm_of(handle_)), "MPI_Allreduce");
#endif
  return value;
}

void Communicator::max_in_place(std::vector<double>& values) const {
  if (is_serial()) return;
#ifdef PDAMP_MPI
  check(MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE, MPI_MAX,
                      comm_of(handle_)),
        "MPI_Allreduce");
#endif
}

std::int64_t Communicator::max(std::int64_t value) const {
  if (is_serial()) return value;
#ifdef PDAMP_MPI
  check(MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_INT64_T, MPI_MAX, comm_of(handle_)), "MPI_Allreduce");
#endif
  return value;
}

bool Communicator::any(bool value) const {
  return max(std::int64_t{value ? 1 : 0}) != 0;
}

std::vector<std::int64_t> Communicator::all_gather(std::int64_t value) const {
  if (is_serial()) return {value};
#ifdef PDAMP_MPI
  return gather_all(handle_, size_, &value, 1, MPI_INT64_T);
#else
  return {value};
#endif
}

void Communicator::barrier() const {
#ifdef PDAMP_MPI
  if (!is_serial()) check(MPI_Barrier(comm_of(handle_)), "MPI_Barrier");
#endif
}

void Communicator::abort(int code) const {
#ifdef PDAMP_MPI
  if (!is_serial()) MPI_Abort(comm_of(handle_), code);
#endif
  std::exit(code);
}

std::vector<std::vector<std::byte>> Communicator::exchange(std::vector<std::vector<std::byte>> send) const {
  PDAMP_REQUIRE(send.size() == static_cast<std::size_t>(size_),
                "Communicator::exchange: {} buffers for {} ranks", send.size(), size_);
  std::vector<std::vector<std::byte>> received(send.size());
  received[rank_] = std::move(send[rank_]);
  if (is_serial()) return received;
#ifdef PDAMP_MPI
  // Counts first, then one MPI_Alltoallv of the bytes; its counts are ints, so one message stays below 2 GiB.
  std::vector<int> send_counts(size_), receive_counts(size_), send_offsets(size_ + 1, 0),
      receive_offsets(size_ + 1, 0);
  for (int r = 0; r < size_; ++r) {
    const std::size_t n = r == rank_ ? 0 : send[r].size();
    PDAMP_REQUIRE(n < static_cast<std::size_t>(INT_MAX), "Communicator::exchange: {} bytes for rank {}", n,
                  r);
    send_counts[r] = static_cast<int>(n);
  }
  check(MPI_Alltoall(send_counts.data(), 1, MPI_INT, receive_counts.data(), 1, MPI_INT, comm_of(handle_)),
        "MPI_Alltoall");
  for (int r = 0; r < size_; ++r) {
    PDAMP_REQUIRE(static_cast<long long>(send_offsets[r]) + send_counts[r] < INT_MAX &&
                      static_cast<long long>(receive_offsets[r]) + receive_counts[r] < INT_MAX,
                  "Communicator::exchange: more than 2 GiB in one exchange");
    send_offsets[r + 1] = send_offsets[r] + send_counts[r];
    receive_offsets[r + 1] = receive_offsets[r] + receive_counts[r];
  }
  std::vector<std::byte> outgoing(static_cast<std::size_t>(send_offsets[size_]));
  for (int r = 0; r < size_; ++r) {
    if (send_counts[r] > 0) std::copy(send[r].begin(), send[r].end(), outgoing.begin() + send_offsets[r]);
  }
  std::vector<std::byte> incoming(static_cast<std::size_t>(receive_offsets[size_]));
  check(MPI_Alltoallv(outgoing.data(), send_counts.data(), send_offsets.data(), MPI_BYTE, incoming.data(),
                      receive_counts.data(), receive_offsets.data(), MPI_BYTE, comm_of(handle_)),
        "MPI_Alltoallv");
  for (int r = 0; r < size_; ++r) {
    if (r == rank_) continue;
    received[r].assign(incoming.begin() + receive_offsets[r], incoming.begin() + receive_offsets[r + 1]);
  }
#endif
  return received;
}

std::vector<std::vector<std::byte>> Communicator::exchange_known(
    std::vector<std::vector<std::byte>> send, const std::vector<std::size_t>& receive_bytes) const {
  PDAMP_REQUIRE(send.size() == static_cast<std::size_t>(size_) && receive_bytes.size() == send.size(),
                "Communicator::exchange_known: {} buffers and {} sizes for {} ranks", send.size(),
                receive_bytes.size(), size_);
  std::vector<std::vector<std::byte>> received(send.size());
  received[rank_] = std::move(send[rank_]);
  if (is_serial()) return received;
#ifdef PDAMP_MPI
  constexpr int kTag = 41;
  std::vector<MPI_Request> requests;
  for (int r = 0; r < size_; ++r) {
    if (r == rank_ || receive_bytes[r] == 0) continue;
    PDAMP_REQUIRE(receive_bytes[r] < static_cast<std::size_t>(INT_MAX),
                  "Communicator::exchange_known: {} bytes from rank {}", receive_bytes[r], r);
    received[r].resize(receive_bytes[r]);
    requests.emplace_back();
    check(MPI_Irecv(received[r].data(), static_cast<int>(receive_bytes[r]), MPI_BYTE, r, kTag,
                    comm_of(handle_), &requests.back()),
          "MPI_Irecv");
  }
  for (int r = 0; r < size_; ++r) {
    if (r == rank_ || send[r].empty()) continue;
    PDAMP_REQUIRE(send[r].size() < static_cast<std::size_t>(INT_MAX),
                  "Communicator::exchange_known: {} bytes for rank {}", send[r].size(), r);
    requests.emplace_back();
    check(MPI_Isend(send[r].data(), static_cast<int>(send[r].size()), MPI_BYTE, r, kTag, comm_of(handle_),
                    &requests.back()),
          "MPI_Isend");
  }
  check(MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
#endif
  return received;
}

std::vector<std::vector<std::byte>> Communicator::gather(std::vector<std::byte> send, int root) const {
  std::vector<std::vector<std::byte>> received(rank_ == root ? size_ : 0);
  if (is_serial()) {
    received[0] = std::move(send);
    return received;
  }
#ifdef PDAMP_MPI
  PDAMP_REQUIRE(send.size() < static_cast<std::size_t>(INT_MAX), "Communicator::gather: {} bytes",
                send.size());
  const int count = static_cast<int>(send.size());
  std::vector<int> counts(rank_ == root ? size_ : 0), offsets(rank_ == root ? size_ + 1 : 0, 0);
  check(MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, root, comm_of(handle_)), "MPI_Gather");
  std::vector<std::byte> incoming;
  if (rank_ == root) {
    for (int r = 0; r < size_; ++r) {
      PDAMP_REQUIRE(static_cast<long long>(offsets[r]) + counts[r] < INT_MAX,
                    "Communicator::gather: more than 2 GiB in one gather");
      offsets[r + 1] = offsets[r] + counts[r];
    }
    incoming.resize(static_cast<std::size_t>(offsets[size_]));
  }
  check(MPI_Gatherv(send.data(), count, MPI_BYTE, incoming.data(), counts.data(), offsets.data(), MPI_BYTE,
                    root, comm_of(handle_)),
        "MPI_Gatherv");
  if (rank_ == root) {
    for (int r = 0; r < size_; ++r)
      received[r].assign(incoming.begin() + offsets[r], incoming.begin() + offsets[r + 1]);
  }
#endif
  return received;
}

MpiSession::MpiSession(int* argc, char*** argv) {
#ifdef PDAMP_MPI
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) {
    check(MPI_Init(argc, argv), "MPI_Init");
    initialised_here_ = true;
  }
#endif
}

MpiSession::~MpiSession() {
#ifdef PDAMP_MPI
  if (initialised_here_) MPI_Finalize();
#endif
}

Communicator MpiSession::world() const {
#ifdef PDAMP_MPI
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return Communicator(static_cast<int>(MPI_Comm_c2f(MPI_COMM_WORLD)), rank, size);
#else
  return Communicator{};
#endif
}

bool MpiSession::available() {
#ifdef PDAMP_MPI
  return true;
#else
  return false;
#endif
}

}  // namespace pdamp
