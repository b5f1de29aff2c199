// pbf-bench-emitters SCENE [FRAMES]: steps per second of a scene with its emitters and sinks, and
// of the same scene without them, in the fixed mode (4 iterations, 2 substeps per frame), and the
// device time per step of what emitters and sinks add (OpenCL profiling events, a second pass).
// scripts/dev/bench_emitters.sh runs it on scenes/fountain.yaml.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "pbf/cl.hpp"
#include "pbf/scene.hpp"
#include "pbf/solver.hpp"

namespace {

using namespace pbf;

void measure(const Scene& scene, int frames, const char* label) {
  for (bool profiling : {false, true}) {
    ClContext cl("", profiling);
    Solver solver(scene, cl);
    solver.advance_frame();  // kernels compiled and cached before timing
    solver.read_frame(1);
    solver.profile().clear();
    double particle_steps = 0;
    const auto start = std::chrono::steady_clock::now();
    for (int f = 0; f < frames; ++f) {
      solver.advance_frame();
      particle_steps += static_cast<double>(solver.num_particles()) * scene.solver.substeps;
    }
    solver.read_frame(frames + 1);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double steps = static_cast<double>(frames) * scene.solver.substeps;
    if (!profiling) {
      std::printf("%-26s %7.1f steps/s  %.3g particle-steps/s  mean %.0f particles, %zu at the end\n", label,
                  steps / seconds, particle_steps / seconds, particle_steps / steps, solver.num_particles());
      continue;
    }
    double total = 0, added = 0;
    for (const auto& [name, t] : solver.profile().seconds()) {
      total += t;
      if (name == "emit_particles" || name == "set_live_count" || name == "copy_count") {
        added += t;
        std::printf("    %-24s %8.4f ms/step\n", name.c_str(), 1e3 * t / steps);
      }
    }
    std::printf("    %-24s %8.4f ms/step of %.3f ms/step device time (%.2f%%)\n", "emitters and sinks", 1e3 * added / steps,
                1e3 * total / steps, total > 0 ? 100 * added / total : 0);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: pbf-bench-emitters SCENE [FRAMES]\n");
    return 2;
  }
  try {
    Scene scene = resolve_solver_defaults(load_scene(argv[1]));
    scene.solver.substeps = 2;
    scene.solver.iterations = 4;
    const int frames = argc > 2 ? std::atoi(argv[2]) : 60;
    measure(scene, frames, "with emitters and sinks");
    scene.emitters.clear();
    scene.sinks.clear();
    measure(scene, frames, "without");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pbf-bench-emitters: %s\n", e.what());
    return 1;
  }
  return 0;
}
