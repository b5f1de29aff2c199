// The statistics of a frame: what compute_stats() measures of its particles, and how the solve reached it.
#include <algorithm>
#include <cmath>

#include "run_internal.hpp"

namespace pbf {

FrameStats compute_stats(const ParticleFrame& frame, double rest_density, double particle_mass, const Vec3& gravity,
                         const Vec3& origin) {
  FrameStats s;
  s.frame = frame.frame;
  s.time = frame.time;
  s.particles = frame.size();
  double compression = 0, max_speed2 = 0, sum_speed2 = 0, depth = 0;
  for (std::size_t i = 0; i < frame.size(); ++i) {
    compression += std::max(0.0, frame.densities[i] / rest_density - 1.0);
    double speed2 = 0;
    for (int a = 0; a < 3; ++a) {
      speed2 += double(frame.velocities[3 * i + a]) * frame.velocities[3 * i + a];
      depth -= gravity[a] * (frame.positions[3 * i + a] - origin[a]);
    }
    max_speed2 = std::max(max_speed2, speed2);
    sum_speed2 += speed2;
  }
  s.density_error = frame.size() ? 100.0 * compression / frame.size() : 0;
  s.max_speed = std::sqrt(max_speed2);
  s.kinetic_energy = 0.5 * particle_mass * sum_speed2;
  s.potential_energy = particle_mass * depth;
  return s;
}

namespace run_detail {

FrameStats frame_stats_row(const Scene& scene, const Solver& solver, const ParticleFrame& frame,
                           const FrameSolveStats& solve) {
  FrameStats row = compute_stats(frame, scene.solver.rest_density, solver.constants().particle_mass,
                                 scene.solver.gravity, scene.domain.box.min);
  row.substeps = solve.substeps;
  row.substeps_wanted = solve.substeps_wanted;
  row.iterations_mean = solve.mean_iterations();
  row.iterations_max = solve.max_iterations;
  row.solve_error = 100 * solve.max_density_error;
  return row;
}

}  // namespace run_detail

}  // namespace pbf
