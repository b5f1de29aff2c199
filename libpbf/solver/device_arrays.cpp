// The solver's device buffers: allocation, device-side copies, and the particle arrays to and from the host.
#include <algorithm>
#include <numeric>
#include <type_traits>
#include <utility>

#include "solver_impl.hpp"

namespace pbf {

cl::Buffer Solver::Impl::buffer(std::size_t bytes) {
  return cl::Buffer(cl.context(), CL_MEM_READ_WRITE, std::max<std::size_t>(bytes, 4));
}

void Solver::Impl::allocate() {
  const std::size_t cells = params.num_cells + 2;  // + the end of the last cell, + the sinks' cell
  params_buffer = cl::Buffer(cl.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof(PbfParams), &params);
  counters = buffer(sizeof(PbfCounters));
  allocate_particle_arrays();
  cell_start = buffer(sizeof(std::uint32_t) * cells);
  cell_fill = buffer(sizeof(std::uint32_t) * cells);
  prefix_sum = std::make_unique<PrefixSum>(cl, static_cast<std::uint32_t>(cells));
  fill_zero(counters, sizeof(PbfCounters));
  fill_zero(density, sizeof(float) * capacity);
  const std::vector<float> grids = collider_distance_grids(scene);
  distance_grids = cl::Buffer(cl.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof(float) * grids.size(),
                              const_cast<float*>(grids.data()));
  const std::vector<PbfPose> rest = collider_poses(scene, 0.0);
  poses = cl::Buffer(cl.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof(PbfPose) * rest.size(),
                     const_cast<PbfPose*>(rest.data()));
  for (const Collider& c : scene.colliders) {
    colliders_move = colliders_move || c.animation.has_value();
    colliders_grip = colliders_grip || c.friction > 0;
  }
  live_count = buffer(sizeof(cl_uint));
  kernels = std::make_unique<SolverKernels>(cl.program());
}

// Every per-particle array, `capacity` long. The arrays that hold particles from one step (or
// frame) to the next come first: ensure_capacity keeps their contents.
std::vector<std::pair<cl::Buffer*, std::size_t>> Solver::Impl::particle_arrays(bool kept) {
  if (kept)  // predicted too: distribute_particles grows the arrays with its particles in them
    return {{&position, kFloat4},      {&velocity, kFloat4},       {&predicted, kFloat4},
            {&ids, sizeof(cl_uint)},   {&density, sizeof(float)},  {&frame_position, kFloat4},
            {&frame_velocity, kFloat4}, {&frame_ids, sizeof(cl_uint)}};
  return {{&position_next, kFloat4},      {&velocity_next, kFloat4},
          {&predicted_next, kFloat4},    {&boundary_gradient, kFloat4},  {&ids_next, sizeof(cl_uint)},
          {&lambda, sizeof(float)},      {&particle_cell, sizeof(cl_uint)}, {&sorted_index, sizeof(cl_uint)},
          {&neighbor_header, sizeof(cl_uint2)}};
}

void Solver::Impl::allocate_particle_arrays() {
  for (bool kept : {true, false})
    for (auto& [array, per_particle] : particle_arrays(kept)) *array = buffer(per_particle * capacity);
  allocate_neighbor_lists();
  const std::size_t groups = (capacity + work_group - 1) / work_group;
  error_partials = buffer(sizeof(cl_uint4) * groups);
  partials_host.resize(groups);
}

// Across ranks each rank's arrays hold its share of the fluid with room to spare; where the flow
// brings a rank more (or rank 0 takes a checkpoint's particles, or an emitter's), they grow, by a
// quarter more than asked, up to the scene's capacity. The particles the arrays hold between steps
// are kept; what a step recomputes is not.
void Solver::Impl::ensure_capacity(std::uint64_t particles) {
  if (particles <= capacity) return;
  if (particles > max_particles)
    throw DivergenceError("frame " + std::to_string(frame + 1) + ": MPI rank " + std::to_string(ranks.rank()) +
                          " would hold " + std::to_string(particles) + " particles with its halo, more than " +
                          "solver.max_particles (" + std::to_string(max_particles) + ")");
  const auto grown = static_cast<std::uint32_t>(std::min<std::uint64_t>(particles + particles / 4, max_particles));
  std::vector<cl::Buffer> old;
  for (auto& [array, per_particle] : particle_arrays(true)) old.push_back(*array);
  const std::uint32_t old_capacity = capacity;
  capacity = grown;
  allocate_particle_arrays();
  std::size_t k = 0;
  for (auto& [array, per_particle] : particle_arrays(true)) copy(old[k++], *array, per_particle * old_capacity);
  if (params.neighbor_stride_k != 1) {  // neighbor-major lists (GPUs): a slot's stride is the capacity
    params.neighbor_stride_k = capacity;
    cl.queue().enqueueWriteBuffer(params_buffer, CL_TRUE, 0, sizeof(PbfParams), &params);
  }
  cl.queue().finish();
}

void Solver::Impl::allocate_neighbor_lists() {
  neighbors = buffer(sizeof(cl_ushort) * capacity * params.max_neighbors);
}

void Solver::Impl::fill_zero(cl::Buffer& b, std::size_t bytes) {
  cl::Event event;
  cl.queue().enqueueFillBuffer(b, 0u, 0, bytes, nullptr, cl.profiling() ? &event : nullptr);
  if (cl.profiling()) profile.record("fill_buffer", event);
}

void Solver::Impl::copy(const cl::Buffer& from, cl::Buffer& to, std::size_t bytes) {
  if (bytes == 0) return;
  cl::Event event;
  cl.queue().enqueueCopyBuffer(from, to, 0, 0, bytes, nullptr, cl.profiling() ? &event : nullptr);
  if (cl.profiling()) profile.record("copy_buffer", event);
}

// Elements [first, first + count) of `from` to [0, count) of `to`, each `per_particle` bytes.
void Solver::Impl::copy_range(const cl::Buffer& from, cl::Buffer& to, std::size_t per_particle, std::uint32_t first,
                              std::uint32_t count) {
  if (count == 0) return;
  cl::Event event;
  cl.queue().enqueueCopyBuffer(from, to, per_particle * first, 0, per_particle * count, nullptr,
                               cl.profiling() ? &event : nullptr);
  if (cl.profiling()) profile.record("copy_buffer", event);
}

std::array<Solver::Impl::MovingArray, 4> Solver::Impl::moving_arrays() {
  return {{{&position, &position_next, kFloat4},
           {&velocity, &velocity_next, kFloat4},
           {&predicted, &predicted_next, kFloat4},
           {&ids, &ids_next, sizeof(cl_uint)}}};
}

void Solver::Impl::reorder_particles() {
  launch(n_bound, kernels->reorder_particles(params_buffer, sorted_index, position, velocity, predicted, ids,
                                             position_next, velocity_next, predicted_next, ids_next));
  swap_in_next_arrays();
}

void Solver::Impl::swap_in_next_arrays() {
  for (const MovingArray& m : moving_arrays()) std::swap(*m.array, *m.next);
}

// The device's live count (PbfParams.num_particles) from a uint in a device buffer, on the device.
void Solver::Impl::copy_count(const cl::Buffer& from, std::size_t offset) {
  cl::Event event;
  cl.queue().enqueueCopyBuffer(from, params_buffer, offset, offsetof(PbfParams, num_particles), sizeof(cl_uint),
                               nullptr, cl.profiling() ? &event : nullptr);
  if (cl.profiling()) profile.record("copy_count", event);
}

void Solver::Impl::write_count(std::uint32_t count) {
  params.num_particles = count;
  cl.queue().enqueueWriteBuffer(params_buffer, CL_TRUE, offsetof(PbfParams, num_particles), sizeof(cl_uint),
                                &params.num_particles);
}

// The live count, waiting for the queue.
std::uint32_t Solver::Impl::read_live_count() {
  cl_uint live = 0;
  cl.queue().enqueueReadBuffer(params_buffer, CL_TRUE, offsetof(PbfParams, num_particles), sizeof live, &live);
  return live;
}

// The one list of particle arrays that frames and checkpoints carry, for both directions:
// `Host` is SolverState to read into (sized here) or const SolverState to write from. Waits for
// the queue, so the host vectors are complete (or no longer read) on return.
template <class Host>
void Solver::Impl::copy_particles(std::uint32_t count, Host& host) {
  constexpr bool to_host = !std::is_const_v<Host>;
  cl::CommandQueue& q = cl.queue();
  auto array = [&](cl::Buffer& device, auto& values, std::size_t per_particle) {
    const std::size_t bytes = per_particle * count;
    if constexpr (to_host) {
      values.resize(bytes / sizeof(values[0]));
      if (count > 0) q.enqueueReadBuffer(device, CL_FALSE, 0, bytes, values.data());
    } else {
      if (count > 0) q.enqueueWriteBuffer(device, CL_FALSE, 0, bytes, values.data());
    }
  };
  array(position, host.positions, kFloat4);
  array(velocity, host.velocities, kFloat4);
  array(density, host.densities, sizeof(float));
  array(ids, host.ids, sizeof(std::uint32_t));
  q.finish();
}

void Solver::Impl::read_particles(std::uint32_t count, SolverState& host) { copy_particles(count, host); }

void Solver::Impl::write_particles(std::uint32_t count, const SolverState& host) { copy_particles(count, host); }

namespace {

constexpr std::uint32_t kChunk = 1u << 16;  // particles one host staging chunk holds

// Calls take(first, count, values) for consecutive chunks of the first `count` particles of a
// device array holding `per_particle` values of T each: the host stages one chunk at a time.
template <class T, class F>
void read_in_chunks(cl::CommandQueue& q, const cl::Buffer& device, std::uint32_t count, std::size_t per_particle,
                    F&& take) {
  std::vector<T> staging;
  for (std::uint32_t first = 0; first < count; first += kChunk) {
    const std::uint32_t m = std::min(kChunk, count - first);
    staging.resize(per_particle * m);
    q.enqueueReadBuffer(device, CL_TRUE, sizeof(T) * per_particle * first, sizeof(T) * staging.size(),
                        staging.data());
    take(first, m, staging.data());
  }
}

}  // namespace

std::vector<std::uint32_t> id_order(const std::vector<std::uint32_t>& ids) {
  std::vector<std::uint32_t> order(ids.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return ids[a] < ids[b]; });
  return order;
}

// The frame's particles in id order (id_order). Each array comes back in chunks that go straight to their places, so a
// large frame's read-back costs the host little more than the frame itself.
void Solver::Impl::read_frame_particles(std::uint32_t count, ParticleFrame& frame) {
  cl::CommandQueue& q = cl.queue();
  std::vector<std::uint32_t> rank(count);  // device index -> place in id order
  {
    std::vector<std::uint32_t> id(count);
    if (count > 0) q.enqueueReadBuffer(ids, CL_TRUE, 0, sizeof(std::uint32_t) * count, id.data());
    const std::vector<std::uint32_t> order = id_order(id);
    frame.ids.resize(count);
    for (std::uint32_t i = 0; i < count; ++i) {
      rank[order[i]] = i;
      frame.ids[i] = id[order[i]];
    }
  }
  auto xyz = [&](const cl::Buffer& device, std::vector<float>& out) {
    out.resize(3 * static_cast<std::size_t>(count));
    read_in_chunks<float>(q, device, count, 4, [&](std::uint32_t first, std::uint32_t m, const float* v) {
      for (std::uint32_t k = 0; k < m; ++k)
        for (int a = 0; a < 3; ++a) out[3 * static_cast<std::size_t>(rank[first + k]) + a] = v[4 * k + a];
    });
  };
  xyz(position, frame.positions);
  xyz(velocity, frame.velocities);
  frame.densities.resize(count);
  read_in_chunks<float>(q, density, count, 1, [&](std::uint32_t first, std::uint32_t m, const float* v) {
    for (std::uint32_t k = 0; k < m; ++k) frame.densities[rank[first + k]] = v[k];
  });
}

// The frame from particles already on the host (every rank's, gathered), in id order as
// read_frame_particles gives them.
void frame_from_state(const SolverState& state, ParticleFrame& frame) {
  const std::vector<std::uint32_t> order = id_order(state.ids);
  const std::size_t count = order.size();
  frame.ids.resize(count);
  frame.positions.resize(3 * count);
  frame.velocities.resize(3 * count);
  frame.densities.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t from = order[i];
    frame.ids[i] = state.ids[from];
    for (std::size_t a = 0; a < 3; ++a) {
      frame.positions[3 * i + a] = state.positions[4 * from + a];
      frame.velocities[3 * i + a] = state.velocities[4 * from + a];
    }
    frame.densities[i] = state.densities[from];
  }
}

// The lattice fill, with ids 0..n-1 in fill order, in chunks; densities (zero since allocate)
// follow from compute_initial_density.
// Across ranks each rank takes the fill's particles [fill_first, fill_first + n), its even share
// by fill order: the first grid build sends each to the rank whose slab holds it.
void Solver::Impl::upload_initial_particles(const LatticeFill& fill, std::uint32_t fill_first) {
  cl::CommandQueue& q = cl.queue();
  next_id = static_cast<std::uint32_t>(fill.positions.size());  // on every rank
  std::vector<float> positions, velocities;
  std::vector<std::uint32_t> id;
  for (std::uint32_t first = 0; first < n; first += kChunk) {
    const std::uint32_t m = std::min(kChunk, n - first);
    positions.assign(4 * static_cast<std::size_t>(m), 0.0f);
    velocities.assign(4 * static_cast<std::size_t>(m), 0.0f);
    id.resize(m);
    for (std::uint32_t k = 0; k < m; ++k) {
      const std::size_t from = static_cast<std::size_t>(fill_first) + first + k;
      for (int a = 0; a < 3; ++a) {
        positions[4 * k + a] = static_cast<float>(fill.positions[from][a]);
        velocities[4 * k + a] = static_cast<float>(fill.velocities[from][a]);
      }
      id[k] = static_cast<std::uint32_t>(from);
    }
    q.enqueueWriteBuffer(position, CL_TRUE, kFloat4 * first, kFloat4 * m, positions.data());
    q.enqueueWriteBuffer(velocity, CL_TRUE, kFloat4 * first, kFloat4 * m, velocities.data());
    q.enqueueWriteBuffer(ids, CL_TRUE, sizeof(std::uint32_t) * first, sizeof(std::uint32_t) * m, id.data());
  }
}

}  // namespace pbf
