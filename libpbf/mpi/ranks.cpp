// The ranks of a run: MPI_COMM_WORLD's collectives where the build has MPI, one rank otherwise.
#include "pbf/ranks.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "pbf/errors.hpp"

#ifdef PBF_WITH_MPI
#include <mpi.h>
#endif

namespace pbf {

namespace {

// The launcher's own count of the job's processes, from its environment: Open MPI's mpirun,
// PMIx (srun --mpi=pmix, prterun) and PMI (MPICH, srun --mpi=pmi2). 0 when none started us.
int launched_ranks() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(name)) return std::atoi(v);
  // PMIx sets no size variable in every version; its rank says we were launched.
  if (std::getenv("PMIX_RANK")) return -1;
  return 0;
}

#ifdef PBF_WITH_MPI
bool joined = false;

// The ranks sharing this node's memory, and this one's place among them.
void find_node_ranks(int& local_rank, int& local_size) {
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  MPI_Comm_rank(node, &local_rank);
  MPI_Comm_size(node, &local_size);
  MPI_Comm_free(&node);
}

int count(std::size_t n) {
  if (n > static_cast<std::size_t>(2147483647)) throw std::runtime_error("an MPI message of over 2 GiB");
  return static_cast<int>(n);
}
#endif

}  // namespace

Ranks& Ranks::world() {
  static Ranks ranks;
  return ranks;
}

bool ranks_available() {
#ifdef PBF_WITH_MPI
  return true;
#else
  return false;
#endif
}

void start_ranks(int& argc, char**& argv) {
  const int launched = launched_ranks();
#ifdef PBF_WITH_MPI
  if (launched == 0 || launched == 1) return;  // a plain start (or a job of one): no MPI needed
  MPI_Init(&argc, &argv);
  joined = true;
  Ranks& w = Ranks::world();
  MPI_Comm_rank(MPI_COMM_WORLD, &w.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &w.size_);
  int local_size = 1;
  find_node_ranks(w.local_rank_, local_size);
  // PoCL's CPU device starts a thread per core in every process: the ranks on a node share its
  // cores instead, unless the user said otherwise.
  if (!std::getenv("POCL_MAX_PTHREAD_COUNT")) {
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    const std::string share = std::to_string(std::max(1u, cores / static_cast<unsigned>(local_size)));
    setenv("POCL_MAX_PTHREAD_COUNT", share.c_str(), 0);
  }
#else
  (void)argc;
  (void)argv;
  if (launched > 1 || launched < 0)
    throw InputError("started as " + (launched > 0 ? std::to_string(launched) : std::string("several")) +
                     " MPI ranks, but this pbf was built without MPI (install libopenmpi-dev and rebuild; "
                     "`pbf --version` says whether a build has it)");
#endif
}

void finish_ranks() {
#ifdef PBF_WITH_MPI
  if (joined) MPI_Finalize();
  joined = false;
#endif
}

#ifdef PBF_WITH_MPI

void Ranks::sum(std::vector<std::uint64_t>& values) const {
  if (parallel() && !values.empty())
    MPI_Allreduce(MPI_IN_PLACE, values.data(), count(values.size()), MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
}

void Ranks::max(std::vector<double>& values) const {
  if (parallel() && !values.empty())
    MPI_Allreduce(MPI_IN_PLACE, values.data(), count(values.size()), MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
}

void Ranks::broadcast(void* data, std::size_t bytes) const {
  if (parallel() && bytes > 0) MPI_Bcast(data, count(bytes), MPI_BYTE, 0, MPI_COMM_WORLD);
}

std::vector<std::uint64_t> Ranks::all_to_all(const std::vector<std::uint64_t>& counts) const {
  std::vector<std::uint64_t> got(counts.size());
  if (!parallel()) return counts;
  MPI_Alltoall(counts.data(), 1, MPI_UINT64_T, got.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD);
  return got;
}

void Ranks::all_to_all(const void* send, const std::vector<std::uint64_t>& send_first,
                       const std::vector<std::uint64_t>& send_count, void* recv,
                       const std::vector<std::uint64_t>& recv_count, std::size_t element_bytes) const {
  const auto n = static_cast<std::size_t>(size_);
  std::vector<int> sc(n), sd(n), rc(n), rd(n);
  std::size_t placed = 0;
  for (std::size_t r = 0; r < n; ++r) {
    sc[r] = count(send_count[r] * element_bytes);
    sd[r] = count(send_first[r] * element_bytes);
    rc[r] = count(recv_count[r] * element_bytes);
    rd[r] = count(placed);
    placed += recv_count[r] * element_bytes;
  }
  MPI_Alltoallv(send, sc.data(), sd.data(), MPI_BYTE, recv, rc.data(), rd.data(), MPI_BYTE, MPI_COMM_WORLD);
}

void Ranks::send_receive(const void* send, std::size_t send_bytes, int to, void* recv, std::size_t recv_bytes,
                         int from) const {
  MPI_Sendrecv(send, count(send_bytes), MPI_BYTE, to < 0 ? MPI_PROC_NULL : to, 0, recv, count(recv_bytes), MPI_BYTE,
               from < 0 ? MPI_PROC_NULL : from, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
}

void Ranks::gather(const void* data, std::size_t bytes, std::vector<unsigned char>& out) const {
  if (!parallel()) {
    out.assign(static_cast<const unsigned char*>(data), static_cast<const unsigned char*>(data) + bytes);
    return;
  }
  std::vector<std::uint64_t> sizes(static_cast<std::size_t>(size_));
  const std::uint64_t mine = bytes;
  MPI_Gather(&mine, 1, MPI_UINT64_T, sizes.data(), 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  std::vector<int> counts(sizes.size()), displacements(sizes.size());
  std::size_t total = 0;
  for (std::size_t r = 0; r < sizes.size(); ++r) {
    counts[r] = count(sizes[r]);
    displacements[r] = count(total);
    total += sizes[r];
  }
  if (root()) out.resize(total);
  MPI_Gatherv(data, count(bytes), MPI_BYTE, root() ? out.data() : nullptr, counts.data(), displacements.data(),
              MPI_BYTE, 0, MPI_COMM_WORLD);
}

void Ranks::scatter(const void* data, const std::vector<std::uint64_t>& bytes, std::vector<unsigned char>& out) const {
  const auto n = static_cast<std::size_t>(size_);
  std::vector<int> counts(n), displacements(n);
  std::size_t total = 0;
  for (std::size_t r = 0; r < n; ++r) {
    counts[r] = count(bytes[r]);
    displacements[r] = count(total);
    total += bytes[r];
  }
  out.resize(bytes[static_cast<std::size_t>(rank_)]);
  MPI_Scatterv(data, counts.data(), displacements.data(), MPI_BYTE, out.data(), count(out.size()), MPI_BYTE, 0,
               MPI_COMM_WORLD);
}

void Ranks::abort(int status) const {
  if (joined) MPI_Abort(MPI_COMM_WORLD, status);
  std::exit(status);
}

#else  // one rank: every collective is the identity

void Ranks::sum(std::vector<std::uint64_t>&) const {}
void Ranks::max(std::vector<double>&) const {}
void Ranks::broadcast(void*, std::size_t) const {}
std::vector<std::uint64_t> Ranks::all_to_all(const std::vector<std::uint64_t>& counts) const { return counts; }
void Ranks::all_to_all(const void* send, const std::vector<std::uint64_t>& send_first,
                       const std::vector<std::uint64_t>& send_count, void* recv, const std::vector<std::uint64_t>&,
                       std::size_t element_bytes) const {
  if (send_count[0] > 0)
    std::memcpy(recv, static_cast<const unsigned char*>(send) + send_first[0] * element_bytes,
                send_count[0] * element_bytes);
}
void Ranks::send_receive(const void*, std::size_t, int, void*, std::size_t, int) const {}
void Ranks::gather(const void* data, std::size_t bytes, std::vector<unsigned char>& out) const {
  out.assign(static_cast<const unsigned char*>(data), static_cast<const unsigned char*>(data) + bytes);
}
void Ranks::scatter(const void* data, const std::vector<std::uint64_t>& bytes, std::vector<unsigned char>& out) const {
  out.assign(static_cast<const unsigned char*>(data), static_cast<const unsigned char*>(data) + bytes[0]);
}
void Ranks::abort(int status) const { std::exit(status); }

#endif

void Ranks::send_command(int command) const {
  if (parallel() && root()) broadcast(&command, sizeof command);
}

int Ranks::receive_command() const {
  int command = 0;
  broadcast(&command, sizeof command);
  return command;
}

void Ranks::release_workers() {
  if (!parallel() || !root() || released_) return;
  released_ = true;
  send_command(0);
}

void Ranks::agree_on_stop() const {
  if (!parallel()) return;
  const bool mine = stop_flag_ && stop_flag_->load();
  if (sum(std::uint64_t{mine}) > 0 && stop_flag_) stop_flag_->store(true);
}

std::uint64_t Ranks::sum(std::uint64_t value) const {
  std::vector<std::uint64_t> v{value};
  sum(v);
  return v[0];
}

}  // namespace pbf
