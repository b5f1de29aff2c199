// pbf-physics: the physics figures of the solver at any size, printed (scripts/dev/validate_physics.sh
// runs the big cases). key=value arguments override the case's defaults.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "drop_cases.hpp"
#include "physics_cases.hpp"
#include "pbf/cl.hpp"
#include "pbf/scene.hpp"
#include "pbf/solver.hpp"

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

// Whitewater over a run of `scene` (on at its settings, or the defaults): per frame the counts of
// spray, foam and bubbles, and when the fluid first reaches the far wall (x within a spacing of
// the domain's max): where breaking starts in a dam break.
void print_whitewater(pbf::Scene scene, int every) {
  scene.whitewater.enabled = true;
  pbf::ClContext cl("", false);
  pbf::Solver solver(scene, cl);
  std::printf("whitewater over %s: %zu fluid particles, %d frames at %g fps\n", scene.name.c_str(),
              solver.num_particles(), scene.output.frames, scene.output.fps);
  double impact = -1;
  std::size_t peak = 0, most[3] = {0, 0, 0};
  for (int f = 1; f <= scene.output.frames; ++f) {
    solver.advance_frame();
    const pbf::ParticleFrame frame = solver.read_frame(f);
    double far = -1e30;
    for (std::size_t i = 0; i < frame.size(); ++i) far = std::max(far, static_cast<double>(frame.positions[3 * i]));
    if (impact < 0 && far > scene.domain.box.max[0] - scene.solver.particle_spacing) impact = frame.time;
    std::size_t c[3] = {0, 0, 0};
    for (std::uint8_t t : frame.whitewater.types) ++c[t];
    for (int k = 0; k < 3; ++k) most[k] = std::max(most[k], c[k]);
    peak = std::max(peak, frame.whitewater.size());
    if (f % every == 0)
      std::printf("  t %.3f s: spray %zu, foam %zu, bubbles %zu (dropped at the cap so far %llu)\n", frame.time, c[0], c[1],
                  c[2], static_cast<unsigned long long>(frame.whitewater.dropped));
  }
  std::printf("  fluid at the far wall from t %.3f s; peak %zu; most spray %zu, foam %zu, bubbles %zu\n", impact, peak,
              most[0], most[1], most[2]);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string which = argc >= 2 ? argv[1] : "";
  if (which != "pool" && which != "dam" && which != "drop" && which != "whitewater" && which != "wetting") {
    std::fprintf(stderr,
                 "usage: pbf-physics pool [layers=20 spacing=0.015 width=8 seconds=3 first_step=N]\n"
                 "       pbf-physics dam  [a=0.1 spacing=0.01 depth=0.05 seconds=0 quantile=0.95]\n"
                 "  both: substeps= iterations= error= cfl= fps= chebyshev=   (absent: the scene defaults)\n"
                 "       pbf-physics drop [length=0.016 width=0.008 spacing=0.0005 sigma=0.0728 seconds=0.3 fps=500]\n"
                 "       pbf-physics wetting [spacing=0.0003 seconds=0.1]   (contact angles at adhesion 0 to 1)\n"
                 "       pbf-physics whitewater [SCENE.yaml (default scenes/dam_break.yaml)] [every=3]\n"
                 "         counts of spray, foam and bubbles over the scene's run, then over a still pool\n");
    return 2;
  }
  std::map<std::string, std::string> o;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto eq = arg.find('=');
    if (eq != std::string::npos) o[arg.substr(0, eq)] = arg.substr(eq + 1);
  }
  if (which == "whitewater") {
    const std::string file = argc >= 3 && std::string(argv[2]).find('=') == std::string::npos ? argv[2]
                                                                                              : "scenes/dam_break.yaml";
    const int every = std::max(1, static_cast<int>(num(o, "every", 3)));
    print_whitewater(pbf::load_scene(file), every);
    print_whitewater(pbf::load_scene_from_string("name: still_pool\noutput: { fps: 30, frames: 60 }\n"
                                                 "solver: { particle_spacing: 0.025 }\n"
                                                 "domain: { min: [0, 0, 0], max: [1.6, 0.8, 0.5] }\n"
                                                 "fluid:\n  - box: { min: [0, 0, 0], max: [1.6, 0.2, 0.5] }\n",
                                                 "still_pool"),
                     30);
    return 0;
  }
  if (which == "wetting") {
    WettingCase c;
    c.spacing = num(o, "spacing", c.spacing);
    c.seconds = num(o, "seconds", c.seconds);
    std::printf("a 4 x 2 x 4 mm block settling on a floor, spacing %g mm, sigma %g N/m, %g s\n", 1e3 * c.spacing,
                c.sigma, c.seconds);
    for (double adhesion : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      c.adhesion = adhesion;
      const WettingResult r = run_wetting(c);
      std::printf("  adhesion %.2f: contact angle %5.1f degrees (Young-Dupre %5.1f): contact radius %.2f mm, height %.2f mm, %zu particles\n",
                  adhesion, r.contact_angle, std::acos(2 * adhesion - 1) * 180 / 3.14159265358979323846,
                  1e3 * r.contact_radius, 1e3 * r.height, r.particles);
    }
    return 0;
  }
  if (which == "drop") {
    DropCase c;
    c.length = num(o, "length", c.length);
    c.width = num(o, "width", c.width);
    c.spacing = num(o, "spacing", c.spacing);
    c.sigma = num(o, "sigma", c.sigma);
    c.seconds = num(o, "seconds", c.seconds);
    c.fps = num(o, "fps", c.fps);
    c.max_density_error = num(o, "error", 0);
    c.viscosity = num(o, "viscosity", -1);
    const DropResult r = run_drop(c);
    std::printf("drop %gx%gx%g mm, %zu particles, spacing %g mm, sigma %g N/m, zero gravity, %g s: R %.3f mm\n",
                1e3 * c.length, 1e3 * c.width, 1e3 * c.width, r.particles, 1e3 * c.spacing, c.sigma, c.seconds,
                1e3 * r.radius);
    std::printf("  period: 4 x the first time round %.4f s, Rayleigh n = 2 %.4f s, error %+.1f%%\n",
                r.measured_period, r.rayleigh_period,
                r.measured_period > 0 ? 100 * (r.measured_period / r.rayleigh_period - 1) : 0.0);
    std::printf("  aspect (x over y, z; RMS extents): start %.3f, least %.3f, final %.3f; peak kinetic energy %.3g J, surface "
                "energy released %.3g J (ratio %.2f), over the last third %.3g J; %zu of %zu particles farther than 1.5 R; %llu steps, %.1f s\n",
                r.aspect.front(), r.min_aspect, r.final_aspect, r.peak_kinetic_energy, r.released_surface_energy,
                r.peak_kinetic_energy / r.released_surface_energy, r.settled_kinetic_energy, r.detached, r.final_particles,
                static_cast<unsigned long long>(r.steps), r.wall_seconds);
    std::printf("  worst kinetic energy beyond the cohesion energy released: %.3g J (%.1f%% of the most released)\n",
                r.worst_energy_gain, 100 * r.worst_energy_gain / std::max(1e-300, *std::max_element(r.released.begin(), r.released.end())));
    std::printf("  time:aspect:kinetic:released (J):");
    for (std::size_t k = 0; k < r.times.size(); k += 5) std::printf(" %.3f:%.3f:%.2g:%.2g", r.times[k], r.aspect[k], r.kinetic[k], r.released[k]);
    std::printf("\n");
    return 0;
  }
  if (which == "pool") {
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
