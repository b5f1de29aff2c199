// The solver's device buffers: allocation, device-side copies, and the particle arrays to and from the host.
#include <algorithm>
#include <type_traits>

#include "solver_impl.hpp"

namespace pbf {

cl::Buffer Solver::Impl::buffer(std::size_t bytes) {
  return cl::Buffer(cl.context(), CL_MEM_READ_WRITE, std::max<std::size_t>(bytes, 4));
}

void Solver::Impl::allocate() {
  const std::size_t cells = params.num_cells + 2;  // + the end of the last cell, + the sinks' cell
  params_buffer = cl::Buffer(cl.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof(PbfParams), &params);
  counters = buffer(sizeof(PbfCounters));
  for (cl::Buffer* b : {&position, &velocity, &predicted, &position_next, &velocity_next, &predicted_next,
                        &frame_position, &frame_velocity, &delta, &vorticity, &velocity_smoothed, &boundary_gradient,
                        &previous})
    *b = buffer(kFloat4 * capacity);
  for (cl::Buffer* b : {&ids, &ids_next, &frame_ids, &density, &lambda, &particle_cell, &sorted_index, &neighbor_count})
    *b = buffer(sizeof(std::uint32_t) * capacity);
  allocate_neighbor_lists();
  cell_start = buffer(sizeof(std::uint32_t) * cells);
  cell_fill = buffer(sizeof(std::uint32_t) * cells);
  const std::size_t groups = (capacity + work_group - 1) / work_group;
  error_partials = buffer(sizeof(cl_float4) * groups);
  partials_host.resize(groups);
  prefix_sum = std::make_unique<PrefixSum>(cl, static_cast<std::uint32_t>(cells));
  fill_zero(counters, sizeof(PbfCounters));
  fill_zero(vorticity, kFloat4 * capacity);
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

void Solver::Impl::allocate_neighbor_lists() {
  neighbors = buffer(sizeof(std::uint32_t) * capacity * params.max_neighbors);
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

// The lattice fill, with ids 0..n-1 in fill order; densities follow from compute_initial_density.
void Solver::Impl::upload_initial_particles(const LatticeFill& fill) {
  SolverState initial;
  initial.positions.assign(4 * n, 0.0f);
  initial.velocities.assign(4 * n, 0.0f);
  initial.densities.assign(n, 0.0f);
  initial.ids.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      initial.positions[4 * i + a] = static_cast<float>(fill.positions[i][a]);
      initial.velocities[4 * i + a] = static_cast<float>(fill.velocities[i][a]);
    }
    initial.ids[i] = i;
  }
  next_id = n;
  write_particles(n, initial);
}

}  // namespace pbf
