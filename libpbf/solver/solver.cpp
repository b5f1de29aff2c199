// The PBF solver: device buffers, the neighbor grid and the step of Algorithm 1 as kernel launches.
#include "pbf/solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>

#include "pbf/emission.hpp"
#include "pbf/lattice.hpp"
#include "pbf/prefix_sum.hpp"

namespace pbf {

namespace {

constexpr std::size_t kFloat4 = 4 * sizeof(float);
/// The adaptive solve also stops only when no particle is compressed more than this many times
/// solver.max_density_error (docs: README, The solver).
constexpr double kPeakErrorFactor = 5;
/// A fixed iteration count rebuilds the neighbor lists after every this many iterations (every 8
/// left a 20-layer pool at dt = 1/60 s and 16 iterations erupting; every 2 or 4 held it).
constexpr int kIterationsPerNeighborGrid = 4;

cl_float4 to_float4(const Vec3& v) {
  return cl_float4{{static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]), 0.0f}};
}

}  // namespace

struct Solver::Impl {
  Scene scene;
  ClContext& cl;
  SolverConstants constants;
  PbfParams params{};
  // The particle count: `n` is exact between frames (read back once per frame); inside a frame
  // the device holds the live count in params_buffer's num_particles, and the host launches
  // over `n_bound` >= it (n plus what the emitters injected since). Buffers hold `capacity`.
  std::uint32_t n = 0, n_bound = 0, capacity = 0;
  std::vector<EmitterPlan> plans;
  std::vector<std::uint64_t> emitted;  // batches injected per emitter
  std::vector<std::uint32_t> first_point;  // each plan's first point in emitter_points
  std::uint32_t next_id = 0;           // ids are never reused: sunk particles' ids stay retired
  std::uint32_t num_sinks = 0;
  std::uint64_t steps = 0;
  int frame = 0;       // frames advanced: simulated time = frame / fps
  double frame_dt = 0;  // 1 / fps; a step is frame_dt / substeps
  std::size_t work_group = 64;
  KernelProfile profile;
  std::uint32_t overflow_seen = 0;
  FrameSolveStats frame_stats;  // of the frame advanced last
  SolverTotals totals;

  // Particle arrays, in cell order after each grid build; *_next are the reorder targets.
  cl::Buffer params_buffer, counters;
  cl::Buffer position, velocity, predicted, ids;
  cl::Buffer position_next, velocity_next, predicted_next, ids_next;
  cl::Buffer frame_position, frame_velocity, frame_ids;  // the frame's start, to redo it after growing lists
  cl::Buffer delta, vorticity, velocity_smoothed, density, lambda;
  cl::Buffer previous;  // the iterate before the last, for Chebyshev acceleration
  cl::Buffer particle_cell, sorted_index, neighbor_count, neighbors;
  cl::Buffer pair_terms, boundary_gradient;  // per neighbor slot / per particle, from compute_lambda
  cl::Buffer cell_start, cell_fill;  // num_cells + 1 entries: cell_start[num_cells] = n
  cl::Buffer error_partials;         // per work-group (compression sum, max speed^2, max compression)
  cl::Buffer poses, distance_grids;  // colliders where they are at the step's end; SDF colliders' grids
  std::vector<std::vector<PbfPose>> step_poses;  // the frame's, per step: written before each step
  bool colliders_move = false;
  bool colliders_grip = false;  // some collider has friction (applied with viscosity)
  cl::Buffer emitter_points, sinks, live_count;  // every plan's batch (float4); PbfSink[]; one uint
  std::vector<cl_float4> partials_host;
  std::unique_ptr<PrefixSum> prefix_sum;

  cl::Kernel predict_positions, count_particles_per_cell, scatter_particles_to_cells, sort_cells_by_id,
      reorder_particles, find_neighbors, compute_lambda, compute_delta_p, apply_delta_p, update_velocity,
      compute_vorticity, apply_vorticity_and_viscosity, reduce_solver_error, apply_delta_p_accelerated,
      emit_particles, set_live_count;

  Impl(const Scene& s, ClContext& context) : scene(s), cl(context) {}

  cl::Buffer buffer(std::size_t bytes) { return cl::Buffer(cl.context(), CL_MEM_READ_WRITE, std::max<std::size_t>(bytes, 4)); }

  cl::Kernel kernel(const char* name) { return cl::Kernel(cl.program(), name); }

  // Sets the arguments in order and enqueues over `items` work-items, padded to the work-group.
  // The kernel's own name labels its profiling record.
  template <class... Args>
  void launch(cl::Kernel& k, std::size_t items, const Args&... args) {
    if (items == 0) return;  // a sink may take every particle
    cl_uint index = 0;
    (k.setArg(index++, args), ...);
    const std::size_t global = (items + work_group - 1) / work_group * work_group;
    cl::Event event;
    cl.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(global), cl::NDRange(work_group), nullptr,
                                    cl.profiling() ? &event : nullptr);
    if (cl.profiling()) profile.record(k.getInfo<CL_KERNEL_FUNCTION_NAME>(), event);
  }

  void fill_zero(cl::Buffer& b, std::size_t bytes) {
    cl::Event event;
    cl.queue().enqueueFillBuffer(b, 0u, 0, bytes, nullptr, cl.profiling() ? &event : nullptr);
    if (cl.profiling()) profile.record("fill_buffer", event);
  }

  void copy(const cl::Buffer& from, cl::Buffer& to, std::size_t bytes) {
    if (bytes == 0) return;
    cl::Event event;
    cl.queue().enqueueCopyBuffer(from, to, 0, 0, bytes, nullptr, cl.profiling() ? &event : nullptr);
    if (cl.profiling()) profile.record("copy_buffer", event);
  }

  // The device's live count (PbfParams.num_particles) from a uint in a device buffer, on the device.
  void copy_count(const cl::Buffer& from, std::size_t offset) {
    cl::Event event;
    cl.queue().enqueueCopyBuffer(from, params_buffer, offset, offsetof(PbfParams, num_particles), sizeof(cl_uint),
                                 nullptr, cl.profiling() ? &event : nullptr);
    if (cl.profiling()) profile.record("copy_count", event);
  }
  void write_count(std::uint32_t count) {
    params.num_particles = count;
    cl.queue().enqueueWriteBuffer(params_buffer, CL_TRUE, offsetof(PbfParams, num_particles), sizeof(cl_uint),
                                  &params.num_particles);
  }
  void upload_emitters_and_sinks();
  void emit(double t);
  std::uint32_t read_live_count();
  void allocate();
  void allocate_neighbor_lists();
  void compute_initial_density();
  void upload_initial_particles(const LatticeFill& fill);
  void build_neighbor_grid();
  void step(double step_dt, double t_start, double t_end, int step_in_frame);
  void set_dt(double step_dt);
  struct Reduced {
    double mean_compression = 0, max_speed = 0, peak_compression = 0;
  };
  Reduced reduce();
  int choose_substeps();
  void run_frame(int substeps);
  std::uint32_t read_overflow();
  void grow_neighbor_lists();
};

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

  predict_positions = kernel("predict_positions");
  count_particles_per_cell = kernel("count_particles_per_cell");
  scatter_particles_to_cells = kernel("scatter_particles_to_cells");
  sort_cells_by_id = kernel("sort_cells_by_id");
  reorder_particles = kernel("reorder_particles");
  find_neighbors = kernel("find_neighbors");
  compute_lambda = kernel("compute_lambda");
  compute_delta_p = kernel("compute_delta_p");
  apply_delta_p = kernel("apply_delta_p");
  update_velocity = kernel("update_velocity");
  compute_vorticity = kernel("compute_vorticity");
  apply_vorticity_and_viscosity = kernel("apply_vorticity_and_viscosity");
  reduce_solver_error = kernel("reduce_solver_error");
  apply_delta_p_accelerated = kernel("apply_delta_p_accelerated");
  emit_particles = kernel("emit_particles");
  set_live_count = kernel("set_live_count");
}

// Every emitter's batch (as float4, one buffer) and the sinks, uploaded once.
void Solver::Impl::upload_emitters_and_sinks() {
  std::vector<float> points;
  for (const EmitterPlan& plan : plans) {
    first_point.push_back(static_cast<std::uint32_t>(points.size() / 4));
    for (const Vec3& x : plan.points)
      points.insert(points.end(), {static_cast<float>(x[0]), static_cast<float>(x[1]), static_cast<float>(x[2]), 0.0f});
  }
  emitter_points = buffer(sizeof(float) * points.size());
  if (!points.empty()) cl.queue().enqueueWriteBuffer(emitter_points, CL_TRUE, 0, sizeof(float) * points.size(), points.data());
  std::vector<PbfSink> table;
  for (const Sink& k : scene.sinks) {
    PbfSink out{};
    if (k.shape == Sink::Shape::Sphere) {
      out.type = PBF_COLLIDER_SPHERE;
      for (int a = 0; a < 3; ++a) out.a[a] = static_cast<float>(k.sphere.center[a]);
      out.b[0] = static_cast<float>(k.sphere.radius);
    } else {
      out.type = PBF_COLLIDER_BOX;
      for (int a = 0; a < 3; ++a) {
        out.a[a] = static_cast<float>(k.box.min[a]);
        out.b[a] = static_cast<float>(k.box.max[a]);
      }
    }
    table.push_back(out);
  }
  num_sinks = static_cast<std::uint32_t>(table.size());
  sinks = buffer(sizeof(PbfSink) * table.size());
  if (!table.empty()) cl.queue().enqueueWriteBuffer(sinks, CL_TRUE, 0, sizeof(PbfSink) * table.size(), table.data());
}

// Injects every batch born by simulated time t (the start of a step) into the slots after the
// live particles, each moved on from its emitter by velocity x its age, so that batches born
// within one step still lie a batch apart. The host knows the counts: no read back.
void Solver::Impl::emit(double t) {
  std::uint32_t added = 0;
  for (std::size_t e = 0; e < plans.size(); ++e) {
    const EmitterPlan& plan = plans[e];
    const std::uint64_t due = plan.batches_until(t);
    const auto count = static_cast<cl_uint>(plan.points.size());
    for (std::uint64_t j = emitted[e]; j < due; ++j) {
      const double age = t - plan.birth(j);
      const Vec3 shift{plan.velocity[0] * age, plan.velocity[1] * age, plan.velocity[2] * age};
      launch(emit_particles, count, params_buffer, emitter_points, static_cast<cl_uint>(first_point[e]), count,
             static_cast<cl_uint>(added), to_float4(shift), to_float4(plan.velocity), static_cast<cl_uint>(next_id),
             position, velocity, ids);
      next_id += count;
      added += count;
    }
    emitted[e] = std::max(emitted[e], due);
  }
  if (added == 0) return;
  launch(set_live_count, 1, params_buffer, static_cast<cl_uint>(added), live_count);
  copy_count(live_count, 0);
  n_bound += added;
}

// The live count, waiting for the queue.
std::uint32_t Solver::Impl::read_live_count() {
  cl_uint live = 0;
  cl.queue().enqueueReadBuffer(params_buffer, CL_TRUE, offsetof(PbfParams, num_particles), sizeof live, &live);
  return live;
}

void Solver::Impl::allocate_neighbor_lists() {
  neighbors = buffer(sizeof(std::uint32_t) * capacity * params.max_neighbors);
  pair_terms = buffer(kFloat4 * capacity * params.max_neighbors);
}

void Solver::Impl::upload_initial_particles(const LatticeFill& fill) {
  std::vector<float> x(4 * n), v(4 * n);
  std::vector<std::uint32_t> id(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      x[4 * i + a] = static_cast<float>(fill.positions[i][a]);
      v[4 * i + a] = static_cast<float>(fill.velocities[i][a]);
    }
    id[i] = i;
  }
  next_id = n;
  cl.queue().enqueueWriteBuffer(position, CL_TRUE, 0, kFloat4 * n, x.data());
  cl.queue().enqueueWriteBuffer(velocity, CL_TRUE, 0, kFloat4 * n, v.data());
  cl.queue().enqueueWriteBuffer(ids, CL_TRUE, 0, sizeof(std::uint32_t) * n, id.data());
}

// Frame 0's densities, as every later frame's: from the neighbor grid of the initial positions.
void Solver::Impl::compute_initial_density() {
  const Box walls = domain_box_at(scene, 0);
  copy(position, predicted, kFloat4 * n);
  build_neighbor_grid();
  launch(compute_lambda, n, params_buffer, predicted, neighbor_count, neighbors, ids, density, lambda, pair_terms,
         boundary_gradient, to_float4(walls.min), to_float4(walls.max), poses, distance_grids);
  fill_zero(counters, sizeof(PbfCounters));
}

// Mean compression of the last density evaluation and the top speed, finished on the host in
// work-group order (deterministic). One small blocking read: the solve's only host round trip.
Solver::Impl::Reduced Solver::Impl::reduce() {
  launch(reduce_solver_error, n_bound, params_buffer, density, velocity, error_partials,
         cl::Local(sizeof(cl_float4) * work_group));
  // Sinks may have taken particles this frame: the live count comes with the partials.
  cl_uint live = n_bound;
  if (num_sinks > 0)
    cl.queue().enqueueReadBuffer(params_buffer, CL_FALSE, offsetof(PbfParams, num_particles), sizeof live, &live);
  const std::size_t groups = (n_bound + work_group - 1) / work_group;
  if (groups > 0)
    cl.queue().enqueueReadBuffer(error_partials, CL_TRUE, 0, sizeof(cl_float4) * groups, partials_host.data());
  else
    cl.queue().finish();
  double sum = 0, speed2 = 0, peak = 0;
  for (std::size_t g = 0; g < groups; ++g) {
    sum += partials_host[g].s[0];
    speed2 = std::max(speed2, static_cast<double>(partials_host[g].s[1]));
    peak = std::max(peak, static_cast<double>(partials_host[g].s[2]));
  }
  return {live ? sum / live : 0, std::sqrt(speed2), peak};
}

// Substeps of the next frame, from the state at its start: the fastest particle (or emitter on
// during the frame), plus what gravity can add over the frame, crosses at most `cfl` particle
// spacings per step. Emitters' speeds depend on time alone: runs stay reproducible.
int Solver::Impl::choose_substeps() {
  const SolverSettings& s = scene.solver;
  if (s.substeps > 0) return s.substeps;
  const double g = std::sqrt(s.gravity[0] * s.gravity[0] + s.gravity[1] * s.gravity[1] + s.gravity[2] * s.gravity[2]);
  // Emitters on during the frame inject at their own speed, whatever the flow does yet.
  double speed = reduce().max_speed;
  const double frame_start = frame * frame_dt, frame_end = frame_start + frame_dt;
  for (const EmitterPlan& plan : plans)
    if (!plan.points.empty() && plan.start < frame_end && plan.end > frame_start)
      speed = std::max(speed, std::sqrt(plan.velocity[0] * plan.velocity[0] + plan.velocity[1] * plan.velocity[1] +
                                        plan.velocity[2] * plan.velocity[2]));
  speed += g * frame_dt;
  const double wanted = std::ceil(frame_dt * speed / (s.cfl * s.particle_spacing) - 1e-9);
  return static_cast<int>(std::clamp(wanted, 1.0, static_cast<double>(s.max_substeps)));
}

void Solver::Impl::set_dt(double step_dt) {
  const float dt = static_cast<float>(step_dt);
  if (dt == params.dt) return;
  params.dt = dt;
  params.inv_dt = static_cast<float>(1.0 / step_dt);
  params.stack_scale = static_cast<float>(stack_mass_scale(scene, step_dt));
  // dt, inv_dt and stack_scale only: the device's live count must not be overwritten mid-frame.
  static_assert(offsetof(PbfParams, inv_dt) == offsetof(PbfParams, dt) + sizeof(float) &&
                    offsetof(PbfParams, stack_scale) == offsetof(PbfParams, inv_dt) + sizeof(float),
                "dt, inv_dt, stack_scale adjacent");
  cl.queue().enqueueWriteBuffer(params_buffer, CL_TRUE, offsetof(PbfParams, dt), 3 * sizeof(float), &params.dt);
}

// Line 6 of Algorithm 1, by counting sort: histogram -> prefix sum -> scatter -> canonical
// order inside cells -> reorder all particle arrays -> neighbor lists.
// Particles inside a sink go to a cell past the last one and are left out of the reorder: the
// live count becomes cell_start[num_cells], copied on the device into the kernels' parameters.
void Solver::Impl::build_neighbor_grid() {
  const std::size_t cells = params.num_cells + 2;
  fill_zero(cell_start, sizeof(std::uint32_t) * cells);
  fill_zero(cell_fill, sizeof(std::uint32_t) * cells);
  launch(count_particles_per_cell, n_bound, params_buffer, predicted, sinks, static_cast<cl_uint>(num_sinks),
         particle_cell, cell_start);
  prefix_sum->enqueue(cell_start, cl.profiling() ? &profile : nullptr);
  launch(scatter_particles_to_cells, n_bound, params_buffer, particle_cell, cell_start, cell_fill, sorted_index);
  if (num_sinks > 0) copy_count(cell_start, sizeof(std::uint32_t) * params.num_cells);
  launch(sort_cells_by_id, params.num_cells, params_buffer, cell_start, ids, sorted_index);
  launch(reorder_particles, n_bound, params_buffer, sorted_index, position, velocity, predicted, ids, position_next,
         velocity_next, predicted_next, ids_next);
  std::swap(position, position_next);
  std::swap(velocity, velocity_next);
  std::swap(predicted, predicted_next);
  std::swap(ids, ids_next);
  launch(find_neighbors, n_bound, params_buffer, cell_start, predicted, neighbor_count, neighbors, counters);
}

// One step of Algorithm 1 (Macklin & Mueller 2013), ending at simulated time t_end. The density
// loop runs a fixed solver.iterations, or until the mean compression meets
// solver.max_density_error (checked on the device's density of the current positions, so the
// check costs one small read and no extra neighbor pass).
void Solver::Impl::step(double step_dt, double t_start, double t_end, int step_in_frame) {
  const Box walls = domain_box_at(scene, t_end);
  const cl_float4 box_min = to_float4(walls.min), box_max = to_float4(walls.max);
  set_dt(step_dt);
  if (colliders_move) {  // the frame's host copy outlives the write: run_frame fills it before the steps
    const std::vector<PbfPose>& at_end = step_poses[static_cast<std::size_t>(step_in_frame)];
    cl.queue().enqueueWriteBuffer(poses, CL_FALSE, 0, sizeof(PbfPose) * at_end.size(), at_end.data());
  }
  const SolverSettings& settings = scene.solver;
  const bool adaptive = settings.iterations == 0;
  const int max_iterations = adaptive ? settings.max_iterations : settings.iterations;

  emit(t_start);
  launch(predict_positions, n_bound, params_buffer, position, velocity, predicted, box_min, box_max, poses, distance_grids);
  build_neighbor_grid();
  int iterations = 0;
  double error = 0, omega = 1;
  for (;;) {
    launch(compute_lambda, n_bound, params_buffer, predicted, neighbor_count, neighbors, ids, density, lambda, pair_terms,
           boundary_gradient, box_min, box_max, poses, distance_grids);
    if (adaptive && iterations >= settings.min_iterations) {
      // The mean alone lets a deep column end a step with its bottom compressed and its top still
      // falling (the correction has not reached it): the next steps give that compression back as
      // velocity and the pool bounces. The peak bound keeps every particle near the target.
      const Reduced r = reduce();
      error = r.mean_compression;
      if (error <= settings.max_density_error && r.peak_compression <= kPeakErrorFactor * settings.max_density_error)
        break;
    }
    if (iterations == max_iterations) break;
    launch(compute_delta_p, n_bound, params_buffer, predicted, neighbor_count, neighbors, pair_terms, boundary_gradient, lambda, delta);
    // The adaptive solve is accelerated after its first min_iterations: omega_1 = 1,
    // omega_2 = 2 / (2 - rho^2), omega_k = 4 / (4 - rho^2 omega_{k-1}).
    const int k = iterations - settings.min_iterations;
    if (adaptive && settings.chebyshev > 0 && k >= 0) {
      const double rho2 = settings.chebyshev * settings.chebyshev;
      omega = k == 0 ? 1.0 : k == 1 ? 2.0 / (2.0 - rho2) : 4.0 / (4.0 - rho2 * omega);
      if (k == 0) copy(predicted, previous, kFloat4 * n_bound);
      launch(apply_delta_p_accelerated, n_bound, params_buffer, predicted, delta, previous, static_cast<float>(omega),
             box_min, box_max, poses, distance_grids);
    } else {
      launch(apply_delta_p, n_bound, params_buffer, predicted, delta, box_min, box_max, poses, distance_grids);
    }
    ++iterations;
    // A fixed count ends on a correction; its density is the last iteration's (as in the paper).
    if (!adaptive && iterations == max_iterations) break;
    // A long fixed count at a large time step moves particles into reach of others that the
    // step's lists, built before the solve, do not hold: nothing keeps those pairs apart, and a
    // 20-layer pool at dt = 1/60 s with 16 iterations erupted (3.9 m/s). The auto solve's steps
    // are CFL-limited, so its lists stay good (and its acceleration keeps arrays in their order).
    if (!adaptive && iterations % kIterationsPerNeighborGrid == 0) build_neighbor_grid();
  }
  launch(update_velocity, n_bound, params_buffer, position, predicted, velocity);
  if (params.vorticity > 0 || params.viscosity > 0 || colliders_grip) {
    if (params.vorticity > 0)
      launch(compute_vorticity, n_bound, params_buffer, position, velocity, neighbor_count, neighbors, density, vorticity);
    launch(apply_vorticity_and_viscosity, n_bound, params_buffer, position, velocity, vorticity, neighbor_count, neighbors,
           density, velocity_smoothed, box_min, box_max, poses, distance_grids);
    std::swap(velocity, velocity_smoothed);
  }
  ++steps;
  frame_stats.iterations += iterations;
  frame_stats.max_iterations = std::max(frame_stats.max_iterations, iterations);
  frame_stats.max_density_error = std::max(frame_stats.max_density_error, error);
}

void Solver::Impl::run_frame(int substeps) {
  frame_stats = FrameSolveStats{};
  frame_stats.substeps = substeps;
  const double frame_start = frame * frame_dt, step_dt = frame_dt / substeps;
  // The previous frame ended on a blocking read, so no write still reads these.
  if (colliders_move) {
    step_poses.resize(static_cast<std::size_t>(substeps));
    for (int k = 1; k <= substeps; ++k) step_poses[k - 1] = collider_poses(scene, frame_start + k * step_dt);
  }
  for (int k = 1; k <= substeps; ++k) step(step_dt, frame_start + (k - 1) * step_dt, frame_start + k * step_dt, k - 1);
}

std::uint32_t Solver::Impl::read_overflow() {
  PbfCounters c{};
  cl.queue().enqueueReadBuffer(counters, CL_TRUE, 0, sizeof(PbfCounters), &c);
  return c.neighbor_overflow;
}

// Half as many slots again. Lists hold the same neighbors in the same order at any capacity
// that does not truncate, so a frame redone with more room gives the result an unbounded list
// would have: growing keeps runs reproducible.
void Solver::Impl::grow_neighbor_lists() {
  const std::uint32_t grown = (params.max_neighbors * 3 / 2 + 7) / 8 * 8;
  const std::uint64_t bytes = static_cast<std::uint64_t>(capacity) * grown * kFloat4;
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
    s.work_group = work_group_for({s.predict_positions, s.count_particles_per_cell, s.scatter_particles_to_cells,
                                   s.sort_cells_by_id, s.reorder_particles, s.find_neighbors, s.compute_lambda,
                                   s.compute_delta_p, s.apply_delta_p, s.update_velocity, s.compute_vorticity,
                                   s.apply_vorticity_and_viscosity},
                                  cl.device(), s.work_group);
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
    // The frame's injections are known now; the count can only fall below this bound (sinks).
    const double frame_end = (s.frame + 1) * s.frame_dt;
    std::uint64_t injected = 0;
    for (std::size_t e = 0; e < s.plans.size(); ++e)
      injected += (s.plans[e].batches_until(frame_end) - s.emitted[e]) * s.plans[e].points.size();
    if (s.n + injected > s.capacity)
      throw DivergenceError("frame " + std::to_string(s.frame + 1) + ": the emitters would bring the fluid to " +
                            std::to_string(s.n + injected) + " particles, more than solver.max_particles (" +
                            std::to_string(s.capacity) + "): raise it, or leave it auto");
    if (s.next_id + injected > 0xffffffffull)
      throw DivergenceError("frame " + std::to_string(s.frame + 1) + ": the emitters have given out all 2^32 " +
                            "particle ids (ids are never reused); split the shot into shorter runs");
    const int substeps = s.choose_substeps();
    const std::uint64_t steps_at_start = s.steps;
    const std::uint32_t n_at_start = s.n, next_id_at_start = s.next_id;
    const std::vector<std::uint64_t> emitted_at_start = s.emitted;
    s.copy(s.position, s.frame_position, kFloat4 * s.n);
    s.copy(s.velocity, s.frame_velocity, kFloat4 * s.n);
    s.copy(s.ids, s.frame_ids, sizeof(std::uint32_t) * s.n);
    for (;;) {
      s.run_frame(substeps);
      const std::uint32_t overflow = s.read_overflow();
      if (overflow == 0) break;
      s.overflow_seen += overflow;
      s.params.num_particles = n_at_start;  // grow_neighbor_lists writes the whole parameter block
      s.grow_neighbor_lists();
      s.fill_zero(s.counters, sizeof(PbfCounters));
      s.copy(s.frame_position, s.position, kFloat4 * n_at_start);
      s.copy(s.frame_velocity, s.velocity, kFloat4 * n_at_start);
      s.copy(s.frame_ids, s.ids, sizeof(std::uint32_t) * n_at_start);
      s.steps = steps_at_start;
      s.n = s.n_bound = n_at_start;
      s.next_id = next_id_at_start;
      s.emitted = emitted_at_start;
    }
    // The live count. Only a sink removes particles, on the device: then it is read back, once
    // per frame (after the overflow counter's read the queue is idle). Without sinks it is the
    // host's own count of what was there and what the emitters added.
    const std::uint32_t live = s.num_sinks > 0 ? s.read_live_count() : s.n_bound;
    s.n = s.n_bound = s.params.num_particles = live;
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
  std::vector<float> x(4 * n), v(4 * n), rho(n);
  std::vector<std::uint32_t> id(n);
  try {
    cl::CommandQueue& q = s.cl.queue();
    if (n > 0) {  // a sink may have taken every particle
      q.enqueueReadBuffer(s.position, CL_FALSE, 0, kFloat4 * n, x.data());
      q.enqueueReadBuffer(s.velocity, CL_FALSE, 0, kFloat4 * n, v.data());
      q.enqueueReadBuffer(s.density, CL_FALSE, 0, sizeof(float) * n, rho.data());
      q.enqueueReadBuffer(s.ids, CL_FALSE, 0, sizeof(std::uint32_t) * n, id.data());
    }
    q.finish();
    if (s.cl.profiling()) s.profile.collect();
  } catch (const cl::Error& e) {
    throw_device_error(e, "reading particles back");
  }

  ParticleFrame frame;
  frame.frame = frame_index;
  frame.time = time();
  frame.positions.resize(3 * n);
  frame.velocities.resize(3 * n);
  frame.densities.resize(n);
  frame.ids.resize(n);
  // In id order (the device's is the grid's): ids are unique, so the order is the same every run.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return id[a] < id[b]; });
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t k = order[i];
    for (int a = 0; a < 3; ++a) {
      frame.positions[3 * i + a] = x[4 * k + a];
      frame.velocities[3 * i + a] = v[4 * k + a];
    }
    frame.densities[i] = rho[k];
    frame.ids[i] = id[k];
  }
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
  state.positions.resize(4 * s.n);
  state.velocities.resize(4 * s.n);
  state.densities.resize(s.n);
  state.ids.resize(s.n);
  try {
    cl::CommandQueue& q = s.cl.queue();
    if (s.n > 0) {
      q.enqueueReadBuffer(s.position, CL_FALSE, 0, kFloat4 * s.n, state.positions.data());
      q.enqueueReadBuffer(s.velocity, CL_FALSE, 0, kFloat4 * s.n, state.velocities.data());
      q.enqueueReadBuffer(s.density, CL_FALSE, 0, sizeof(float) * s.n, state.densities.data());
      q.enqueueReadBuffer(s.ids, CL_FALSE, 0, sizeof(std::uint32_t) * s.n, state.ids.data());
    }
    q.finish();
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
    cl::CommandQueue& q = s.cl.queue();
    if (s.n > 0) {
      q.enqueueWriteBuffer(s.position, CL_TRUE, 0, kFloat4 * s.n, state.positions.data());
      q.enqueueWriteBuffer(s.velocity, CL_TRUE, 0, kFloat4 * s.n, state.velocities.data());
      q.enqueueWriteBuffer(s.density, CL_TRUE, 0, sizeof(float) * s.n, state.densities.data());
      q.enqueueWriteBuffer(s.ids, CL_TRUE, 0, sizeof(std::uint32_t) * s.n, state.ids.data());
    }
    s.write_count(s.n);
  } catch (const cl::Error& e) {
    throw_device_error(e, "restoring the solver state");
  }
  s.steps = state.steps;
  s.next_id = state.next_id;
  s.emitted = state.emitted;
  s.frame = frame;
}

}  // namespace pbf
