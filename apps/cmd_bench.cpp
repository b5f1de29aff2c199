// `pbf bench`: the dam break at several particle counts with fixed solver settings, no output.
// Prints steps per second, particle-steps per second, each kernel's share of device time
// (OpenCL profiling events) and peak memory.
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "commands.hpp"
#include "pbf/solver.hpp"

namespace pbf::app {

namespace {

struct BenchArgs {
  std::vector<std::size_t> sizes{10000, 100000, 1000000};
  int frames = 0;  // 0: chosen per size so each measurement runs for a few seconds
  std::string device;
  bool accuracy = false;  // the default solver (CFL substeps, error-controlled iterations)
  double seconds = 1;     // simulated seconds per size in the accuracy mode
};

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // Linux reports KiB
}

// The accuracy benchmark's dam break: a 0.8 x 1.0 x 1.0 m block in a 2 x 1.5 x 1 m tank at the
// defaults, the spacing chosen for about `particles` particles.
Scene accuracy_dam_break(std::size_t particles) {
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

// One simulated second (or --seconds) as a user runs it: whole frames, the solver's choices.
void bench_accuracy(std::size_t target, double sim_seconds, const std::string& device) {
  const Scene scene = accuracy_dam_break(target);
  ClContext cl(device, false);
  Solver solver(scene, cl);
  const double rho0 = scene.solver.rest_density;
  const int frames = std::max(1, static_cast<int>(std::lround(sim_seconds * scene.output.fps)));
  double worst_compression = 0, worst_solve = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int f = 1; f <= frames; ++f) {
    solver.advance_frame();
    const ParticleFrame frame = solver.read_frame(f);
    double compression = 0;
    for (float d : frame.densities) compression += std::max(0.0, d / rho0 - 1.0);
    worst_compression = std::max(worst_compression, compression / std::max<std::size_t>(frame.size(), 1));
    worst_solve = std::max(worst_solve, solver.last_frame_stats().max_density_error);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const SolverTotals t = solver.totals();
  const double simulated = frames / scene.output.fps;
  std::printf("%9zu particles  %.3f simulated s per wall s  (%.1f s for %.2f s)  %llu steps  %.2f iterations/step "
              "(max %u)  %.3g particle-steps/s  worst mean compression %.2f%% (solve %.2f%%)  peak memory %.0f MiB\n",
              solver.num_particles(), simulated / wall, wall, simulated, static_cast<unsigned long long>(t.steps),
              t.steps ? double(t.iterations) / t.steps : 0.0, t.max_iterations,
              static_cast<double>(t.steps) * solver.num_particles() / wall, 100 * worst_compression, 100 * worst_solve,
              peak_rss_mib());
}

// scenes/dam_break.yaml's geometry with the spacing chosen for about `particles` particles.
Scene dam_break_with(std::size_t particles) {
  Scene s;
  s.name = "bench_dam_break";
  s.source = "bench";
  s.domain.box = {{0, 0, 0}, {1.6, 0.8, 0.5}};
  FluidVolume column;
  column.box = {{0, 0, 0}, {0.5, 0.6, 0.5}};
  s.fluid = {column};
  s.output.fps = 30;
  s.output.particles = false;
  s.solver.substeps = 2;
  s.solver.iterations = 4;
  s.solver.particle_spacing = std::cbrt(0.5 * 0.6 * 0.5 / static_cast<double>(particles));
  s.solver.kernel_radius = 2 * s.solver.particle_spacing;
  return resolve_solver_defaults(s);
}


void bench_one(std::size_t target, int frames_arg, const std::string& device) {
  const Scene scene = dam_break_with(target);
  // The device and this machine's memory are checked before any lattice is filled (100m would
  // fill 10 GB first otherwise); the count is the real one, as the solver will fill it.
  std::size_t n = 0;
  try {
    n = fill_lattice_for_device(scene, choose_device(device)).positions.size();
  } catch (const SceneError& e) {
    throw InputError("--sizes: " + std::to_string(target) + " particles: " + e.problem());
  }
  // One frame (2 steps) before measuring: the collapse starts, kernels are compiled and cached.
  auto measure = [&](bool profiling, int frames) {
    ClContext cl(device, profiling);
    Solver solver(scene, cl);
    solver.advance_frame();
    solver.read_frame(1);
    solver.profile().clear();
    const auto start = std::chrono::steady_clock::now();
    for (int f = 0; f < frames; ++f) solver.advance_frame();
    solver.read_frame(frames + 1);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double steps = static_cast<double>(frames) * scene.solver.substeps;
    if (profiling) {
      double total = 0;
      for (const auto& [name, t] : solver.profile().seconds()) total += t;
      std::printf("  kernel shares (device time %.3f s, %.2f ms per step):\n", total, 1e3 * total / steps);
      for (const auto& [name, t] : solver.profile().seconds())
        std::printf("    %-32s %6.1f%%  %8.3f ms/step\n", name.c_str(), 100 * t / total, 1e3 * t / steps);
    } else {
      std::printf("%9zu particles  %7.2f steps/s  %.3g particle-steps/s  %.3f s/frame  (%d frames, %s)\n",
                  solver.num_particles(), steps / seconds, steps * solver.num_particles() / seconds,
                  seconds / frames, frames, cl.info().name.c_str());
    }
  };
  const int frames = frames_arg > 0 ? frames_arg : std::max(2, static_cast<int>(2e6 / static_cast<double>(n)));
  measure(false, frames);
  measure(true, std::max(1, frames / 4));
  std::printf("  device memory estimate %.0f MiB, peak resident memory so far %.0f MiB\n",
              estimate_device_memory(scene, n) / 1048576.0, peak_rss_mib());
}

std::vector<std::size_t> parse_sizes(const std::string& text) {
  std::vector<std::size_t> sizes;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    double scale = 1;
    if (!item.empty() && (item.back() == 'k' || item.back() == 'K')) scale = 1e3, item.pop_back();
    if (!item.empty() && (item.back() == 'm' || item.back() == 'M')) scale = 1e6, item.pop_back();
    try {
      std::size_t used = 0;
      const double v = std::stod(item, &used) * scale;
      if (used != item.size() || v < 100 || v > 1e8) throw std::invalid_argument(item);
      sizes.push_back(static_cast<std::size_t>(v));
    } catch (const std::exception&) {
      throw InputError("--sizes: expected particle counts such as 10k,100k,1m (100 to 100m), got \"" + text + "\"");
    }
  }
  return sizes;
}

}  // namespace

void add_bench_command(CLI::App& app, Commands& commands) {
  auto args = std::make_shared<BenchArgs>();
  auto sizes = std::make_shared<std::string>("10k,100k,1m");
  CLI::App* sub = app.add_subcommand("bench", "Benchmark the solver on the dam break at several particle counts");
  sub->footer("Fixed mode (default): the dam break of scenes/dam_break.yaml at 4 iterations, 2 substeps per frame\n"
              "at 30 fps, no output; timings exclude start-up, kernel shares come from OpenCL profiling events in a\n"
              "second, profiled pass.\n"
              "--accuracy: one simulated second (--seconds) of a 0.8 x 1.0 x 1.0 m block in a 2 x 1.5 x 1 m tank at\n"
              "the defaults (CFL substeps, iterations until 0.7% mean compression): speed at equal accuracy.");
  sub->add_option("--sizes", *sizes, "Particle counts, comma separated (k and m suffixes)")->capture_default_str();
  sub->add_option("--frames", args->frames, "Frames to time per size (default: about 2 million particle-frames)")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--device", args->device, "OpenCL device id as `pbf devices` lists it");
  sub->add_flag("--accuracy", args->accuracy, "Time the default, error-controlled solver on simulated seconds");
  sub->add_option("--seconds", args->seconds, "Simulated seconds per size in --accuracy mode")
      ->check(CLI::Range(0.01, 100.0))
      ->capture_default_str();
  commands.push_back({sub, [args, sizes] {
                        args->sizes = parse_sizes(*sizes);
                        for (std::size_t n : args->sizes) {
                          if (args->accuracy) bench_accuracy(n, args->seconds, args->device);
                          else bench_one(n, args->frames, args->device);
                        }
                        return 0;
                      }});
}

}  // namespace pbf::app
