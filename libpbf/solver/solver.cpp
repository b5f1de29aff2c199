// The PBF solver's public API, and one step of Algorithm 1 as kernel launches.
#include "pbf/solver.hpp"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <utility>

#include "pbf/errors.hpp"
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
  launch_owned(kernels->update_velocity(params_buffer, position, predicted, velocity));               // lines 21, 23
  vorticity_and_viscosity(solids);                                                                    // line 22
  whitewater(solids);                                                                                 // Ihmsen 2012
  if (ranks.parallel()) drop_halo();
  count_step(solve);
}

// Line 22: vorticity confinement and XSPH viscosity (with the colliders' friction), into
// velocity_smoothed, which then becomes the velocity. Skipped when all three are off.
void Solver::Impl::vorticity_and_viscosity(const Solids& solids) {
  if (params.vorticity <= 0 && params.viscosity <= 0 && !colliders_grip) return;
  exchange_halo({{&position, kFloat4}, {&velocity, kFloat4}});
  if (params.vorticity > 0) {
    launch_owned(kernels->compute_vorticity(params_buffer, position, velocity, neighbor_header, neighbors, density,
                                            vorticity()));
    exchange_halo({{&vorticity(), kFloat4}});
  }
  launch_owned(kernels->apply_vorticity_and_viscosity(params_buffer, position, velocity, vorticity(), neighbor_header,
                                                      neighbors, density, velocity_smoothed(), solids));
  std::swap(velocity, velocity_smoothed());
}

// Surface tension and adhesion (kernels/surface_tension.cl), an external force on the prediction
// like gravity, but needing the neighbors: after the grid, before the solve. The normals go to
// `delta` and the new prediction to `previous`, both free until the solve.
void Solver::Impl::surface_tension(const Solids& solids) {
  if (params.cohesion <= 0) return;
  launch_owned(kernels->compute_surface_normals(params_buffer, predicted, neighbor_header, neighbors, delta(), solids));
  exchange_halo({{&delta(), kFloat4}});
  launch_owned(kernels->apply_surface_tension(params_buffer, predicted, neighbor_header, neighbors, delta(), velocity,
                                              previous(), solids));
  std::swap(predicted, previous());
  exchange_halo({{&predicted, kFloat4}});
}

void Solver::Impl::count_step(const DensitySolve& solve) {
  ++steps;
  frame_stats.iterations += solve.iterations;
  frame_stats.max_iterations = std::max(frame_stats.max_iterations, solve.iterations);
  frame_stats.max_density_error = std::max(frame_stats.max_density_error, solve.error);
}

namespace {

// What rank 0 tells the other ranks to do (Solver::serve); each is one collective operation.
enum Command : int { kQuit = 0, kAdvanceFrame, kGatherState, kLoadState };

}  // namespace

template <class F>
void Solver::Impl::on_every_rank(F&& body) {
  if (!ranks.parallel()) return body();
  try {
    body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pbf: MPI rank %d: %s\n", ranks.rank(), e.what());
    std::fflush(stderr);
    ranks.abort(dynamic_cast<const InputError*>(&e) ? 2 : 1);
  }
}

Solver::Solver(const Scene& scene, ClContext& cl) : impl_(std::make_unique<Impl>(scene, cl)) {
  Impl& s = *impl_;
  const LatticeFill fill = fill_lattice_for_device(scene, cl.info());
  const auto filled = static_cast<std::uint64_t>(fill.positions.size());
  s.plans = plan_emitters(scene);
  s.emitted.assign(s.plans.size(), 0);
  s.max_particles =
      static_cast<std::uint32_t>(device_capacity(scene, s.plans, static_cast<std::uint32_t>(filled), cl.info()));
  // Across ranks each rank starts with an even share of the fill (the first grid build sends the
  // particles to their slabs) and buffers for a quarter more than an even share of the capacity.
  const auto size = static_cast<std::uint64_t>(s.ranks.size()), rank = static_cast<std::uint64_t>(s.ranks.rank());
  const auto fill_first = static_cast<std::uint32_t>(filled * rank / size);
  s.n = s.n_bound = static_cast<std::uint32_t>(filled * (rank + 1) / size) - fill_first;
  const std::uint64_t share = (5 * std::uint64_t{s.max_particles} + 4 * size - 1) / (4 * size);
  s.capacity = static_cast<std::uint32_t>(std::min<std::uint64_t>(s.max_particles, share));
  s.constants = derive_constants(scene);
  s.params = make_params(scene, s.constants, s.n);
  s.check_decomposition();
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
    s.allocate_decomposition();
    s.work_group = work_group_for(s.kernels->sizing_work_group(), cl.device(), s.work_group);
    s.upload_emitters_and_sinks();
    s.upload_initial_particles(fill, fill_first);
    s.compute_initial_density();
    if (s.num_sinks > 0) s.n = s.n_bound = s.params.num_particles = s.read_live_count();  // fluid a sink holds at t = 0
  } catch (const cl::Error& e) {
    throw_device_error(e, "allocating the solver's device buffers");
  }
  s.n_own = s.n;
  s.n_global = s.ranks.sum(std::uint64_t{s.n});
}

// Rank 0's solver lets the other ranks go when it is done.
Solver::~Solver() {
  if (impl_) impl_->ranks.release_workers();
}

void Solver::serve() {
  Impl& s = *impl_;
  for (;;) {
    switch (s.ranks.receive_command()) {
      case kQuit:
        return;
      case kAdvanceFrame:
        s.on_every_rank([&] { s.advance_frame(); });
        break;
      case kGatherState: {
        SolverState kept_by_rank_0;
        s.on_every_rank([&] { s.gather_state(kept_by_rank_0); });
        break;
      }
      case kLoadState:
        s.on_every_rank([&] { s.load_on_every_rank(nullptr); });
        break;
      default:
        s.ranks.abort(1);
    }
  }
}

// The frame's substeps; when a neighbor list overflowed, the lists grow and the frame is redone
// from its start, so no list is ever truncated in the result. Refused injections are refused by
// rank 0 before the others are told to go on.
void Solver::advance_frame() {
  Impl& s = *impl_;
  s.check_frame_injections();
  s.ranks.send_command(kAdvanceFrame);
  s.on_every_rank([&] { s.advance_frame(); });
}

void Solver::Impl::advance_frame() {
  try {
    const int substeps = choose_substeps();
    if (ranks.parallel() && ranks.root()) ensure_capacity(n + frame_injections());  // rank 0 injects them
    const FrameStart start = keep_frame_start();
    keep_whitewater_frame_start();
    for (;;) {
      run_frame(substeps);
      const std::uint32_t overflow = read_overflow();
      if (overflow == 0) break;
      overflow_seen += overflow;
      params.num_particles = start.n;  // grow_neighbor_lists writes the whole parameter block
      grow_neighbor_lists();
      return_to_frame_start(start);
      return_whitewater_to_frame_start();
    }
    // The live count. Only a sink removes particles, on the device: then it is read back, once
    // per frame (after the overflow counter's read the queue is idle). Without sinks it is the
    // host's own count of what was there and what the emitters added. Across ranks the host
    // knows each rank's count (distribute_particles).
    const std::uint32_t live = num_sinks > 0 && !ranks.parallel() ? read_live_count() : n_bound;
    n = n_bound = n_own = params.num_particles = live;
    n_global = ranks.sum(std::uint64_t{live});
    if (ranks.parallel()) {
      std::vector<double> busiest{static_cast<double>(live)};
      ranks.max(busiest);
      partition.imbalance = n_global > 0 ? busiest[0] * ranks.size() / static_cast<double>(n_global) : 1;
    }
    white.white_n = read_whitewater_count();
    ++frame;
    ++totals.frames;
    totals.steps += frame_stats.substeps;
    totals.iterations += frame_stats.iterations;
    totals.max_iterations = std::max<std::uint32_t>(totals.max_iterations, frame_stats.max_iterations);
    ranks.agree_on_stop();
    cl.queue().flush();
  } catch (const cl::Error& e) {
    throw_device_error(e, "running a frame's solver steps");
  }
}

const FrameSolveStats& Solver::last_frame_stats() const { return impl_->frame_stats; }
SolverTotals Solver::totals() const { return impl_->totals; }
std::uint32_t Solver::neighbor_capacity() const { return impl_->params.max_neighbors; }

ParticleFrame Solver::read_frame(int frame_index) {
  Impl& s = *impl_;
  ParticleFrame frame;
  frame.frame = frame_index;
  frame.time = time();
  try {
    if (s.ranks.parallel()) {
      SolverState all;
      s.ranks.send_command(kGatherState);
      s.on_every_rank([&] { s.gather_state(all); });
      frame_from_state(all, frame);
    } else {
      s.read_frame_particles(s.n, frame);
    }
    if (s.cl.profiling()) s.profile.collect();
  } catch (const cl::Error& e) {
    throw_device_error(e, "reading particles back");
  }
  frame.whitewater = read_whitewater(frame_index);
  return frame;
}

std::size_t Solver::num_particles() const { return impl_->n_global; }
std::size_t Solver::capacity() const { return impl_->max_particles; }
std::uint64_t Solver::steps_taken() const { return impl_->steps; }
double Solver::time() const { return impl_->frame * impl_->frame_dt; }
const SolverConstants& Solver::constants() const { return impl_->constants; }
std::uint32_t Solver::neighbor_lists_grown() const { return impl_->overflow_seen; }
KernelProfile& Solver::profile() { return impl_->profile; }
PartitionStats Solver::partition() const {
  PartitionStats p = impl_->partition;
  if (impl_->ranks.parallel()) p.first_layer = impl_->first_layer;
  return p;
}

SolverState Solver::save_state() {
  Impl& s = *impl_;
  SolverState state;
  state.steps = s.steps;
  state.next_id = s.next_id;
  state.emitted = s.emitted;
  try {
    if (s.ranks.parallel()) {
      s.ranks.send_command(kGatherState);
      s.on_every_rank([&] { s.gather_state(state); });
    } else {
      s.read_particles(s.n, state);
    }
    s.read_whitewater_state(state);
  } catch (const cl::Error& e) {
    throw_device_error(e, "reading the solver state");
  }
  return state;
}

void Solver::load_state(const SolverState& state, int frame) {
  Impl& s = *impl_;
  const std::size_t n = state.ids.size();
  if (n > s.max_particles || state.positions.size() != 4 * n || state.velocities.size() != 4 * n ||
      state.densities.size() != n)
    throw InputError("checkpoint holds " + std::to_string(n) + " particles, the scene holds at most " +
                     std::to_string(s.max_particles) + " (solver.max_particles)");
  if (state.emitted.size() != s.plans.size())
    throw InputError("checkpoint holds the progress of " + std::to_string(state.emitted.size()) +
                     " emitters, the scene has " + std::to_string(s.plans.size()));
  s.frame = frame;
  s.steps = state.steps;
  s.next_id = state.next_id;
  s.emitted = state.emitted;
  s.ranks.send_command(kLoadState);
  s.on_every_rank([&] { s.load_on_every_rank(&state); });
}

// Every rank takes an even share of the state's particles, in their order (the first step sends
// them to their slabs, whatever the number of ranks that wrote it); the counters come to every rank.
void Solver::Impl::load_on_every_rank(const SolverState* state) {
  std::uint64_t header[4] = {steps, next_id, static_cast<std::uint64_t>(frame), state ? state->ids.size() : 0};
  ranks.broadcast(header, sizeof header);
  steps = header[0];
  next_id = static_cast<std::uint32_t>(header[1]);
  frame = static_cast<int>(header[2]);
  emitted.resize(plans.size());
  ranks.broadcast(emitted.data(), sizeof(std::uint64_t) * emitted.size());
  const SolverState share = share_of_state(state, header[3]);
  const SolverState& mine = ranks.parallel() ? share : *state;
  n = n_bound = n_own = static_cast<std::uint32_t>(mine.ids.size());
  n_low = n_high = 0;
  halo_held = false;
  n_global = header[3];
  try {
    ensure_capacity(n);
    write_particles(n, mine);
    if (!ranks.parallel()) write_whitewater_state(mine);
    write_count(n);
  } catch (const cl::Error& e) {
    throw_device_error(e, "restoring the solver state");
  }
}

}  // namespace pbf
