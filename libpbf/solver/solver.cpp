// The PBF solver's public API, and one step of Algorithm 1 as kernel launches.
#include "pbf/solver.hpp"

#include <algorithm>
#include <numeric>
#include <utility>

#include "solver_impl.hpp"

namespace pbf {

// One step of Algorithm 1 (Macklin & Mueller 2013) from t_start to t_end, one line per step of it.
// update_velocity also commits the positions (line 23): vorticity and viscosity need only those.
void Solver::Impl::step(double step_dt, double t_start, double t_end, int step_in_frame) {
  set_dt(step_dt);
  const Solids solids = place_solids(t_end, step_in_frame);
  emit(t_start);
  launch(n_bound, kernels->predict_positions(params_buffer, position, velocity, predicted, solids));  // lines 1-4
  build_neighbor_grid();                                                                              // lines 5-7
  surface_tension(solids);                                                                            // Akinci 2013
  const DensitySolve solve = solve_density(solids);                                                   // lines 8-19
  launch(n_bound, kernels->update_velocity(params_buffer, position, predicted, velocity));            // lines 21, 23
  vorticity_and_viscosity(solids);                                                                    // line 22
  whitewater(solids);                                                                                 // Ihmsen 2012
  count_step(solve);
}

// Line 22: vorticity confinement and XSPH viscosity (with the colliders' friction), into
// velocity_smoothed, which then becomes the velocity. Skipped when all three are off.
void Solver::Impl::vorticity_and_viscosity(const Solids& solids) {
  if (params.vorticity <= 0 && params.viscosity <= 0 && !colliders_grip) return;
  if (params.vorticity > 0)
    launch(n_bound, kernels->compute_vorticity(params_buffer, position, velocity, neighbor_header, neighbors, density,
                                               vorticity()));
  launch(n_bound, kernels->apply_vorticity_and_viscosity(params_buffer, position, velocity, vorticity(), neighbor_header,
                                                         neighbors, density, velocity_smoothed(), solids));
  std::swap(velocity, velocity_smoothed());
}

// Surface tension and adhesion (kernels/surface_tension.cl), an external force on the prediction
// like gravity, but needing the neighbors: after the grid, before the solve. The normals go to
// `delta` and the new prediction to `previous`, both free until the solve.
void Solver::Impl::surface_tension(const Solids& solids) {
  if (params.cohesion <= 0) return;
  launch(n_bound, kernels->compute_surface_normals(params_buffer, predicted, neighbor_header, neighbors, delta(), solids));
  launch(n_bound, kernels->apply_surface_tension(params_buffer, predicted, neighbor_header, neighbors, delta(), velocity,
                                                 previous(), solids));
  std::swap(predicted, previous());
}

void Solver::Impl::count_step(const DensitySolve& solve) {
  ++steps;
  frame_stats.iterations += solve.iterations;
  frame_stats.max_iterations = std::max(frame_stats.max_iterations, solve.iterations);
  frame_stats.max_density_error = std::max(frame_stats.max_density_error, solve.error);
}

Solver::Solver(const Scene& scene, ClContext& cl) : impl_(std::make_unique<Impl>(scene, cl)) {
  Impl& s = *impl_;
  const LatticeFill fill = fill_lattice_for_device(scene, cl.info());
  s.n = s.n_bound = static_cast<std::uint32_t>(fill.positions.size());
  s.plans = plan_emitters(scene);
  s.emitted.assign(s.plans.size(), 0);
  const std::uint64_t capacity = device_capacity(scene, s.plans, s.n, cl.info());
  s.capacity = static_cast<std::uint32_t>(capacity);
  s.constants = derive_constants(scene);
  s.params = make_params(scene, s.constants, s.n);
  s.frame_dt = 1.0 / scene.output.fps;
  s.max_substeps = substep_limit(scene);
  // CPUs (PoCL) amortise per-group overhead over larger groups; GPUs like 64-256. A power of
  // two: the error reduction halves it.
  s.work_group = cl.info().is_gpu ? 128 : 256;
  while (s.work_group > cl.info().max_work_group) s.work_group /= 2;
  if (cl.info().is_gpu) {
    s.params.neighbor_stride_i = 1;
    s.params.neighbor_stride_k = s.capacity;
  }
  try {
    s.allocate();
    s.allocate_whitewater();
    s.work_group = work_group_for(s.kernels->sizing_work_group(), cl.device(), s.work_group);
    s.upload_emitters_and_sinks();
    s.upload_initial_particles(fill);
    s.compute_initial_density();
    if (s.num_sinks > 0) s.n = s.n_bound = s.params.num_particles = s.read_live_count();  // fluid a sink holds at t = 0
  } catch (const cl::Error& e) {
    throw_device_error(e, "allocating the solver's device buffers");
  }
}

Solver::~Solver() = default;

// The frame's substeps; when a neighbor list overflowed, the lists grow and the frame is redone
// from its start, so no list is ever truncated in the result.
void Solver::advance_frame() {
  Impl& s = *impl_;
  try {
    s.check_frame_injections();
    const int substeps = s.choose_substeps();
    const Impl::FrameStart start = s.keep_frame_start();
    s.keep_whitewater_frame_start();
    for (;;) {
      s.run_frame(substeps);
      const std::uint32_t overflow = s.read_overflow();
      if (overflow == 0) break;
      s.overflow_seen += overflow;
      s.params.num_particles = start.n;  // grow_neighbor_lists writes the whole parameter block
      s.grow_neighbor_lists();
      s.return_to_frame_start(start);
      s.return_whitewater_to_frame_start();
    }
    // The live count. Only a sink removes particles, on the device: then it is read back, once
    // per frame (after the overflow counter's read the queue is idle). Without sinks it is the
    // host's own count of what was there and what the emitters added.
    const std::uint32_t live = s.num_sinks > 0 ? s.read_live_count() : s.n_bound;
    s.n = s.n_bound = s.params.num_particles = live;
    s.white.white_n = s.read_whitewater_count();
    ++s.frame;
    ++s.totals.frames;
    s.totals.steps += s.frame_stats.substeps;
    s.totals.iterations += s.frame_stats.iterations;
    s.totals.max_iterations = std::max<std::uint32_t>(s.totals.max_iterations, s.frame_stats.max_iterations);
    s.cl.queue().flush();
  } catch (const cl::Error& e) {
    throw_device_error(e, "running a frame's solver steps");
  }
}

const FrameSolveStats& Solver::last_frame_stats() const { return impl_->frame_stats; }
SolverTotals Solver::totals() const { return impl_->totals; }
std::uint32_t Solver::neighbor_capacity() const { return impl_->params.max_neighbors; }

ParticleFrame Solver::read_frame(int frame_index) {
  Impl& s = *impl_;
  const std::uint32_t n = s.n;
  ParticleFrame frame;
  frame.frame = frame_index;
  frame.time = time();
  try {
    s.read_frame_particles(n, frame);
    if (s.cl.profiling()) s.profile.collect();
  } catch (const cl::Error& e) {
    throw_device_error(e, "reading particles back");
  }
  frame.whitewater = read_whitewater(frame_index);
  return frame;
}

std::size_t Solver::num_particles() const { return impl_->n; }
std::size_t Solver::capacity() const { return impl_->capacity; }
std::uint64_t Solver::steps_taken() const { return impl_->steps; }
double Solver::time() const { return impl_->frame * impl_->frame_dt; }
const SolverConstants& Solver::constants() const { return impl_->constants; }
std::uint32_t Solver::neighbor_lists_grown() const { return impl_->overflow_seen; }
KernelProfile& Solver::profile() { return impl_->profile; }

SolverState Solver::save_state() {
  Impl& s = *impl_;
  SolverState state;
  state.steps = s.steps;
  state.next_id = s.next_id;
  state.emitted = s.emitted;
  try {
    s.read_particles(s.n, state);
    s.read_whitewater_state(state);
  } catch (const cl::Error& e) {
    throw_device_error(e, "reading the solver state");
  }
  return state;
}

void Solver::load_state(const SolverState& state, int frame) {
  Impl& s = *impl_;
  const std::size_t n = state.ids.size();
  if (n > s.capacity || state.positions.size() != 4 * n || state.velocities.size() != 4 * n ||
      state.densities.size() != n)
    throw InputError("checkpoint holds " + std::to_string(n) + " particles, the scene holds at most " +
                     std::to_string(s.capacity) + " (solver.max_particles)");
  if (state.emitted.size() != s.plans.size())
    throw InputError("checkpoint holds the progress of " + std::to_string(state.emitted.size()) +
                     " emitters, the scene has " + std::to_string(s.plans.size()));
  s.n = s.n_bound = static_cast<std::uint32_t>(n);
  try {
    s.write_particles(s.n, state);
    s.write_count(s.n);
    s.write_whitewater_state(state);
  } catch (const cl::Error& e) {
    throw_device_error(e, "restoring the solver state");
  }
  s.steps = state.steps;
  s.next_id = state.next_id;
  s.emitted = state.emitted;
  s.frame = frame;
}

}  // namespace pbf
