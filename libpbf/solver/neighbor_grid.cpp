// The neighbor grid (counting sort into cells, neighbor lists) and the lists' growth when one overflows.
#include <string>
#include <utility>

#include "solver_impl.hpp"

namespace pbf {

// Line 6 of Algorithm 1, by counting sort: histogram -> prefix sum -> scatter -> canonical
// order inside cells -> reorder all particle arrays -> neighbor lists. Across ranks the
// particles first go to the rank whose slab holds them, with copies of the layers next to
// each slab (distribute_particles).
void Solver::Impl::build_neighbor_grid() {
  if (ranks.parallel()) {
    if (halo_held) drop_halo();  // a fixed iteration count's rebuild inside a step
    distribute_particles();
  }
  sort_particles_into_cells();
  if (ranks.parallel()) write_count(n_low + n_own);  // the kernels stop at the end of this rank's own
  find_neighbors();
}

// Particles inside a sink go to a cell past the last one and are left out of the reorder: the
// live count becomes cell_start[num_cells], copied on the device into the kernels' parameters.
// (Across ranks distribute_particles has already left them out.)
void Solver::Impl::sort_particles_into_cells() {
  const std::size_t cells = params.num_cells + 2;
  fill_zero(cell_start, sizeof(std::uint32_t) * cells);
  fill_zero(cell_fill, sizeof(std::uint32_t) * cells);
  launch(n_bound, kernels->count_particles_per_cell(params_buffer, predicted, sinks, static_cast<cl_uint>(num_sinks),
                                                    particle_cell, cell_start));
  prefix_sum->enqueue(cell_start, cl.profiling() ? &profile : nullptr);
  launch(n_bound, kernels->scatter_particles_to_cells(params_buffer, particle_cell, cell_start, cell_fill, sorted_index));
  if (num_sinks > 0 && !halo_held) copy_count(cell_start, sizeof(std::uint32_t) * params.num_cells);
  launch(params.num_cells, kernels->sort_cells_by_id(params_buffer, cell_start, ids, sorted_index));
  reorder_particles();
}

void Solver::Impl::find_neighbors() {
  launch_owned(kernels->find_neighbors(params_buffer, cell_start, predicted, neighbor_header, neighbors, counters));
}

// How many neighbors the frame's lists could not hold (0: none overflowed). Waits for the queue.
// Every rank's count: a frame is redone on all ranks or on none.
std::uint32_t Solver::Impl::read_overflow() {
  PbfCounters c{};
  cl.queue().enqueueReadBuffer(counters, CL_TRUE, 0, sizeof(PbfCounters), &c);
  return static_cast<std::uint32_t>(ranks.sum(std::uint64_t{c.neighbor_overflow}));
}

// Half as many slots again. Lists hold the same neighbors in the same order at any capacity
// that does not truncate, so a frame redone with more room gives the result an unbounded list
// would have: growing keeps runs reproducible.
void Solver::Impl::grow_neighbor_lists() {
  const std::uint32_t grown = (params.max_neighbors * 3 / 2 + 7) / 8 * 8;
  const std::uint64_t bytes = static_cast<std::uint64_t>(capacity) * grown * sizeof(cl_ushort);
  if (grown > PBF_MAX_NEIGHBORS || bytes > cl.info().max_allocation ||
      estimate_device_memory(scene, capacity, grown) > cl.info().global_memory * 9 / 10)
    throw DivergenceError("frame " + std::to_string(frame + 1) + ": particles have more than " +
                          std::to_string(params.max_neighbors) + " neighbors (the fluid is compressed far beyond " +
                          "rest density) and the lists cannot grow on " + cl.info().name +
                          ": use a smaller time step (solver.cfl) or a tighter solver.max_density_error");
  params.max_neighbors = grown;
  if (params.neighbor_stride_k == 1) params.neighbor_stride_i = grown;  // particle-major (CPUs)
  cl.queue().enqueueWriteBuffer(params_buffer, CL_TRUE, 0, sizeof(PbfParams), &params);
  allocate_neighbor_lists();
}

// The particles and counters at the frame's start, kept on the device (frame_*) and the host,
// so that a frame whose lists overflowed can be redone with longer lists.
Solver::Impl::FrameStart Solver::Impl::keep_frame_start() {
  copy(position, frame_position, kFloat4 * n);
  copy(velocity, frame_velocity, kFloat4 * n);
  copy(ids, frame_ids, sizeof(std::uint32_t) * n);
  return FrameStart{steps, n, next_id, emitted};
}

void Solver::Impl::return_to_frame_start(const FrameStart& start) {
  fill_zero(counters, sizeof(PbfCounters));
  copy(frame_position, position, kFloat4 * start.n);
  copy(frame_velocity, velocity, kFloat4 * start.n);
  copy(frame_ids, ids, sizeof(std::uint32_t) * start.n);
  steps = start.steps;
  n = n_bound = n_own = start.n;
  n_low = n_high = 0;
  halo_held = false;
  next_id = start.next_id;
  emitted = start.emitted;
}

}  // namespace pbf
