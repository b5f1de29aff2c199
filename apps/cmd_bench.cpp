// `pbf bench`: the solver's speed on dam breaks at several particle counts, no output.
// Accuracy mode (the default): one simulated second at the default, error-controlled solver,
// with the accuracy reached and the memory a particle costs. Fixed mode: fixed iterations and
// substeps on a dam break they hold, with each kernel's share of device time (OpenCL profiling
// events). Both print the flow's energy and compression, so a broken flow cannot pass as fast.
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "pbf/run.hpp"
#include "pbf/solver.hpp"

namespace pbf::app {

namespace {

struct BenchArgs {
  std::vector<std::size_t> sizes{10000, 100000, 1000000};
  int frames = 0;  // 0: chosen per size so each measurement runs for a few seconds
  std::string device;
  std::string mode = "accuracy";  // or "fixed"
  double seconds = 1;             // simulated seconds per size in the accuracy mode
  bool whitewater = false;        // whitewater on at its defaults
};

Scene with_whitewater(Scene s, bool on) {
  s.whitewater.enabled = on;
  return s;
}

double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // Linux reports KiB
}

/// What a run's frames say of its flow: the worst frame's mean compression, the largest
/// compression of any particle, and the energy (kinetic + potential) at the first and last frame.
struct FlowRecord {
  double worst_mean = 0, peak = 0;
  double first_energy = -1, last_energy = 0;

  void add(const Scene& scene, const Solver& solver, const ParticleFrame& frame) {
    const FrameStats s = compute_stats(frame, scene.solver.rest_density, solver.constants().particle_mass,
                                       scene.solver.gravity, scene.domain.box.min);
    worst_mean = std::max(worst_mean, s.density_error / 100);
    for (float d : frame.densities) peak = std::max(peak, d / scene.solver.rest_density - 1.0);
    const double energy = s.kinetic_energy + s.potential_energy;
    if (first_energy < 0) first_energy = energy;
    last_energy = energy;
  }
  /// A dam break loses energy to viscosity and the walls and stays near rest density; a flow
  /// that gains energy or packs particles (a frame 5% over rest density on average) is not
  /// water, whatever its speed.
  bool held() const { return last_energy <= 1.01 * first_energy && worst_mean < 0.05; }
  void print() const {
    std::printf("  flow: energy %.4g J -> %.4g J (%+.1f%%), worst frame's mean compression %.2f%%, "
                "peak particle compression %.1f%%: %s\n",
                first_energy, last_energy, 100 * (last_energy / first_energy - 1), 100 * worst_mean, 100 * peak,
                held() ? "held" : "NOT HELD (energy gained or particles packed): not a benchmark of water");
  }
};

/// A size the device or this machine's memory cannot hold, refused as the user's --sizes. The
/// lattice fill checks before it fills (100m would fill 10 GB first).
InputError size_refused(std::size_t target, const SceneError& e) {
  return InputError("--sizes: " + std::to_string(target) + " particles: " + e.problem());
}

// One simulated second (or --seconds) as a user runs it: whole frames, the solver's choices.
void bench_accuracy(std::size_t target, double sim_seconds, const std::string& device, bool whitewater) {
  const Scene scene = with_whitewater(block_in_tank(target), whitewater);
  ClContext cl(device, false);
  const std::unique_ptr<Solver> made = [&] {
    try {
      return std::make_unique<Solver>(scene, cl);
    } catch (const SceneError& e) {
      throw size_refused(target, e);
    }
  }();
  Solver& solver = *made;
  const int frames = std::max(1, static_cast<int>(std::lround(sim_seconds * scene.output.fps)));
  FlowRecord flow;
  flow.add(scene, solver, solver.read_frame(0));
  double worst_solve = 0, reading = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int f = 1; f <= frames; ++f) {
    solver.advance_frame();
    const auto read_start = std::chrono::steady_clock::now();
    flow.add(scene, solver, solver.read_frame(f));  // what a run writing particles reads too
    reading += std::chrono::duration<double>(std::chrono::steady_clock::now() - read_start).count();
    worst_solve = std::max(worst_solve, solver.last_frame_stats().max_density_error);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const SolverTotals t = solver.totals();
  const double simulated = frames / scene.output.fps;
  const std::size_t n = solver.num_particles();
  std::printf("%9zu particles  %.2f wall s per simulated s  (%.1f s for %.2f s, %.1f s of it reading frames)  "
              "%.3g particle-steps/s\n",
              n, wall / simulated, wall, simulated, reading, static_cast<double>(t.steps) * n / wall);
  std::printf("  %llu steps, %.2f iterations a step (max %u), peak compression %.2f%% (worst frame's mean; the "
              "solve's %.2f%%), peak memory %.0f MiB = %.0f bytes a particle\n",
              static_cast<unsigned long long>(t.steps), t.steps ? double(t.iterations) / t.steps : 0.0,
              t.max_iterations, 100 * flow.worst_mean, 100 * worst_solve, peak_rss_mib(),
              peak_rss_mib() * 1048576.0 / static_cast<double>(n));
  flow.print();
}

// The fixed mode's dam break: scenes/dam_break.yaml's column (0.5 x 0.6 x 0.5 m in a
// 1.6 x 0.8 x 0.5 m tank) at 10K particles; larger counts widen column and tank at the same
// spacing, so the column stays 24 layers deep: a depth 4 iterations at 2 substeps hold, where a
// deeper column bounces and erupts.
Scene dam_break_with(std::size_t particles) {
  constexpr double kBaseParticles = 10000;
  const double spacing = std::cbrt(0.5 * 0.6 * 0.5 / kBaseParticles);
  const double widen = std::sqrt(std::max(1.0, static_cast<double>(particles) / kBaseParticles));
  const double shrink = static_cast<double>(particles) < kBaseParticles
                            ? std::cbrt(static_cast<double>(particles) / kBaseParticles) : 1.0;  // fewer: finer lattice of the same column
  Scene s;
  s.name = "bench_dam_break";
  s.source = "bench";
  s.domain.box = {{0, 0, 0}, {1.6 * widen, 0.8, 0.5 * widen}};
  FluidVolume column;
  column.box = {{0, 0, 0}, {0.5 * widen, 0.6, 0.5 * widen}};
  s.fluid = {column};
  s.output.fps = 30;
  s.output.particles = false;
  s.solver.substeps = 2;
  s.solver.iterations = 4;
  s.solver.particle_spacing = spacing / shrink;
  s.solver.kernel_radius = 2 * s.solver.particle_spacing;
  return resolve_solver_defaults(s);
}

void bench_fixed(std::size_t target, int frames_arg, const std::string& device, bool whitewater) {
  const Scene scene = with_whitewater(dam_break_with(target), whitewater);
  // The count as the solver will fill it, for the frames to time (the fill checks first).
  std::size_t n = 0;
  try {
    n = fill_lattice_for_device(scene, choose_device(device)).positions.size();
  } catch (const SceneError& e) {
    throw size_refused(target, e);
  }
  // One frame (2 steps) before measuring: the collapse starts, kernels are compiled and cached.
  // The timed pass reads nothing back between frames; the profiled pass reads each frame to
  // record the flow (device times do not count the reads).
  FlowRecord flow;
  auto measure = [&](bool profiling, int frames) {
    ClContext cl(device, profiling);
    Solver solver(scene, cl);
    if (profiling) flow.add(scene, solver, solver.read_frame(0));
    solver.advance_frame();
    solver.read_frame(1);
    solver.profile().clear();
    const auto start = std::chrono::steady_clock::now();
    for (int f = 0; f < frames; ++f) {
      solver.advance_frame();
      if (profiling) flow.add(scene, solver, solver.read_frame(f + 2));
    }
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
  measure(true, frames);
  std::printf("  device memory estimate %.0f MiB, peak resident memory so far %.0f MiB = %.0f bytes a particle\n",
              estimate_device_memory(scene, n) / 1048576.0, peak_rss_mib(), peak_rss_mib() * 1048576.0 / n);
  flow.print();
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
  CLI::App* sub = app.add_subcommand("bench", "Benchmark the solver on dam breaks at several particle counts");
  sub->footer("--mode accuracy (default): one simulated second (--seconds) of a 0.8 x 1.0 x 1.0 m block in a\n"
              "2 x 1.5 x 1 m tank at the defaults (CFL substeps, iterations until 0.7% mean compression): wall\n"
              "seconds per simulated second, particle-steps/s, steps, iterations, peak compression, bytes a particle.\n"
              "--mode fixed: 4 iterations, 2 substeps per frame at 30 fps on scenes/dam_break.yaml's column, 24\n"
              "layers deep at every size (wider for more particles); steps/s and each kernel's share of device time\n"
              "(OpenCL profiling events, a second pass). Both print the flow's energy and compression and say\n"
              "NOT HELD when the flow gained energy or packed particles. --whitewater adds spray, foam and bubbles.\n"
              "No files are written.");
  sub->add_option("--sizes", *sizes, "Particle counts, comma separated (k and m suffixes)")->capture_default_str();
  sub->add_option("--frames", args->frames, "--mode fixed: frames to time per size (default: about 2 million particle-frames)")
      ->check(CLI::Range(1, 100000));
  sub->add_option("--device", args->device, "OpenCL device id as `pbf devices` lists it");
  sub->add_option("--mode", args->mode, "accuracy: the default solver at equal accuracy; fixed: fixed iterations")
      ->check(CLI::IsMember({"accuracy", "fixed"}))
      ->capture_default_str();
  sub->add_option("--seconds", args->seconds, "--mode accuracy: simulated seconds per size")
      ->check(CLI::Range(0.01, 100.0))
      ->capture_default_str();
  sub->add_flag("--whitewater", args->whitewater,
                "Turn whitewater on at its defaults (its kernels then show in --mode fixed's shares)");
  commands.push_back({sub, [args, sizes] {
                        args->sizes = parse_sizes(*sizes);
                        for (std::size_t n : args->sizes) {
                          if (args->mode == "accuracy") bench_accuracy(n, args->seconds, args->device, args->whitewater);
                          else bench_fixed(n, args->frames, args->device, args->whitewater);
                        }
                        return 0;
                      }});
}

}  // namespace pbf::app
