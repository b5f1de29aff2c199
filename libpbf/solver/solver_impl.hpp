#pragma once
// Solver::Impl, private to libpbf/solver: the device state and the parts of the step, one file per purpose.
#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <utility>
#include <vector>

#include "kernel_args.hpp"
#include "pbf/emission.hpp"
#include "pbf/lattice.hpp"
#include "pbf/prefix_sum.hpp"
#include "pbf/ranks.hpp"
#include "pbf/solver.hpp"

namespace pbf {

/// The indices of `ids` in rising id order: frames list particles by id (the device holds them in
/// the grid's order); ids are unique, so the order is the same every run.
std::vector<std::uint32_t> id_order(const std::vector<std::uint32_t>& ids);
/// `state`'s particles as a frame, in id order.
void frame_from_state(const SolverState& state, ParticleFrame& frame);

constexpr std::size_t kFloat4 = 4 * sizeof(float);

inline cl_float4 to_float4(const Vec3& v) {
  return cl_float4{{static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]), 0.0f}};
}

struct Solver::Impl {
  Scene scene;
  ClContext& cl;
  SolverConstants constants;
  PbfParams params{};
  // The particle count: `n` is exact between frames (read back once per frame); inside a frame
  // the device holds the live count in params_buffer's num_particles, and the host launches
  // over `n_bound` >= it (n plus what the emitters injected since). Buffers hold `capacity`.
  // `capacity` is this rank's buffers' (all of max_particles on one rank).
  std::uint32_t n = 0, n_bound = 0, capacity = 0, max_particles = 0;
  std::vector<EmitterPlan> plans;
  std::vector<std::uint64_t> emitted;  // batches injected per emitter
  std::vector<std::uint32_t> first_point;  // each plan's first point in emitter_points
  std::uint32_t next_id = 0;           // ids are never reused: sunk particles' ids stay retired
  std::uint32_t num_sinks = 0;
  std::uint64_t steps = 0;
  int frame = 0;       // frames advanced: simulated time = frame / fps
  double frame_dt = 0;  // 1 / fps; a step is frame_dt / substeps
  int max_substeps = 0;     // substep_limit(scene)
  int substeps_wanted = 0;  // by the CFL rule, for the frame choose_substeps chose last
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
  cl::Buffer density, lambda;
  cl::Buffer particle_cell, sorted_index, neighbor_header, neighbors;
  cl::Buffer boundary_gradient;  // per particle, from compute_lambda
  // A step's scratch arrays are the reorder targets, which hold nothing from one grid build's
  // reorder to the next: delta p, and the normals of surface tension and whitewater, in
  // position_next; the iterate before the last (Chebyshev acceleration; surface tension's new
  // prediction), and after the solve the vorticity, in predicted_next; the velocity after
  // viscosity in velocity_next. Swapping one with a particle array swaps the reorder target.
  cl::Buffer& delta() { return position_next; }
  cl::Buffer& previous() { return predicted_next; }
  cl::Buffer& vorticity() { return predicted_next; }
  cl::Buffer& velocity_smoothed() { return velocity_next; }
  cl::Buffer cell_start, cell_fill;  // num_cells + 1 entries: cell_start[num_cells] = n
  cl::Buffer error_partials;         // per work-group (fixed-point compression sum, max speed^2, max compression)
  cl::Buffer poses, distance_grids;  // colliders where they are at the step's end; SDF colliders' grids
  std::vector<std::vector<PbfPose>> step_poses;  // the frame's, per step: written before each step
  bool colliders_move = false;
  bool colliders_grip = false;  // some collider has friction (applied with viscosity)
  cl::Buffer emitter_points, sinks, live_count;  // every plan's batch (float4); PbfSink[]; one uint
  std::vector<cl_uint4> partials_host;
  std::unique_ptr<PrefixSum> prefix_sum;
  std::unique_ptr<SolverKernels> kernels;

  // Whitewater (whitewater.cpp), where the scene enables it. `white_n` is the live count at the
  // last frame's end (the device holds it in white_state[0] inside a frame); buffers hold
  // white_capacity. The scans run over fixed lengths, capacity + 1, their last entry the total.
  struct Whitewater {
    PbfWhitewater settings{};
    std::uint32_t white_n = 0, capacity = 0;
    cl::Buffer settings_buffer, state;  // state: live count, next id, dropped, unused
    cl::Buffer position, velocity, ids, position_next, velocity_next, ids_next;
    cl::Buffer frame_position, frame_velocity, frame_ids, frame_state;
    cl::Buffer emission, alive;  // per fluid slot + 1, per diffuse slot + 1: counts, then their scans
    std::unique_ptr<PrefixSum> emission_scan, alive_scan;
    std::unique_ptr<WhitewaterKernels> kernels;
  } white;

  // Across MPI ranks (decomposition.cpp): rank r owns the particles whose predicted position
  // lies in the grid's z layers [first_layer[r], first_layer[r + 1]). Between steps a rank holds
  // its own particles at [0, n); inside a step, after distribute_particles and the grid's sort,
  // [0, n_low) is the layer below its slab (the halo, owned by rank - 1), [n_low, n_low + n_own)
  // its own particles and the next n_high the layer above (rank + 1's). Each array in the same
  // order as one process would hold it, so every sum runs over the same neighbors in the same
  // order and the results are the same bytes whatever the number of ranks.
  Ranks& ranks = Ranks::world();
  std::vector<std::uint32_t> first_layer;
  std::vector<std::uint64_t> layer_count;  // every rank's particles per layer, at the last distribution
  std::uint32_t n_low = 0, n_own = 0, n_high = 0;
  bool halo_held = false;  // inside a step: the halo layers are in the arrays
  std::uint64_t n_global = 0;  // every rank's particles after the last frame (rank 0's count before the first)
  PartitionStats partition;  // the exchanges' cost (rank 0's); the slabs are first_layer
  cl::Buffer layer_start, layer_fill;  // grid_dims[2] + 2 entries: the per-layer buckets
  std::vector<cl_uint> layer_host;
  std::array<std::vector<unsigned char>, 4> outgoing, incoming;  // per moving_arrays() entry
  std::vector<unsigned char> halo_out_low, halo_out_high, halo_in_low, halo_in_high;

  Impl(const Scene& s, ClContext& context) : scene(s), cl(context) {}

  // Enqueues `k` (its arguments set by SolverKernels) over `items` work-items, padded to the
  // work-group. The kernel's own name labels its profiling record.
  void launch(std::size_t items, cl::Kernel& k) {
    if (items == 0) return;  // a sink may take every particle
    const std::size_t global = (items + work_group - 1) / work_group * work_group;
    cl::Event event;
    cl.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(global), cl::NDRange(work_group), nullptr,
                                    cl.profiling() ? &event : nullptr);
    if (cl.profiling()) profile.record(k.getInfo<CL_KERNEL_FUNCTION_NAME>(), event);
  }

  // Enqueues `k` over this rank's own particles: all of them on one rank (n_bound); across
  // ranks the n_own after the halo below, by a global offset (the kernels' get_global_id).
  void launch_owned(cl::Kernel& k) {
    if (!ranks.parallel()) return launch(n_bound, k);
    if (n_own == 0) return;
    const std::size_t global = (n_own + work_group - 1) / work_group * work_group;
    cl::Event event;
    cl.queue().enqueueNDRangeKernel(k, cl::NDRange(n_low), cl::NDRange(global), cl::NDRange(work_group), nullptr,
                                    cl.profiling() ? &event : nullptr);
    if (cl.profiling()) profile.record(k.getInfo<CL_KERNEL_FUNCTION_NAME>(), event);
  }

  // decomposition.cpp: the slabs across ranks.
  void allocate_decomposition();
  void check_decomposition() const;
  void distribute_particles();
  bool balance_cuts(const std::vector<std::uint64_t>& per_layer);
  struct HaloArray {
    cl::Buffer* buffer;
    std::size_t bytes_per_particle;
  };
  void exchange_halo(std::initializer_list<HaloArray> arrays);
  void drop_halo();
  void gather_state(SolverState& state);  // every rank's particles on rank 0, in rank order
  SolverState share_of_state(const SolverState* state, std::uint64_t count);
  void load_on_every_rank(const SolverState* state);  // rank 0 passes the state, the others nullptr
  void advance_frame();
  // Runs `body`; across ranks, an error on one rank ends every rank (after saying which), as the
  // others would wait for it forever.
  template <class F>
  void on_every_rank(F&& body);

  // device_arrays.cpp: buffers, device-side copies, and the particle arrays to and from the host.
  cl::Buffer buffer(std::size_t bytes);
  void allocate();
  void allocate_particle_arrays();
  std::vector<std::pair<cl::Buffer*, std::size_t>> particle_arrays(bool kept);
  void ensure_capacity(std::uint64_t particles);
  void allocate_neighbor_lists();
  void fill_zero(cl::Buffer& b, std::size_t bytes);
  void copy(const cl::Buffer& from, cl::Buffer& to, std::size_t bytes);
  void copy_range(const cl::Buffer& from, cl::Buffer& to, std::size_t per_particle, std::uint32_t first,
                  std::uint32_t count);
  // The arrays a grid build reorders (and ranks send one another), each with its reorder target.
  struct MovingArray {
    cl::Buffer* array;
    cl::Buffer* next;
    std::size_t bytes_per_particle;
  };
  std::array<MovingArray, 4> moving_arrays();
  void reorder_particles();     // the moving arrays into sorted_index's order, through their targets
  void swap_in_next_arrays();   // each moving array's target becomes the array
  void copy_count(const cl::Buffer& from, std::size_t offset);
  void write_count(std::uint32_t count);
  std::uint32_t read_live_count();
  void upload_initial_particles(const LatticeFill& fill, std::uint32_t fill_first);
  void read_frame_particles(std::uint32_t count, ParticleFrame& frame);
  void read_particles(std::uint32_t count, SolverState& host);
  void write_particles(std::uint32_t count, const SolverState& host);
  template <class Host>
  void copy_particles(std::uint32_t count, Host& host);  // both of the above, in device_arrays.cpp

  // neighbor_grid.cpp: the grid, and the frame redone with longer lists when one overflowed.
  void build_neighbor_grid();
  void sort_particles_into_cells();
  void find_neighbors();
  std::uint32_t read_overflow();
  void grow_neighbor_lists();
  struct FrameStart {
    std::uint64_t steps = 0;
    std::uint32_t n = 0, next_id = 0;
    std::vector<std::uint64_t> emitted;
  };
  FrameStart keep_frame_start();
  void return_to_frame_start(const FrameStart& start);

  // sources.cpp: emitters and sinks.
  void upload_emitters_and_sinks();
  void check_frame_injections() const;
  std::uint64_t frame_injections() const;  // particles the emitters inject in the next frame
  void emit(double t);

  // density_solve.cpp: the density constraint's iterations.
  struct Reduced {
    double mean_compression = 0, max_speed = 0, peak_compression = 0;
  };
  Reduced reduce();
  struct DensitySolve {
    int iterations = 0;
    double error = 0;  // mean compression the adaptive solve ended with; 0 for a fixed count
  };
  DensitySolve solve_density(const Solids& solids);
  DensitySolve solve_fixed_count(const Solids& solids);
  DensitySolve solve_to_error(const Solids& solids);
  void compute_lambda(const Solids& solids);
  void compute_delta_p();
  void apply_delta_p(const Solids& solids, double omega, bool first_accelerated);
  void compute_initial_density();

  // time_step.cpp: substeps, the step's dt and what the solids are during a step.
  int choose_substeps();
  void set_dt(double step_dt);
  void run_frame(int substeps);
  Solids place_solids(double t_end, int step_in_frame);

  // solver.cpp: one step of Algorithm 1.
  void step(double step_dt, double t_start, double t_end, int step_in_frame);
  void vorticity_and_viscosity(const Solids& solids);
  void surface_tension(const Solids& solids);
  void count_step(const DensitySolve& solve);

  // whitewater.cpp: diffuse particles, after the step.
  void allocate_whitewater();
  void whitewater(const Solids& solids);
  void keep_whitewater_frame_start();
  void return_whitewater_to_frame_start();
  void copy_whitewater_frame(bool keep);  // keep: live -> frame_*; else back
  std::uint32_t read_whitewater_count();
  void read_whitewater_state(SolverState& state);
  void write_whitewater_state(const SolverState& state);
};

}  // namespace pbf
