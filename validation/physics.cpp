// pbf-physics: the physics figures of the solver at any size, printed (scripts/dev/validate_physics.sh
// runs the big cases). key=value arguments override the case's defaults.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "physics_cases.hpp"

using namespace pbf::validation;

namespace {

double num(const std::map<std::string, std::string>& o, const std::string& k, double d) {
  const auto it = o.find(k);
  return it == o.end() ? d : std::atof(it->second.c_str());
}

SolverChoice solver_choice(const std::map<std::string, std::string>& o) {
  SolverChoice c;
  c.substeps = static_cast<int>(num(o, "substeps", 0));
  c.iterations = static_cast<int>(num(o, "iterations", 0));
  c.max_density_error = num(o, "error", 0);
  c.cfl = num(o, "cfl", 0);
  c.fps = num(o, "fps", 0);
  c.chebyshev = num(o, "chebyshev", -1);
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || (std::string(argv[1]) != "pool" && std::string(argv[1]) != "dam")) {
    std::fprintf(stderr,
                 "usage: pbf-physics pool [layers=20 spacing=0.015 width=8 seconds=3 first_step=N]\n"
                 "       pbf-physics dam  [a=0.1 spacing=0.01 depth=0.05 seconds=0 quantile=0.95]\n"
                 "  both: substeps= iterations= error= cfl= fps= chebyshev=   (absent: the scene defaults)\n");
    return 2;
  }
  std::map<std::string, std::string> o;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto eq = arg.find('=');
    if (eq != std::string::npos) o[arg.substr(0, eq)] = arg.substr(eq + 1);
  }
  if (std::string(argv[1]) == "pool") {
    PoolCase c;
    c.layers = static_cast<int>(num(o, "layers", c.layers));
    c.spacing = num(o, "spacing", c.spacing);
    c.width = num(o, "width", c.width);
    c.seconds = num(o, "seconds", c.seconds);
    c.solver = solver_choice(o);
    if (num(o, "first_step", 0) > 0) {
      std::printf("pool %d layers, first step of 1/60 s, peak compression after 0, 1, ... corrections:", c.layers);
      for (double peak : first_step_peak_compression(c, static_cast<int>(num(o, "first_step", 0))))
        std::printf(" %.2f%%", 100 * peak);
      std::printf("\n");
      return 0;
    }
    const PoolResult r = run_pool(c);
    std::printf("pool %d layers, %zu particles, spacing %g, after %g s: lower-60%% density error %.2f%%, max speed %.4f m/s, "
                "surface %+.2f spacings, highest particle %+.2f spacings, peak kinetic energy %.3g J (potential %.3g J), "
                "%llu steps, %.2f iterations/step, %.1f s\n",
                c.layers, r.particles, c.spacing, c.seconds, 100 * r.lower_density_error, r.max_speed, r.surface_offset,
                r.highest_offset, r.peak_kinetic_energy, r.potential_energy, static_cast<unsigned long long>(r.steps),
                r.iterations_per_step, r.wall_seconds);
    return 0;
  }
  DamCase c;
  c.width = num(o, "a", c.width);
  c.spacing = num(o, "spacing", c.spacing);
  c.depth = num(o, "depth", c.depth);
  c.seconds = num(o, "seconds", c.seconds);
  c.front_quantile = num(o, "quantile", c.front_quantile);
  c.solver = solver_choice(o);
  const DamResult r = run_dam(c);
  std::printf("dam a=%g, %zu particles, spacing %g: energy gain at most %.3f of the energy released, top speed %.2f m/s "
              "(free fall from 2a: %.2f), peak mean compression %.2f%%, coincident %zu, lists grown %u, %llu steps, "
              "%.2f iterations/step, %.1f s\n",
              c.width, r.particles, c.spacing, r.worst_energy_gain, r.peak_speed, std::sqrt(2 * 9.81 * 2 * c.width),
              100 * r.peak_compression, r.peak_coincident, r.lists_grown, static_cast<unsigned long long>(r.steps),
              r.iterations_per_step, r.wall_seconds);
  std::printf("  Martin & Moyce (T, Z measured, Z pbf):");
  for (const auto& m : kMartinMoyce) std::printf(" (%.2f %.2f %.2f)", m[0], m[1], front_at(r.front, m[0]));
  std::printf("\n  worst front deviation %.1f%%\n", 100 * worst_front_deviation(r.front));
  return 0;
}
