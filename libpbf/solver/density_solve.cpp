// The density constraint's solve (lines 8-19 of Algorithm 1): a fixed iteration count, or iterations to an error target.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "solver_impl.hpp"

namespace pbf {

namespace {

/// The auto solve stops only when, besides the mean, no particle is compressed more than this
/// many times solver.max_density_error (docs/solver.md).
constexpr double kPeakErrorFactor = 5;
/// A fixed iteration count rebuilds the neighbor lists after every this many iterations (a
/// 20-layer pool at dt = 1/60 s and 16 iterations holds with 2 or 4, not with 8).
constexpr int kIterationsPerNeighborGrid = 4;

/// Chebyshev weights for spectral radius `rho`, from the k-th accelerated iteration on (k = 0, 1, ...):
/// omega_1 = 1, omega_2 = 2 / (2 - rho^2), omega_k = 4 / (4 - rho^2 omega_{k-1}).
double chebyshev_omega(int k, double rho, double previous_omega) {
  const double rho2 = rho * rho;
  return k == 0 ? 1.0 : k == 1 ? 2.0 / (2.0 - rho2) : 4.0 / (4.0 - rho2 * previous_omega);
}

}  // namespace

// Lines 9-11: density and lambda of the current positions (the error reads this density).
void Solver::Impl::compute_lambda(const Solids& solids) {
  launch_owned(kernels->compute_lambda(params_buffer, predicted, neighbor_header, neighbors, ids, density, lambda,
                                       boundary_gradient, solids));
  exchange_halo({{&lambda, sizeof(float)}, {&density, sizeof(float)}});
}

// Lines 12-13: the position correction, from compute_lambda's lambda and solids' gradients.
void Solver::Impl::compute_delta_p() {
  launch_owned(kernels->compute_delta_p(params_buffer, predicted, neighbor_header, neighbors, ids, boundary_gradient,
                                        lambda, delta()));
}

// Lines 14, 16-18: the correction applied (Chebyshev-accelerated with weight omega from the
// second accelerated iteration on; 0: plain), then the halo's new positions from their owners.
void Solver::Impl::apply_delta_p(const Solids& solids, double omega, bool first_accelerated) {
  if (omega > 0) {
    if (first_accelerated) copy(predicted, previous(), kFloat4 * n_bound);
    launch_owned(kernels->apply_delta_p_accelerated(params_buffer, predicted, delta(), previous(),
                                                    static_cast<float>(omega), solids));
  } else {
    launch_owned(kernels->apply_delta_p(params_buffer, predicted, delta(), solids));
  }
  exchange_halo({{&predicted, kFloat4}});
}

Solver::Impl::DensitySolve Solver::Impl::solve_density(const Solids& solids) {
  return scene.solver.iterations == 0 ? solve_to_error(solids) : solve_fixed_count(solids);
}

// solver.iterations Jacobi iterations, as in the paper. The density left is the last
// iteration's, before its correction. The lists are rebuilt every kIterationsPerNeighborGrid
// iterations: a long count at a large time step moves particles into reach of others that the
// step's lists, built before the solve, do not hold, and nothing would keep those pairs apart.
Solver::Impl::DensitySolve Solver::Impl::solve_fixed_count(const Solids& solids) {
  const int count = scene.solver.iterations;
  for (int iteration = 1; iteration <= count; ++iteration) {
    compute_lambda(solids);
    compute_delta_p();
    apply_delta_p(solids, 0, false);
    if (iteration < count && iteration % kIterationsPerNeighborGrid == 0) build_neighbor_grid();
  }
  return {count, 0};
}

// Iterations until the mean compression meets solver.max_density_error, checked on the
// device's density of the current positions, so the check costs one small read and no extra
// neighbor pass. The mean alone lets a deep column end a step with its bottom compressed and its
// top still falling (the correction has not reached it): the next steps give that compression
// back as velocity and the pool bounces, so the peak is bounded too. After min_iterations the
// iterations are Chebyshev-accelerated. Its steps are CFL-limited, so the step's lists stay good
// without rebuilds (which also keeps `previous` in the arrays' order).
Solver::Impl::DensitySolve Solver::Impl::solve_to_error(const Solids& solids) {
  const SolverSettings& settings = scene.solver;
  DensitySolve solve;
  double omega = 1;
  bool accelerate = settings.chebyshev > 0;
  double peak = 0;
  for (;;) {
    compute_lambda(solids);
    if (solve.iterations >= settings.min_iterations) {
      const Reduced r = reduce();
      // The acceleration assumes the Jacobi iteration contracts at a steady rate; where an
      // iteration leaves more compression than the one before (a head-on collision squeezed
      // within a step), it overshoots and the overshoot becomes velocity: plain iterations finish
      // such a step.
      if (solve.iterations > settings.min_iterations &&
          (r.mean_compression > solve.error || r.peak_compression > 1.25 * peak))
        accelerate = false;
      solve.error = r.mean_compression;
      peak = r.peak_compression;
      if (solve.error <= settings.max_density_error &&
          r.peak_compression <= kPeakErrorFactor * settings.max_density_error)
        break;
    }
    if (solve.iterations == settings.max_iterations) break;
    compute_delta_p();
    const int k = solve.iterations - settings.min_iterations;
    if (accelerate && k >= 0) {
      omega = chebyshev_omega(k, settings.chebyshev, omega);
      apply_delta_p(solids, omega, k == 0);
    } else {
      apply_delta_p(solids, 0, false);
    }
    ++solve.iterations;
  }
  return solve;
}

// Mean compression of the last density evaluation and the top speed, over every rank's own
// particles: the compression sums in fixed point (an integer, the same whatever the split over
// work-groups and ranks), the maxima exact. One small blocking read: the solve's only host
// round trip (and, across ranks, two small collectives).
Solver::Impl::Reduced Solver::Impl::reduce() {
  launch_owned(kernels->reduce_solver_error(params_buffer, density, velocity, error_partials, work_group));
  // Sinks may have taken particles this frame: the live count comes with the partials.
  cl_uint live = ranks.parallel() ? n_own : n_bound;
  if (num_sinks > 0 && !ranks.parallel())
    cl.queue().enqueueReadBuffer(params_buffer, CL_FALSE, offsetof(PbfParams, num_particles), sizeof live, &live);
  const std::uint32_t items = ranks.parallel() ? n_own : n_bound;
  const std::size_t groups = (items + work_group - 1) / work_group;
  if (groups > 0)
    cl.queue().enqueueReadBuffer(error_partials, CL_TRUE, 0, sizeof(cl_uint4) * groups, partials_host.data());
  else
    cl.queue().finish();
  std::vector<std::uint64_t> sums{0, live};
  std::vector<double> maxima{0, 0};
  for (std::size_t g = 0; g < groups; ++g) {
    const cl_uint4& partial = partials_host[g];
    sums[0] += partial.s[0] | static_cast<std::uint64_t>(partial.s[1]) << 32;
    float speed2 = 0, peak = 0;
    std::memcpy(&speed2, &partial.s[2], sizeof speed2);
    std::memcpy(&peak, &partial.s[3], sizeof peak);
    maxima[0] = std::max(maxima[0], static_cast<double>(speed2));
    maxima[1] = std::max(maxima[1], static_cast<double>(peak));
  }
  ranks.sum(sums);
  ranks.max(maxima);
  const double sum = static_cast<double>(sums[0]) / PBF_COMPRESSION_SCALE;
  return {sums[1] ? sum / static_cast<double>(sums[1]) : 0, std::sqrt(maxima[0]), maxima[1]};
}

// Frame 0's densities, as every later frame's: from the neighbor grid of the initial positions
// (across ranks, after the particles went to their slabs).
void Solver::Impl::compute_initial_density() {
  const Box walls = domain_box_at(scene, 0);
  copy(position, predicted, kFloat4 * n);
  if (ranks.parallel()) distribute_particles();
  sort_particles_into_cells();
  if (ranks.parallel())
    write_count(n_low + n_own);
  else
    n_own = n_bound;
  find_neighbors();
  compute_lambda(Solids{to_float4(walls.min), to_float4(walls.max), poses, distance_grids});
  if (ranks.parallel()) drop_halo();
  fill_zero(counters, sizeof(PbfCounters));
}

}  // namespace pbf
