// Whitewater (Ihmsen et al. 2012; kernels/whitewater.cl): the diffuse particles' buffers, their
// part of each step, and their state for frames and checkpoints.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "solver_impl.hpp"

namespace pbf {

namespace {

// The device's view of the scene's whitewater section. Fluid neighbors within h that separate
// spray, foam and bubbles: Ihmsen's 6 and 20 of a full neighborhood of about 33 at h = 2 spacings,
// scaled to the kernel's (4/3 pi (h/s)^3 - 1 neighbors in the rest lattice).
PbfWhitewater whitewater_settings(const Scene& scene, std::uint32_t capacity) {
  const WhitewaterSettings& w = scene.whitewater;
  const double ratio = scene.solver.kernel_radius / scene.solver.particle_spacing;
  const double full = 4.18879 * ratio * ratio * ratio - 1;
  PbfWhitewater d{};
  const auto potential = [](const WhitewaterSettings::Potential& p, float* out) {
    out[0] = static_cast<float>(p.min);
    out[1] = static_cast<float>(p.max);
    out[2] = static_cast<float>(p.rate);
  };
  potential(w.trapped_air, d.trapped_air);
  potential(w.wave_crest, d.wave_crest);
  d.speed[0] = static_cast<float>(w.min_speed);
  d.speed[1] = static_cast<float>(w.max_speed);
  d.lifetime = static_cast<float>(w.lifetime);
  d.drag = static_cast<float>(w.drag);
  d.buoyancy = static_cast<float>(w.buoyancy);
  d.bubble_drag = static_cast<float>(w.bubble_drag);
  d.emit_radius = static_cast<float>(0.5 * scene.solver.particle_spacing);
  d.spread = 0.1f;
  d.capacity = capacity;
  d.spray_below = static_cast<cl_uint>(std::max(1.0, std::round(full * 6 / 33)));
  d.bubble_above = static_cast<cl_uint>(std::max(2.0, std::round(full * 20 / 33)));
  return d;
}

}  // namespace

std::uint32_t whitewater_capacity(const Scene& scene, std::size_t fluid_capacity) {
  if (!scene.whitewater.enabled) return 0;
  return scene.whitewater.max_particles > 0 ? scene.whitewater.max_particles
                                            : static_cast<std::uint32_t>(2 * fluid_capacity);
}

void Solver::Impl::allocate_whitewater() {
  Whitewater& w = white;
  if (!scene.whitewater.enabled) return;
  w.capacity = whitewater_capacity(scene, capacity);
  w.settings = whitewater_settings(scene, w.capacity);
  w.settings_buffer = cl::Buffer(cl.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof(PbfWhitewater),
                                 &w.settings);
  w.state = buffer(4 * sizeof(cl_uint));
  w.frame_state = buffer(4 * sizeof(cl_uint));
  fill_zero(w.state, 4 * sizeof(cl_uint));
  for (cl::Buffer* b : {&w.position, &w.velocity, &w.position_next, &w.velocity_next, &w.frame_position,
                        &w.frame_velocity})
    *b = buffer(kFloat4 * w.capacity);
  for (cl::Buffer* b : {&w.ids, &w.ids_next, &w.frame_ids}) *b = buffer(sizeof(cl_uint) * w.capacity);
  w.emission = buffer(sizeof(cl_uint) * (capacity + 1));
  w.alive = buffer(sizeof(cl_uint) * (w.capacity + 1));
  w.emission_scan = std::make_unique<PrefixSum>(cl, capacity + 1);
  w.alive_scan = std::make_unique<PrefixSum>(cl, w.capacity + 1);
  w.kernels = std::make_unique<WhitewaterKernels>(cl.program());
}

// After the step: move what is there by the fluid it is in, keep what stays, then emit where the
// fluid traps air or breaks. Normals go to `delta`, free after the solve.
void Solver::Impl::whitewater(const Solids& solids) {
  Whitewater& w = white;
  if (!scene.whitewater.enabled) return;
  WhitewaterKernels& k = *w.kernels;
  KernelProfile* prof = cl.profiling() ? &profile : nullptr;
  const cl_uint alive_length = w.capacity + 1, emission_length = capacity + 1;
  const cl_uint step_seed = static_cast<cl_uint>(steps);

  launch(alive_length, k.advect_whitewater(params_buffer, w.settings_buffer, cell_start, position, velocity, w.state,
                                           w.position, w.velocity, w.ids, alive_length, w.alive, solids));
  w.alive_scan->enqueue(w.alive, prof);
  launch(w.capacity, k.compact_whitewater(w.state, w.alive, w.position, w.velocity, w.ids, w.position_next,
                                          w.velocity_next, w.ids_next));
  launch(1, k.set_whitewater_count(w.alive, alive_length, w.state));
  std::swap(w.position, w.position_next);
  std::swap(w.velocity, w.velocity_next);
  std::swap(w.ids, w.ids_next);

  launch(n_bound, kernels->compute_surface_normals(params_buffer, position, neighbor_header, neighbors, delta(), solids));
  launch(emission_length, k.whitewater_emission_counts(params_buffer, w.settings_buffer, position, velocity, ids,
                                                       neighbor_header, neighbors, delta(), step_seed, emission_length,
                                                       w.emission));
  w.emission_scan->enqueue(w.emission, prof);
  launch(n_bound, k.emit_whitewater(params_buffer, w.settings_buffer, position, velocity, ids, neighbor_header,
                                    w.emission, step_seed, w.state, w.position, w.velocity, w.ids));
  launch(1, k.finish_whitewater_emission(w.settings_buffer, w.emission, emission_length, w.state));
}

std::uint32_t Solver::Impl::read_whitewater_count() {
  if (!scene.whitewater.enabled) return 0;
  cl_uint count = 0;
  cl.queue().enqueueReadBuffer(white.state, CL_TRUE, 0, sizeof count, &count);
  return count;
}

// A frame redone after its neighbor lists grew starts from the same diffuse particles: the live
// ones and the state, copied on the device into the frame_* buffers and back.
void Solver::Impl::keep_whitewater_frame_start() { copy_whitewater_frame(true); }

void Solver::Impl::return_whitewater_to_frame_start() { copy_whitewater_frame(false); }

void Solver::Impl::copy_whitewater_frame(bool keep) {
  Whitewater& w = white;
  if (!scene.whitewater.enabled) return;
  const auto pair = [&](cl::Buffer& live, cl::Buffer& kept, std::size_t bytes) {
    keep ? copy(live, kept, bytes) : copy(kept, live, bytes);
  };
  pair(w.state, w.frame_state, 4 * sizeof(cl_uint));
  pair(w.position, w.frame_position, kFloat4 * w.white_n);
  pair(w.velocity, w.frame_velocity, kFloat4 * w.white_n);
  pair(w.ids, w.frame_ids, sizeof(cl_uint) * w.white_n);
}

void Solver::Impl::read_whitewater_state(SolverState& state) {
  Whitewater& w = white;
  if (!scene.whitewater.enabled) return;
  cl::CommandQueue& q = cl.queue();
  cl_uint head[4] = {0, 0, 0, 0};
  q.enqueueReadBuffer(w.state, CL_TRUE, 0, sizeof head, head);
  const std::uint32_t count = head[0];
  state.white_positions.resize(4 * count);
  state.white_velocities.resize(4 * count);
  state.white_ids.resize(count);
  if (count > 0) {
    q.enqueueReadBuffer(w.position, CL_FALSE, 0, kFloat4 * count, state.white_positions.data());
    q.enqueueReadBuffer(w.velocity, CL_FALSE, 0, kFloat4 * count, state.white_velocities.data());
    q.enqueueReadBuffer(w.ids, CL_FALSE, 0, sizeof(cl_uint) * count, state.white_ids.data());
  }
  q.finish();
  state.white_next_id = head[1];
  state.white_dropped = head[2];
}

void Solver::Impl::write_whitewater_state(const SolverState& state) {
  Whitewater& w = white;
  const std::size_t count = state.white_ids.size();
  if (!scene.whitewater.enabled) {
    if (count > 0)
      throw InputError("checkpoint holds " + std::to_string(count) + " whitewater particles, the scene has " +
                       "whitewater off");
    return;
  }
  if (count > w.capacity || state.white_positions.size() != 4 * count || state.white_velocities.size() != 4 * count)
    throw InputError("checkpoint holds " + std::to_string(count) + " whitewater particles, the scene holds at most " +
                     std::to_string(w.capacity) + " (whitewater.max_particles)");
  cl::CommandQueue& q = cl.queue();
  const cl_uint head[4] = {static_cast<cl_uint>(count), state.white_next_id, state.white_dropped, 0};
  q.enqueueWriteBuffer(w.state, CL_TRUE, 0, sizeof head, head);
  if (count > 0) {
    q.enqueueWriteBuffer(w.position, CL_FALSE, 0, kFloat4 * count, state.white_positions.data());
    q.enqueueWriteBuffer(w.velocity, CL_FALSE, 0, kFloat4 * count, state.white_velocities.data());
    q.enqueueWriteBuffer(w.ids, CL_FALSE, 0, sizeof(cl_uint) * count, state.white_ids.data());
  }
  q.finish();
  w.white_n = static_cast<std::uint32_t>(count);
}

WhitewaterFrame Solver::read_whitewater(int frame_index) {
  Impl& s = *impl_;
  WhitewaterFrame frame;
  frame.frame = frame_index;
  frame.time = time();
  if (!s.scene.whitewater.enabled) return frame;
  SolverState device_order;
  try {
    s.read_whitewater_state(device_order);
  } catch (const cl::Error& e) {
    throw_device_error(e, "reading whitewater back");
  }
  const std::vector<std::uint32_t>& id = device_order.white_ids;
  const std::size_t n = id.size();
  const std::vector<std::uint32_t> order = id_order(id);
  frame.positions.resize(3 * n);
  frame.velocities.resize(3 * n);
  frame.types.resize(n);
  frame.ages.resize(n);
  frame.ids.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t k = order[i];
    for (int a = 0; a < 3; ++a) {
      frame.positions[3 * i + a] = device_order.white_positions[4 * k + a];
      frame.velocities[3 * i + a] = device_order.white_velocities[4 * k + a];
    }
    frame.ages[i] = device_order.white_positions[4 * k + 3];
    frame.types[i] = static_cast<std::uint8_t>(device_order.white_velocities[4 * k + 3]);
    frame.ids[i] = id[k];
  }
  frame.dropped = device_order.white_dropped;
  return frame;
}

}  // namespace pbf
