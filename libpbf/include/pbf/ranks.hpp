#pragma once
/// @file ranks.hpp
/// @brief The MPI ranks one run spans (libpbf/mpi): one rank unless pbf was started by mpirun or
/// srun in a build with MPI. Every collective here is a no-op on one rank, so the solver calls
/// them unconditionally where the algorithm needs a global value.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pbf {

class Ranks {
 public:
  /// The run's ranks (MPI_COMM_WORLD), after start_ranks().
  static Ranks& world();

  int rank() const { return rank_; }
  int size() const { return size_; }
  int local_rank() const { return local_rank_; }
  bool parallel() const { return size_ > 1; }
  bool root() const { return rank_ == 0; }

  /// Element-wise sums and maxima over every rank, in place (exact for integers; max is exact).
  void sum(std::vector<std::uint64_t>& values) const;
  void max(std::vector<double>& values) const;
  std::uint64_t sum(std::uint64_t value) const;
  /// `bytes` of `data` from rank 0 to every rank.
  void broadcast(void* data, std::size_t bytes) const;
  /// Every rank sends counts[r] to rank r and gets what each rank sent it.
  std::vector<std::uint64_t> all_to_all(const std::vector<std::uint64_t>& counts) const;
  /// Personalised exchange of elements of `element_bytes`: to rank r, send_count[r] elements
  /// from element send_first[r] of `send` (ranges may overlap); from rank r, recv_count[r]
  /// elements, placed one after the other in rank order into `recv`.
  void all_to_all(const void* send, const std::vector<std::uint64_t>& send_first,
                  const std::vector<std::uint64_t>& send_count, void* recv,
                  const std::vector<std::uint64_t>& recv_count, std::size_t element_bytes) const;
  /// Sends `send_bytes` to `to` while receiving `recv_bytes` from `from` (either may be -1: none).
  void send_receive(const void* send, std::size_t send_bytes, int to, void* recv, std::size_t recv_bytes,
                    int from) const;
  /// Every rank's `bytes` to rank 0, concatenated in rank order into `out` (rank 0 only; sized there).
  void gather(const void* data, std::size_t bytes, std::vector<unsigned char>& out) const;
  /// Rank 0's `data`, cut into consecutive pieces of bytes[r] (bytes: rank 0's, every rank's
  /// size), piece r to rank r's `out`.
  void scatter(const void* data, const std::vector<std::uint64_t>& bytes, std::vector<unsigned char>& out) const;
  /// Ends every rank at once with `status` (a rank that cannot go on must not leave others waiting).
  [[noreturn]] void abort(int status) const;

  /// Rank 0 tells the others what to do next (the solver's commands; 0: quit), and they wait for it.
  void send_command(int command) const;
  int receive_command() const;
  /// Rank 0's last command, once: the other ranks quit (where rank 0 ends without an error).
  void release_workers();

  /// A stop request (SIGTERM) on any rank stops every rank: `flag` is this rank's, which
  /// agree_on_stop sets where any rank's is set.
  void share_stop_flag(std::atomic<bool>* flag) { stop_flag_ = flag; }
  void agree_on_stop() const;

 private:
  friend void start_ranks(int& argc, char**& argv);
  friend void finish_ranks();
  int rank_ = 0, size_ = 1, local_rank_ = 0;
  bool released_ = false;
  std::atomic<bool>* stop_flag_ = nullptr;
};

/// Joins the MPI job pbf was started in (mpirun, srun: their environment says so); a plain start
/// stays one rank without touching MPI. Throws InputError when started as several ranks by a
/// build without MPI.
void start_ranks(int& argc, char**& argv);
/// MPI_Finalize, when start_ranks joined a job.
void finish_ranks();
/// Whether this build can run on several ranks.
bool ranks_available();

}  // namespace pbf
