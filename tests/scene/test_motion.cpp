// Where particles go, frame to frame: point i of every written frame is particle i (two blocks
// thrown apart at different velocities, followed through the VTU files), and every wall
// animation moves the wall the solver collides with.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "pbf/cl.hpp"
#include "pbf/io.hpp"
#include "pbf/run.hpp"
#include "pbf/scene.hpp"
#include "pbf/solver.hpp"
#include "support/particles.hpp"
#include "support/temp_dir.hpp"

using namespace pbf;
using namespace pbf::test;

namespace {

double distance(const ParticleFrame& a, std::size_t i, const ParticleFrame& b, std::size_t j) {
  double d2 = 0;
  for (int c = 0; c < 3; ++c) {
    const double d = double(a.positions[3 * i + c]) - b.positions[3 * j + c];
    d2 += d * d;
  }
  return std::sqrt(d2);
}

}  // namespace

TEST_CASE("point i of every frame is particle i: two blocks thrown apart keep their ids", "[scene][ids]") {
  // No gravity, nothing touched: each block flies as a rigid lattice at its own velocity.
  const Scene scene = load_scene_from_string(R"(name: ids
output: { fps: 30, frames: 6 }
solver: { particle_spacing: 0.05, gravity: [0, 0, 0] }
domain: { min: [0, 0, 0], max: [2.0, 0.8, 0.5] }
fluid:
  - box: { min: [0.2, 0.1, 0.1], max: [0.5, 0.3, 0.4] }
    velocity: [1, 0, 0]
  - box: { min: [1.3, 0.1, 0.1], max: [1.6, 0.3, 0.4] }
    velocity: [-0.5, 0.5, 0]
)",
                                             "ids.yaml");
  const fs::path dir = fresh_dir("ids");
  RunOptions options;
  options.output_dir = dir;
  run_scene(scene, options);

  std::vector<ParticleFrame> frames;
  for (int f = 0; f <= 6; ++f) frames.push_back(read_vtu(dir / "particles" / frame_file_name("ids", f, "vtu")));
  const std::size_t n = frames[0].size();
  REQUIRE(n == 2 * 6 * 4 * 6);
  const std::size_t first_block = n / 2;  // the lattice fills the volumes in the order they are listed
  const double dt = 1.0 / scene.output.fps, s = scene.solver.particle_spacing;

  for (int f = 0; f < 6; ++f) {
    const ParticleFrame &a = frames[f], &b = frames[f + 1];
    REQUIRE(b.size() == n);
    double v_max = 0;
    for (std::size_t i = 0; i < n; ++i) v_max = std::max({v_max, speed(a, i), speed(b, i)});
    std::size_t jumps = 0, off_course = 0, wrong_block = 0;
    for (std::size_t i = 0; i < n; ++i) {
      CHECK(b.ids[i] == i);
      // Continuity: no particle moves further in a frame than the fastest one can.
      if (distance(a, i, b, i) > v_max * dt + 0.1 * s) ++jumps;
      // Its own velocity carries it: x(f + 1) = x(f) + dt (v(f) + v(f + 1)) / 2, within a fifth of a
      // spacing (surface particles are pulled in a little in the first frame).
      for (int c = 0; c < 3; ++c) {
        const double mean_v = 0.5 * (double(a.velocities[3 * i + c]) + b.velocities[3 * i + c]);
        if (std::abs(b.positions[3 * i + c] - a.positions[3 * i + c] - mean_v * dt) > 0.2 * s) ++off_course;
      }
      // And it stays in its own block: the volume it started in, carried by its initial velocity.
      const double t = (f + 1) * dt;
      const Box start = i < first_block ? Box{{0.2, 0.1, 0.1}, {0.5, 0.3, 0.4}} : Box{{1.3, 0.1, 0.1}, {1.6, 0.3, 0.4}};
      const Vec3 v0 = i < first_block ? Vec3{1, 0, 0} : Vec3{-0.5, 0.5, 0};
      for (int c = 0; c < 3; ++c) {
        const double x = b.positions[3 * i + c] - v0[c] * t;
        if (x < start.min[c] - s || x > start.max[c] + s) {
          ++wrong_block;
          break;
        }
      }
    }
    INFO("frame " << f << " -> " << f + 1 << ", fastest particle " << v_max << " m/s");
    CHECK(jumps == 0);
    CHECK(off_course == 0);
    CHECK(wrong_block == 0);
  }
}

TEST_CASE("every wall animation moves the wall the fluid collides with", "[scene][animation]") {
  ClContext cl("", false);
  for (const char* type : {"sine", "ramp", "compress"}) {
    for (const char* wall : {"min_x", "max_x", "min_z", "max_z", "both_x", "both_z"}) {
      // A pool filling the floor, so whichever wall moves in pushes fluid; half a period.
      const Scene scene = resolve_solver_defaults(load_scene_from_string(
          std::string("name: walls\noutput: { fps: 30, frames: 6 }\nsolver: { particle_spacing: 0.05 }\n"
                      "domain:\n  min: [0, 0, 0]\n  max: [0.6, 0.6, 0.6]\n  animation: { type: ") +
              type + ", wall: " + wall + ", amplitude: 0.1, period: 0.4 }\n" +
              "fluid:\n  - box: { min: [0, 0, 0], max: [0.6, 0.15, 0.6] }\n",
          "walls.yaml"));
      Solver solver(scene, cl);
      double pushed = 0;  // how far the moving wall went into where fluid started
      for (int f = 1; f <= 6; ++f) {
        solver.advance_frame();
        const ParticleFrame frame = solver.read_frame(f);
        const Box box = domain_box_at(scene, solver.time());
        std::size_t outside = 0;
        for (std::size_t i = 0; i < frame.size(); ++i)
          for (int a = 0; a < 3; ++a) {
            const float x = frame.positions[3 * i + a];
            if (x < static_cast<float>(box.min[a]) - 1e-5f || x > static_cast<float>(box.max[a]) + 1e-5f) ++outside;
          }
        INFO(type << " " << wall << ", frame " << f << ": walls x [" << box.min[0] << ", " << box.max[0] << "], z ["
                  << box.min[2] << ", " << box.max[2] << "]");
        CHECK(outside == 0);
        pushed = std::max({pushed, box.min[0], 0.6 - box.max[0], box.min[2], 0.6 - box.max[2]});
      }
      INFO(type << " " << wall);
      CHECK(pushed > 0.04);  // every type moves at least 4 cm in half a period of 0.4 s at 0.1 m
    }
  }
}

TEST_CASE("initial velocities that would cross the domain in one step are the scene's, not a divergence",
          "[scene][divergence]") {
  // 3.2 m/s at one step per second in a 0.6 m box: the walls stop it at once, nothing diverged.
  const Scene scene = load_scene_from_string(R"(name: fast_start
output: { fps: 1, frames: 2 }
solver: { particle_spacing: 0.05, substeps: 1 }
domain: { min: [0, 0, 0], max: [0.6, 0.5, 0.4] }
fluid:
  - box: { min: [0, 0, 0], max: [0.3, 0.3, 0.4] }
    velocity: [3, 0, 1]
)",
                                             "fast_start.yaml");
  const fs::path dir = fresh_dir("fast-start");
  RunOptions options;
  options.output_dir = dir;
  CHECK_NOTHROW(run_scene(scene, options));
  CHECK(list_frames(dir / "particles", "fast_start", "vtu") == std::vector<int>{0, 1, 2});
}
