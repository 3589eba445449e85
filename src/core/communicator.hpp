#pragma once
// The processes of a run and their messages (docs/scaling.md). Built with PDAMP_MPI, a Communicator wraps an
// MPI communicator; without, it is the single process of a serial run (rank 0 of 1), and every collective is
// the identity. MPI's headers stay inside communicator.cpp, so that the rest of pdamp compiles the same
// either way.
//
// The collectives are deterministic: a reduction's result does not depend on the order in which messages
// arrive (sums over ranks are taken in rank order on every rank), so that every rank sees the same bits.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

namespace pdamp {

class Communicator {
 public:
  /// The serial communicator: rank 0 of 1.
  Communicator() = default;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_serial() const { return size_ == 1; }

  /// Sums over the ranks, added in rank order (the same bits on every rank).
  double sum(double value) const;
  std::int64_t sum(std::int64_t value) const;
  double max(double value) const;
  std::int64_t max(std::int64_t value) const;
  /// True on every rank if it is true on any.
  bool any(bool value) const;
  /// Element-wise sums over the ranks, in rank order; every rank passes vectors of the same length.
  void sum_in_place(std::vector<double>& values) const;
  void sum_in_place(std::vector<std::int64_t>& values) const;
  /// Element-wise maxima over the ranks (exact, so the same on every rank).
  void max_in_place(std::vector<double>& values) const;
  /// Element-wise sums over the ranks, in rank order, on `root` only (the other ranks' `values` are left as
  /// they were): one gather of every rank's vector to the root.
  void sum_to_root(std::vector<double>& values, int root = 0) const;
  /// `root`'s values to every rank; every rank passes a vector of the same length.
  void broadcast(std::vector<double>& values, int root = 0) const;
  /// Every rank's value, in rank order.
  std::vector<std::int64_t> all_gather(std::int64_t value) const;
  void barrier() const;
  /// Ends every process of the run with `code` (MPI_Abort): for an error on some ranks while the others may
  /// wait in a collective. Serial: std::exit.
  [[noreturn]] void abort(int code) const;

  /// Personalised all-to-all: `send[r]` goes to rank r (send.size() == size()); the result's entry r is what
  /// rank r sent to this one. The entry of this rank is moved over without a message.
  std::vector<std::vector<std::byte>> exchange(std::vector<std::vector<std::byte>> send) const;

  /// Every rank's `send` to `root`: on the root, entry r is what rank r sent (its own moved over); elsewhere
  /// empty.
  std::vector<std::vector<std::byte>> gather(std::vector<std::byte> send, int root = 0) const;

  /// gather() of trivially copyable records.
  template <class T>
  std::vector<std::vector<T>> gather_records(const std::vector<T>& send, int root = 0) const {
    return from_bytes<T>(gather(to_bytes(send), root));
  }

  /// Point-to-point exchange between partners that know each other's sizes: `send[r]` goes to rank r, and
  /// `receive_bytes[r]` bytes are expected from rank r. Only the non-empty messages travel (one MPI_Isend and
  /// one MPI_Irecv each), and no counts are exchanged: the cost grows with the number of neighbours, not of
  /// ranks (LAMMPS's forward and reverse communication). Successive calls between two ranks arrive in order.
  std::vector<std::vector<std::byte>> exchange_known(std::vector<std::vector<std::byte>> send,
                                                     const std::vector<std::size_t>& receive_bytes) const;

  /// exchange_known() of trivially copyable records: `receive_counts[r]` records from rank r.
  template <class T>
  std::vector<std::vector<T>> exchange_records_known(const std::vector<std::vector<T>>& send,
                                                     const std::vector<std::size_t>& receive_counts) const {
    std::vector<std::size_t> sizes(receive_counts.size());
    for (std::size_t r = 0; r < sizes.size(); ++r) sizes[r] = receive_counts[r] * sizeof(T);
    return from_bytes<T>(exchange_known(to_bytes(send), sizes));
  }

  /// exchange() of trivially copyable records.
  template <class T>
  std::vector<std::vector<T>> exchange_records(const std::vector<std::vector<T>>& send) const {
    return from_bytes<T>(exchange(to_bytes(send)));
  }

 private:
  friend class MpiSession;
  /// Records as bytes and back: the messages carry bytes.
  template <class T>
  static std::vector<std::byte> to_bytes(const std::vector<T>& records) {
    static_assert(std::is_trivially_copyable_v<T>, "records travel as bytes");
    std::vector<std::byte> bytes(records.size() * sizeof(T));
    if (!records.empty()) std::memcpy(bytes.data(), records.data(), bytes.size());
    return bytes;
  }
  template <class T>
  static std::vector<std::vector<std::byte>> to_bytes(const std::vector<std::vector<T>>& records) {
    std::vector<std::vector<std::byte>> bytes(records.size());
    for (std::size_t r = 0; r < records.size(); ++r) bytes[r] = to_bytes(records[r]);
    return bytes;
  }
  template <class T>
  static std::vector<std::vector<T>> from_bytes(const std::vector<std::vector<std::byte>>& bytes) {
    std::vector<std::vector<T>> records(bytes.size());
    for (std::size_t r = 0; r < bytes.size(); ++r) {
      records[r].resize(bytes[r].size() / sizeof(T));
      if (!records[r].empty()) std::memcpy(records[r].data(), bytes[r].data(), bytes[r].size());
    }
    return records;
  }

  Communicator(int handle, int rank, int size) : handle_(handle), rank_(rank), size_(size) {}

  int handle_ = -1;  ///< the MPI communicator's Fortran handle (MPI_Comm_c2f), -1 when serial
  int rank_ = 0;
  int size_ = 1;
};

/// MPI's lifetime in a process: MPI_Init at construction, MPI_Finalize at destruction (main() holds one).
/// Without PDAMP_MPI it does nothing and world() is the serial communicator.
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  /// All the processes of the run.
  Communicator world() const;
  /// Whether this build has MPI.
  static bool available();

 private:
  bool initialised_here_ = false;
};

}  // namespace pdamp
