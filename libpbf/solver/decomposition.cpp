// One simulation across MPI ranks: slabs of the grid's z layers, the particles' migration to
// the rank whose slab holds them, halo layers, and the moving cuts that keep ranks equally busy.
//
// The grid numbers its cells x fastest and z slowest, so a slab of z layers is one run of cells
// and its particles one run of the sorted arrays. A rank holding its slab and one layer on each
// side sorts them exactly as one process sorts the whole fluid, restricted to those layers:
// its own particles' neighbor lists, and every sum over them, are the single process's.
#include <algorithm>
#include <chrono>
#include <cstring>
#include <numeric>
#include <string>

#include "pbf/errors.hpp"
#include "solver_impl.hpp"

namespace pbf {

namespace {

/// The cuts move when the busiest rank holds this much more than the mean (and the balanced
/// cuts would do better): the migration then costs little against the time they save.
constexpr double kImbalanceToMove = 1.05;

using Clock = std::chrono::steady_clock;

// Adds the wall time since `start` and the bytes sent to other ranks to the partition's account.
void count_exchange(PartitionStats& stats, Clock::time_point start, std::uint64_t bytes_to_others) {
  stats.exchange_seconds += std::chrono::duration<double>(Clock::now() - start).count();
  stats.bytes_sent += bytes_to_others;
  ++stats.exchanges;
}

}  // namespace

void Solver::Impl::allocate_decomposition() {
  const std::size_t layers = static_cast<std::size_t>(params.grid_dims[2]);
  layer_start = buffer(sizeof(cl_uint) * (layers + 2));
  layer_fill = buffer(sizeof(cl_uint) * (layers + 2));
  layer_host.assign(layers + 2, 0);
  // Until the first distribution moves them, equal slabs.
  const auto size = static_cast<std::size_t>(ranks.size());
  first_layer.resize(size + 1);
  for (std::size_t r = 0; r <= size; ++r) first_layer[r] = static_cast<std::uint32_t>(layers * r / size);
  partition.ranks = ranks.size();
}

// Each rank's slab holds at least one layer, and a halo layer is one rank's: more ranks than
// layers cannot be cut.
void check_ranks_fit(const Scene& scene, int ranks) {
  if (ranks <= 1) return;
  const auto layers = static_cast<std::uint32_t>(make_params(scene, derive_constants(scene), 0).grid_dims[2]);
  if (static_cast<std::uint32_t>(ranks) > layers)
    throw InputError("the run has " + std::to_string(ranks) + " MPI ranks, but the domain is only " +
                     std::to_string(layers) + " grid cells deep along z (the axis the ranks' slabs cut): run at "
                     "most " + std::to_string(layers) + " ranks");
  if (scene.whitewater.enabled)
    throw InputError("whitewater runs on one MPI rank only: run this scene without mpirun, or turn whitewater off");
}

void Solver::Impl::check_decomposition() const { check_ranks_fit(scene, ranks.size()); }

// Cuts that give each rank about the same number of particles (each at least one layer), from
// every rank's count per layer: the same numbers on every rank, so the same cuts. Returns
// whether they moved.
bool Solver::Impl::balance_cuts(const std::vector<std::uint64_t>& per_layer) {
  const auto size = static_cast<std::uint32_t>(ranks.size());
  const auto layers = static_cast<std::uint32_t>(per_layer.size());
  const std::uint64_t total = std::accumulate(per_layer.begin(), per_layer.end(), std::uint64_t{0});
  auto busiest = [&](const std::vector<std::uint32_t>& cuts) {
    std::uint64_t most = 0;
    for (std::uint32_t r = 0; r < size; ++r)
      most = std::max(most, std::accumulate(per_layer.begin() + cuts[r], per_layer.begin() + cuts[r + 1],
                                            std::uint64_t{0}));
    return most;
  };
  const double mean = static_cast<double>(total) / size;
  if (total == 0 || busiest(first_layer) <= kImbalanceToMove * mean) return false;
  std::vector<std::uint32_t> cuts(size + 1, 0);
  cuts[size] = layers;
  std::uint64_t below = 0;  // particles in layers [0, z)
  std::uint32_t z = 0;
  for (std::uint32_t r = 1; r < size; ++r) {
    // The cut nearest the r-th share, at least a layer past the last one, leaving a layer for
    // each rank still to come.
    const double target = static_cast<double>(total) * r / size;
    while (z < cuts[r - 1] + 1) below += per_layer[z++];
    while (z < layers - (size - r) && static_cast<double>(below) + 0.5 * static_cast<double>(per_layer[z]) < target)
      below += per_layer[z++];
    cuts[r] = z;
  }
  if (cuts == first_layer || busiest(cuts) >= busiest(first_layer)) return false;
  first_layer = cuts;
  ++partition.rebalances;
  return true;
}

// Sends every particle this rank holds (its own, and any an emitter or a checkpoint put here) to
// each rank whose slab or halo layers hold its predicted position, and takes in what the others
// send; what stays here stays on the device. Particles inside a sink leave the run here. On
// return the arrays hold, in no particular order, the particles of this rank's slab and of one
// layer on each side; the grid's sort orders them.
void Solver::Impl::distribute_particles() {
  const auto layers = static_cast<std::uint32_t>(params.grid_dims[2]);
  const auto size = static_cast<std::size_t>(ranks.size());
  const auto me = static_cast<std::size_t>(ranks.rank());
  cl::CommandQueue& q = cl.queue();
  q.finish();  // the step's kernels so far: what follows is the exchange's own time
  const auto started = Clock::now();

  // This rank's particles by layer (the last bucket: sunk).
  fill_zero(layer_start, sizeof(cl_uint) * (layers + 2));
  launch(n_bound, kernels->count_particles_per_layer(params_buffer, predicted, sinks, static_cast<cl_uint>(num_sinks),
                                                     particle_cell, layer_start));
  q.enqueueReadBuffer(layer_start, CL_TRUE, 0, sizeof(cl_uint) * (layers + 1), layer_host.data());
  std::vector<std::uint64_t> per_layer(layer_host.begin(), layer_host.begin() + layers);
  ranks.sum(per_layer);
  layer_count = per_layer;
  balance_cuts(per_layer);

  // Group them by layer: the counting sort's scatter and reorder, over layers instead of cells.
  std::vector<cl_uint> start(layers + 2, 0);
  for (std::uint32_t z = 0; z <= layers; ++z) start[z + 1] = start[z] + layer_host[z];
  q.enqueueWriteBuffer(layer_start, CL_TRUE, 0, sizeof(cl_uint) * (layers + 2), start.data());
  fill_zero(layer_fill, sizeof(cl_uint) * (layers + 2));
  launch(n_bound,
         kernels->scatter_particles_to_cells(params_buffer, particle_cell, layer_start, layer_fill, sorted_index));
  reorder_particles();

  // Rank r takes the layers of its slab and one on each side: one run of the grouped particles.
  // This rank's own run stays on the device; only the runs for the others (their halo layers
  // and the particles that crossed into their slabs) go through the host.
  std::vector<std::uint64_t> run_first(size), send_first(size), send_count(size);
  std::uint64_t packed = 0;
  for (std::size_t r = 0; r < size; ++r) {
    const std::uint32_t lo = first_layer[r] > 0 ? first_layer[r] - 1 : 0;
    const std::uint32_t hi = std::min(first_layer[r + 1] + 1, layers);
    run_first[r] = start[lo];
    send_count[r] = start[hi] - start[lo];
  }
  const std::uint64_t kept = send_count[me];
  send_count[me] = 0;
  for (std::size_t r = 0; r < size; ++r) {
    send_first[r] = packed;
    packed += send_count[r];
  }
  const std::array<MovingArray, 4> moving = moving_arrays();
  for (std::size_t k = 0; k < moving.size(); ++k) {
    const std::size_t b = moving[k].bytes_per_particle;
    outgoing[k].resize(b * packed);
    for (std::size_t r = 0; r < size; ++r)
      if (send_count[r] > 0)
        q.enqueueReadBuffer(*moving[k].array, CL_FALSE, b * run_first[r], b * send_count[r],
                            &outgoing[k][b * send_first[r]]);
  }
  q.finish();
  const std::vector<std::uint64_t> recv_count = ranks.all_to_all(send_count);
  const std::uint64_t received = std::accumulate(recv_count.begin(), recv_count.end(), std::uint64_t{0});
  ensure_capacity(kept + received);  // keeps the grouped arrays
  // [this rank's own run | what the others sent], into the reorder targets.
  for (std::size_t k = 0; k < moving.size(); ++k) {
    const MovingArray& m = moving[k];
    const std::size_t b = m.bytes_per_particle;
    incoming[k].resize(b * received);
    ranks.all_to_all(outgoing[k].data(), send_first, send_count, incoming[k].data(), recv_count, b);
    copy_range(*m.array, *m.next, b, static_cast<std::uint32_t>(run_first[me]), static_cast<std::uint32_t>(kept));
    if (received > 0) q.enqueueWriteBuffer(*m.next, CL_FALSE, b * kept, b * received, incoming[k].data());
  }
  swap_in_next_arrays();
  const auto count = static_cast<cl_uint>(kept + received);
  n_bound = count;
  write_count(count);  // blocking: the writes above are done too

  const std::uint32_t z0 = first_layer[me], z1 = first_layer[me + 1];
  n_low = z0 > 0 ? static_cast<std::uint32_t>(per_layer[z0 - 1]) : 0;
  n_high = z1 < layers ? static_cast<std::uint32_t>(per_layer[z1]) : 0;
  n_own = count - n_low - n_high;
  halo_held = true;
  count_exchange(partition, started, packed * (3 * kFloat4 + sizeof(cl_uint)));
}

// Refreshes the halo layers of `arrays` from their owners, after a kernel changed them on the
// owners: the first layer of this rank's slab goes down to rank - 1, whose halo above it is,
// the last layer up to rank + 1. Both sides hold those particles in the same order.
void Solver::Impl::exchange_halo(std::initializer_list<HaloArray> arrays) {
  if (!halo_held) return;  // one rank, or rank 0 alone before the first distribution
  const auto layers = static_cast<std::uint32_t>(params.grid_dims[2]);
  const int me = ranks.rank();
  const std::uint32_t z0 = first_layer[static_cast<std::size_t>(me)];
  const std::uint32_t z1 = first_layer[static_cast<std::size_t>(me) + 1];
  const int below = me > 0 ? me - 1 : -1, above = z1 < layers ? me + 1 : -1;
  const auto first_own = static_cast<std::uint32_t>(below >= 0 ? layer_count[z0] : 0);
  const auto last_own = static_cast<std::uint32_t>(above >= 0 ? layer_count[z1 - 1] : 0);
  cl::CommandQueue& q = cl.queue();
  q.finish();
  const auto started = Clock::now();
  std::size_t per_particle = 0;
  for (const HaloArray& a : arrays) per_particle += a.bytes_per_particle;
  halo_out_low.resize(per_particle * first_own);
  halo_out_high.resize(per_particle * last_own);
  halo_in_low.resize(per_particle * n_low);
  halo_in_high.resize(per_particle * n_high);
  std::size_t at_low = 0, at_high = 0;
  for (const HaloArray& a : arrays) {
    const std::size_t b = a.bytes_per_particle;
    if (first_own > 0) q.enqueueReadBuffer(*a.buffer, CL_FALSE, b * n_low, b * first_own, &halo_out_low[at_low]);
    if (last_own > 0)
      q.enqueueReadBuffer(*a.buffer, CL_FALSE, b * (n_low + n_own - last_own), b * last_own, &halo_out_high[at_high]);
    at_low += b * first_own;
    at_high += b * last_own;
  }
  q.finish();
  ranks.send_receive(halo_out_low.data(), halo_out_low.size(), below, halo_in_high.data(), halo_in_high.size(), above);
  ranks.send_receive(halo_out_high.data(), halo_out_high.size(), above, halo_in_low.data(), halo_in_low.size(), below);
  at_low = at_high = 0;
  for (const HaloArray& a : arrays) {
    const std::size_t b = a.bytes_per_particle;
    if (n_low > 0) q.enqueueWriteBuffer(*a.buffer, CL_FALSE, 0, b * n_low, &halo_in_low[at_low]);
    if (n_high > 0) q.enqueueWriteBuffer(*a.buffer, CL_FALSE, b * (n_low + n_own), b * n_high, &halo_in_high[at_high]);
    at_low += b * n_low;
    at_high += b * n_high;
  }
  q.finish();
  count_exchange(partition, started, halo_out_low.size() + halo_out_high.size());
}

// Keeps this rank's own particles only, moved to the front of the arrays, as between steps.
void Solver::Impl::drop_halo() {
  if (n_low > 0) {
    for (const MovingArray& m : moving_arrays()) copy_range(*m.array, *m.next, m.bytes_per_particle, n_low, n_own);
    copy_range(density, lambda, sizeof(float), n_low, n_own);
    swap_in_next_arrays();
    std::swap(density, lambda);
  }
  n = n_bound = n_own;
  n_low = n_high = 0;
  halo_held = false;
  write_count(n);
}

// Every rank's particles (in their device order) on rank 0, one rank after the other: the
// slabs rise with the rank, so this is the order one process holds them in.
void Solver::Impl::gather_state(SolverState& state) {
  SolverState mine;
  read_particles(n, mine);
  auto gather = [&](const auto& local, auto& all) {
    std::vector<unsigned char> bytes;
    ranks.gather(local.data(), sizeof(local[0]) * local.size(), bytes);
    all.resize(bytes.size() / sizeof(local[0]));
    if (!bytes.empty()) std::memcpy(all.data(), bytes.data(), bytes.size());
  };
  gather(mine.positions, state.positions);
  gather(mine.velocities, state.velocities);
  gather(mine.densities, state.densities);
  gather(mine.ids, state.ids);
}

// This rank's even share (by order) of rank 0's `state` of `count` particles (`state`: rank 0's
// only): rank r takes particles [count r / size, count (r + 1) / size).
SolverState Solver::Impl::share_of_state(const SolverState* state, std::uint64_t count) {
  SolverState share;
  if (!ranks.parallel()) return share;
  const auto size = static_cast<std::uint64_t>(ranks.size());
  std::vector<std::uint64_t> particles(size);
  for (std::uint64_t r = 0; r < size; ++r) particles[r] = count * (r + 1) / size - count * r / size;
  auto scatter = [&](const auto* all, auto& mine, std::size_t per_particle) {
    std::vector<std::uint64_t> bytes(size);
    for (std::uint64_t r = 0; r < size; ++r) bytes[r] = particles[r] * per_particle;
    std::vector<unsigned char> piece;
    ranks.scatter(all, bytes, piece);
    mine.resize(piece.size() / sizeof(mine[0]));
    if (!piece.empty()) std::memcpy(mine.data(), piece.data(), piece.size());
  };
  scatter(state ? state->positions.data() : nullptr, share.positions, kFloat4);
  scatter(state ? state->velocities.data() : nullptr, share.velocities, kFloat4);
  scatter(state ? state->densities.data() : nullptr, share.densities, sizeof(float));
  scatter(state ? state->ids.data() : nullptr, share.ids, sizeof(cl_uint));
  return share;
}

}  // namespace pbf
