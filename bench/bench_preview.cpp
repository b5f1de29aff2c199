/// @file bench_preview.cpp
/// @brief pbf-bench-preview: seconds per preview frame (render, PNG write) for synthetic
/// dam-break-like frames of a given particle count. Run through scripts/dev/bench_preview.sh.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "pbf/io.hpp"
#include "pbf/preview.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// The seed's dam-break tank with a column of water on the left, as after a few frames: the
/// column slumps into a wedge running right along the floor; positions jittered so sprites overlap as in a real
/// frame rather than on a lattice. Spacing is chosen so the column holds about `count` particles.
struct Synthetic {
  pbf::Scene scene;
  pbf::ParticleFrame frame;
};

Synthetic dam_break(std::size_t count, int width, int height) {
  Synthetic s;
  s.scene.name = "bench";
  s.scene.domain.box = {{0, 0, 0}, {1.6, 0.8, 0.6}};
  s.scene.output.preview.width = width;
  s.scene.output.preview.height = height;
  const double column[3] = {0.5, 0.6, 0.6};
  const double spacing = std::cbrt(column[0] * column[1] * column[2] / static_cast<double>(count));
  s.scene.solver.particle_spacing = spacing;

  unsigned state = 12345;  // a fixed LCG: the same frame on every run
  auto jitter = [&state, spacing] {
    state = state * 1664525u + 1013904223u;
    return (static_cast<double>(state >> 8) / (1u << 24) - 0.5) * 0.3 * spacing;
  };
  s.frame.frame = 10;
  s.frame.time = 10 / 30.0;
  for (std::size_t i = 0; i < count; ++i) {
    // Fill the column on the lattice, then shear it: higher particles have moved further right.
    const std::size_t nx = static_cast<std::size_t>(column[0] / spacing) + 1;
    const std::size_t ny = static_cast<std::size_t>(column[1] / spacing) + 1;
    const double u = (i % nx + 0.5) * spacing;
    const double v = ((i / nx) % ny + 0.5) * spacing;
    const double w = (static_cast<double>(i / (nx * ny)) + 0.5) * spacing;
    // Collapse the column into a wedge: the bottom runs out along the floor, fastest at the front.
    const double s_height = std::min(v / column[1], 1.0);
    const double s_out = u / column[0];
    const float p[3] = {static_cast<float>(u * (1 + 1.8 * (1 - s_height)) + jitter()),
                        static_cast<float>(v * (1 - 0.45 * s_out) + jitter()),
                        static_cast<float>(std::min(w, 0.59) + jitter())};
    const float vel[3] = {static_cast<float>(3.5 * (1 - s_height) * s_out), static_cast<float>(-0.8 * s_height * s_out),
                          0.0f};
    s.frame.positions.insert(s.frame.positions.end(), p, p + 3);
    s.frame.velocities.insert(s.frame.velocities.end(), vel, vel + 3);
    s.frame.densities.push_back(1000.0f);
    s.frame.ids.push_back(static_cast<std::uint32_t>(i));
  }
  return s;
}

struct Options {
  std::vector<std::size_t> counts;
  int width = 1280, height = 720, frames = 5;
  std::string sample;  ///< write one PNG of the first count here
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const char* value = argv[i + 1];
    if (key == "--particles") o.counts.push_back(std::strtoull(value, nullptr, 10));
    else if (key == "--width") o.width = std::atoi(value);
    else if (key == "--height") o.height = std::atoi(value);
    else if (key == "--frames") o.frames = std::atoi(value);
    else if (key == "--sample") o.sample = value;
    else {
      std::fprintf(stderr, "usage: pbf-bench-preview [--particles N]... [--width W] [--height H] "
                           "[--frames K] [--sample out.png]\n");
      std::exit(2);
    }
  }
  if (o.counts.empty()) o.counts = {100000, 1000000};
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  const auto setup = Clock::now();
  pbf::PreviewRenderer renderer;
  std::printf("renderer setup (context + shaders): %.3f s\n", seconds_since(setup));
  const std::filesystem::path scratch = std::filesystem::temp_directory_path() / "pbf-bench-preview.png";

  for (std::size_t count : o.counts) {
    const Synthetic s = dam_break(count, o.width, o.height);
    renderer.render(s.scene, s.frame);  // warm-up: first use of buffers at this size
    double render = 0, png = 0;
    for (int f = 0; f < o.frames; ++f) {
      auto start = Clock::now();
      const pbf::Image image = renderer.render(s.scene, s.frame);
      render += seconds_since(start);
      start = Clock::now();
      pbf::write_png(image, scratch);
      png += seconds_since(start);
    }
    std::printf("%8zu particles at %dx%d: %.3f s/frame (render %.3f + png %.3f), %d frames\n", count, o.width,
                o.height, (render + png) / o.frames, render / o.frames, png / o.frames, o.frames);
    if (!o.sample.empty() && count == o.counts.front()) pbf::write_png(renderer.render(s.scene, s.frame), o.sample);
  }
  std::filesystem::remove(scratch);
  return 0;
}
