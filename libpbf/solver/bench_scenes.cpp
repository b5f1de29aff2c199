/// @file bench_scenes.cpp
/// @brief The benchmarks' scenes.
#include <cmath>

#include "pbf/solver.hpp"

namespace pbf {

Scene block_in_tank(std::size_t particles) {
  Scene s;
  s.name = "bench_accuracy";
  s.source = "bench";
  s.domain.box = {{0, 0, 0}, {2.0, 1.5, 1.0}};
  FluidVolume block;
  block.box = {{0, 0, 0}, {0.8, 1.0, 1.0}};
  s.fluid = {block};
  s.output.fps = 30;
  s.output.particles = false;
  s.solver.particle_spacing = std::cbrt(0.8 / static_cast<double>(particles));
  s.solver.kernel_radius = 2 * s.solver.particle_spacing;
  return resolve_solver_defaults(s);
}

}  // namespace pbf
