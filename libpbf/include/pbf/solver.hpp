#pragma once
/// @file solver.hpp
/// @brief Position Based Fluids (Macklin & Mueller 2013) on an OpenCL device.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pbf/checkpoint.hpp"
#include "pbf/cl.hpp"
#include "pbf/emission.hpp"
#include "pbf/frame.hpp"
#include "pbf/lattice.hpp"
#include "pbf/scene.hpp"
#include "pbf_shared.h"

namespace pbf {

/// Derived solver constants for a scene: what the kernels see in PbfParams, in double precision.
struct SolverConstants {
  double mass = 0;              ///< rest density / (lattice kernel sum): the lattice is at rest density
  double particle_mass = 0;     ///< what a particle of water weighs, rest density x spacing^3 (energies in stats.csv)
  double lattice_kernel_sum = 0;  ///< sum of the density kernel (spiky) over the lattice neighborhood, self included
  double constraint_scale = 0;  ///< sum of |grad C|^2 over a resting interior particle's neighbors (1/m^2)
  double relaxation = 0;        ///< the scene's, or the solver's choice: 1% of constraint_scale
  double jacobi_weight = 0;     ///< damping of each Jacobi step: 1.95 / its fastest mode on the rest lattice
  std::uint32_t max_neighbors = 0;
  int grid_dims[3] = {0, 0, 0};
};

SolverConstants derive_constants(const Scene& scene);

/// Density (kg/m^3, spiky kernel) and the normal component of its gradient that a solid adds at distance
/// d from its surface: the solid as fluid at rest, continuing the particle lattice (spacing s).
struct WallSample {
  double density = 0, gradient = 0;
};
WallSample wall_lattice_sum(double spacing, double h, double mass, double d);
/// What lies beyond two perpendicular walls at distances d1, d2 (the gradient's component along
/// the first wall's normal): counted by both walls' sums, it is subtracted once at edges.
WallSample wall_pair_lattice_sum(double spacing, double h, double mass, double d1, double d2);

/// Fills PbfParams for the kernels (colliders, grid, kernel coefficients).
PbfParams make_params(const Scene& scene, const SolverConstants& constants, std::uint32_t num_particles);

/// Unit vector against gravity (zero without gravity).
std::array<double, 3> up_direction(const Scene& scene);

/// Jacobi iterations carry a correction about one particle layer each, so a fixed count cannot
/// carry a deep fluid's weight up from the floor at large time steps: the column sinks into itself
/// until the compression erupts. The load, |g| dt^2 H / (K s^2) (H the domain's height, K the
/// iterations, s the spacing: gravity's displacement per step in spacings, per iteration, times
/// the layers), says how far a fixed count is from holding the fluid; 0 for the auto solve.
double mass_scaling_load(const Scene& scene, double dt);
/// Up to kMassScalingLoadHeld the fixed count holds the fluid as the paper solves it (measured: 20-layer
/// pools erupted from a load of 0.6 on, 40-layer from 0.5).
constexpr double kMassScalingLoadHeld = 0.35;
/// Beyond it, the solve scales inverse masses by exp(kappa height) (Macklin et al. 2014's stacking
/// fix), so a correction lifts the particle above rather than pushing down the one below, and the
/// floor's support reaches the top in a few iterations. kappa ramps from 0 at kMassScalingLoadHeld to
/// ln 2 / s (each layer half the inverse mass of the one above) at twice that; returns kappa, 1/m.
/// The price: the flow's dynamics are those of a fluid lighter on top (a dam break's front runs
/// about 40% behind), where the unscaled solve at that load leaves it compressed by tens of percent.
double mass_scaling_rate(const Scene& scene, double dt);

/// The SDF colliders' distance grids, one after another, as the device holds them (PbfCollider's
/// dims[3] is each grid's offset); one value when there are none.
std::vector<float> collider_distance_grids(const Scene& scene);

/// Every collider's pose at time t, as the kernels read it.
std::vector<PbfPose> collider_poses(const Scene& scene, double t);

/// Whitewater's diffuse-particle slots: whitewater.max_particles, or twice the fluid's capacity
/// (0 where whitewater is off).
std::uint32_t whitewater_capacity(const Scene& scene, std::size_t fluid_capacity);

/// Device memory the solver allocates for a scene with num_particles (and neighbor lists of
/// max_neighbors slots; 0: the initial capacity).
std::uint64_t estimate_device_memory(const Scene& scene, std::size_t num_particles, std::uint32_t max_neighbors = 0);

/// Refuses (InputError) a scene that would not fit the device, before anything is allocated.
void check_fits_device(const Scene& scene, std::size_t num_particles, const DeviceInfo& device);

/// The scene's initial particles, refused before the fill when an upper bound of their count is
/// clearly too big for the device, and after it when the real count does not fit.
LatticeFill fill_lattice_for_device(const Scene& scene, const DeviceInfo& device);

/// The particles the device buffers hold: the `initial` fill plus what the emitters inject
/// (particle_capacity), refused (InputError) when more than the fill does not fit the device.
std::uint64_t device_capacity(const Scene& scene, const std::vector<EmitterPlan>& plans, std::uint64_t initial,
                              const DeviceInfo& device);

/// Surface tension (Akinci et al. 2013) as the kernels apply it, from solver.surface_tension (all 0
/// when it is 0): gamma of the pair forces, the cohesion and curvature coefficients the device gets,
/// and the adhesion pull (m/s^2 per unit of the half-space table) of a solid whose `adhesion` is 1.
struct SurfaceTensionCoefficients {
  double gamma = 0, cohesion = 0, curvature = 0, adhesion_per_unit = 0;
};
SurfaceTensionCoefficients surface_tension_coefficients(const Scene& scene, const SolverConstants& constants);
/// Akinci's adhesion kernel integrated over a solid filling the half-space beyond distance d: the
/// pull along its normal on a particle at d, dimensionless (kernel radius h).
double adhesion_half_space(double d, double h);
/// The capillary limit on the time step (Brackbill et al. 1992), sqrt(rho_0 s^3 / (2 pi sigma)):
/// capillary waves of the particle spacing s stay resolved below it. Infinite without surface tension.
double capillary_time_step(const Scene& scene);

/// The scene with solver-chosen values (relaxation) filled in, as the run writes it.
Scene resolve_solver_defaults(Scene scene);

/// The benchmarks' block in a tank (pbf bench, pbf-bench-roofline, the peer comparison in
/// docs/performance.md): a 0.8 x 1.0 x 1.0 m block of water in a 2 x 1.5 x 1 m tank at 30 fps,
/// the spacing chosen for about `particles` particles, no output; solver defaults resolved.
Scene block_in_tank(std::size_t particles);

/// The most substeps a frame of CFL substeps may take: solver.max_substeps, or when it is auto,
/// twice what the CFL rule asks for at the fastest speed the scene can reach (its fastest initial
/// or emitted velocity plus a fall through the whole domain along gravity), and no fewer than the
/// capillary limit needs; at least 32 and at most 1000. The bound keeps a diverging flow from taking
/// runaway steps. Auto substeps are the CFL rule's and at least the capillary limit's.
int substep_limit(const Scene& scene);

/// What the solve did over one frame's substeps.
struct FrameSolveStats {
  int substeps = 0;
  int substeps_wanted = 0;     ///< what the CFL rule asked for: more than `substeps` where substep_limit capped it
  int iterations = 0;          ///< summed over the substeps
  int max_iterations = 0;      ///< of any one substep
  double max_density_error = 0;  ///< largest mean compression a substep's solve ended with (adaptive solve)
  double mean_iterations() const { return substeps ? double(iterations) / substeps : 0; }
};

/// Totals since the solver was made.
struct SolverTotals {
  std::uint64_t frames = 0, steps = 0, iterations = 0;
  std::uint32_t max_iterations = 0;
};

/// A run across MPI ranks (Ranks): how the slabs divide the fluid and what dividing it costs.
/// On one rank: ranks = 1, no slabs, the rest zero.
struct PartitionStats {
  int ranks = 1;
  /// Rank r's slab: the grid's z layers [first_layer[r], first_layer[r + 1]).
  std::vector<std::uint32_t> first_layer;
  std::uint32_t rebalances = 0;  ///< times the cuts moved to even out the ranks' particles
  double imbalance = 1;          ///< the busiest rank's particles over the mean, after the last frame
  std::uint64_t bytes_sent = 0;  ///< by rank 0 to the others: migrating particles and halo layers
  std::uint64_t exchanges = 0;   ///< rank 0's distributions and halo exchanges
  double exchange_seconds = 0;   ///< rank 0's wall time in them: staging, messages, waiting for the others
};

/// Refuses (InputError) a run on `ranks` MPI ranks that the scene cannot be cut into: more ranks
/// than the grid has layers along z, or whitewater (one rank only).
void check_ranks_fit(const Scene& scene, int ranks);

/// The PBF solver. Owns the device buffers; the host sees particles only through read_frame().
class Solver {
 public:
  Solver(const Scene& scene, ClContext& cl);
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  /// Runs the substeps of one output frame (their number from solver.cfl unless fixed), each
  /// iterating to solver.max_density_error unless solver.iterations is fixed.
  void advance_frame();
  const FrameSolveStats& last_frame_stats() const;
  SolverTotals totals() const;
  /// Waits for the queue and reads the particles back, sorted by id (ids are unique and never
  /// reused; emitted particles get new ones, sunk ones leave gaps).
  ParticleFrame read_frame(int frame_index);
  /// Whitewater's diffuse particles, sorted by id (empty where whitewater is off); waits for the queue.
  WhitewaterFrame read_whitewater(int frame_index);

  std::size_t num_particles() const;  ///< live particles after the last frame
  std::size_t capacity() const;       ///< particles the device buffers hold (solver.max_particles)
  std::uint64_t steps_taken() const;
  double time() const;  ///< simulated seconds: frames advanced / fps
  const SolverConstants& constants() const;
  /// Neighbor lists that overflowed and made the lists grow (the frame was then redone).
  std::uint32_t neighbor_lists_grown() const;
  std::uint32_t neighbor_capacity() const;  ///< slots per particle now

  KernelProfile& profile();  ///< filled when the ClContext was created with profiling
  PartitionStats partition() const;

  /// Complete solver state for checkpoints (waits for the queue).
  SolverState save_state();
  /// Restores a state saved from a solver of the same scene; throws InputError on a mismatch.
  void load_state(const SolverState& state, int frame);

  /// Across MPI ranks (Ranks): rank 0 drives the run with the calls above, each of which it
  /// tells the other ranks to take part in; they call serve(), which does so until rank 0's
  /// solver is destroyed. On one rank serve() is never called.
  void serve();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pbf
