// Emitters and sinks, through whole runs: the injected volume against the requested rate, the
// particle count against what was injected and what the sinks took, unique ids that are never
// reused, bitwise determinism and resume identity, and bad input refused with its position; each
// shape against its own geometry: a disc, box and sphere only inside their start..end window, at
// their velocity, and sinks of both shapes taking exactly what enters them.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <algorithm>
#include <cstdio>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "pbf/checkpoint.hpp"
#include "pbf/cl.hpp"
#include "pbf/io.hpp"
#include "pbf/preview.hpp"
#include "pbf/surface.hpp"
#include "pbf/run.hpp"
#include "pbf/scene.hpp"
#include "pbf/solver.hpp"
#include "support/files.hpp"
#include "support/particles.hpp"
#include "support/run_into.hpp"
#include "support/run_pbf.hpp"
#include "support/temp_dir.hpp"

#if PBF_WITH_OPENVDB
#include <openvdb/openvdb.h>
#endif

using namespace pbf;
using namespace pbf::test;

namespace {

ParticleFrame frame_of(const Scene& scene, const fs::path& dir, int f) {
  return read_vtu(dir / "particles" / frame_file_name(scene.name, f, "vtu"));
}

// A jet without gravity along +x from a disc of radius r (spacing 0.04), 4 fixed substeps per
// frame; `extra` adds sections (sinks). One resting particle sits out of the way.
Scene jet(double radius, const std::string& extra = "", const std::string& fluid_box = "[0.92, 0, 0], max: [0.96, 0.04, 0.04]") {
  return load_scene_from_string(R"(name: jet
output: { fps: 30, frames: 15 }
solver: { particle_spacing: 0.04, gravity: [0, 0, 0], substeps: 4 }
domain: { min: [0, 0, 0], max: [1.0, 1.0, 1.0] }
fluid:
  - box: { min: )" + fluid_box + R"( }
emitters:
  - disc: { center: [0.1, 0.5, 0.5], normal: [1, 0, 0], radius: )" + std::to_string(radius) + R"( }
    speed: 1
)" + extra, "jet.yaml");
}

// Frames 0..frames of the scene from the solver itself (no files); `capacity` gets the device's
// particle capacity.
std::vector<ParticleFrame> simulate(const Scene& scene, std::size_t* capacity = nullptr) {
  static ClContext cl("", false);
  Solver solver(scene, cl);
  if (capacity) *capacity = solver.capacity();
  std::vector<ParticleFrame> frames{solver.read_frame(0)};
  for (int f = 1; f <= scene.output.frames; ++f) {
    solver.advance_frame();
    frames.push_back(solver.read_frame(f));
  }
  return frames;
}

double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 minus(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double norm(const Vec3& a) { return std::sqrt(dot3(a, a)); }

}  // namespace

TEST_CASE("an emitter injects its requested rate x time within one lattice layer, in every frame", "[scene][emitters]") {
  const double s = 0.04;
  SECTION("a disc: pi r^2 |v| per second") {
    const double r = 0.4;  // 10 spacings: the lattice covers the disc's area within 1%
    const Scene scene = jet(r);
    const fs::path dir = fresh_dir("disc-rate");
    run_into(scene, dir);
    const double layer = M_PI * r * r * s;  // one lattice layer of the jet, m^3
    for (int f = 0; f <= scene.output.frames; ++f) {
      const double t = f / scene.output.fps;
      const ParticleFrame frame = frame_of(scene, dir, f);
      const double injected = (static_cast<double>(frame.size()) - 1) * s * s * s;
      INFO("frame " << f << ": " << frame.size() << " particles, injected " << injected << " m^3, requested "
                    << M_PI * r * r * 1.0 * t << " m^3");
      CHECK(std::abs(injected - M_PI * r * r * 1.0 * t) <= layer);
    }
    // 15 frames at 1 m/s: the jet holds about half a metre of layers.
    CHECK(frame_of(scene, dir, 15).size() > 12 * 317);
  }
  SECTION("a box on the lattice: its volume per extent / |v|") {
    // 0.2 m on a side, on lattice boundaries: 5 x 5 x 5 points, refilled every 0.2 m of travel.
    Scene scene = load_scene_from_string(R"(name: box_source
output: { fps: 30, frames: 15 }
solver: { particle_spacing: 0.04, gravity: [0, 0, 0], substeps: 4 }
domain: { min: [0, 0, 0], max: [1.0, 1.0, 1.0] }
fluid:
  - box: { min: [0.96, 0, 0], max: [1.0, 0.04, 0.04] }
emitters:
  - box: { min: [0.08, 0.4, 0.4], max: [0.28, 0.6, 0.6] }
    velocity: [1.5, 0, 0]
)", "box.yaml");
    const fs::path dir = fresh_dir("box-rate");
    run_into(scene, dir);
    const double volume = 0.2 * 0.2 * 0.2, rate = volume * 1.5 / 0.2;
    for (int f = 0; f <= scene.output.frames; ++f) {
      const double t = f / scene.output.fps;
      const double injected = (static_cast<double>(frame_of(scene, dir, f).size()) - 1) * s * s * s;
      INFO("frame " << f << ": injected " << injected << " m^3, requested " << rate * t);
      CHECK(std::abs(injected - rate * t) <= volume);  // one batch
    }
  }
}

TEST_CASE("the particle count is injected minus sunk, and ids stay unique and are never reused", "[scene][emitters]") {
  // The jet runs into a sink filling the far half of the tank, where the only initial fluid
  // sits: a sink takes fluid that starts inside it too, so frame 0 is empty.
  Scene scene = jet(0.2, "sinks:\n  - box: { min: [0.5, 0, 0], max: [1.2, 1, 1] }\n");
  scene.output.frames = 30;
  const fs::path dir = fresh_dir("sink-count");
  run_into(scene, dir);
  const double s = 0.04, v = 1.0, dt = 1.0 / 120;
  const std::size_t per_layer = 81;  // lattice points within 5 spacings of the disc's centre
  std::set<std::uint32_t> seen, gone;
  std::map<std::uint32_t, float> last_x;
  std::uint32_t highest = 0;
  for (int f = 0; f <= scene.output.frames; ++f) {
    const ParticleFrame frame = frame_of(scene, dir, f);
    INFO("frame " << f << ": " << frame.size() << " particles");
    // Injected by the frame's last step (layers are born every s / v from t = 0).
    const double last_step = f / scene.output.fps - dt;
    const std::size_t injected = f == 0 ? 0 : per_layer * static_cast<std::size_t>(std::floor(last_step * v / s + 1e-9) + 1);
    std::set<std::uint32_t> here;
    std::uint32_t new_ids = 0;
    for (std::size_t i = 0; i < frame.size(); ++i) {
      const std::uint32_t id = frame.ids[i];
      CHECK(here.insert(id).second);            // unique in the frame
      CHECK(gone.count(id) == 0);               // a sunk particle never comes back
      if (!seen.count(id)) {
        ++new_ids;
        CHECK((seen.empty() || id > highest));  // fresh ids only: above every id given out before
      }
      CHECK(id >= 1);
      CHECK(id <= injected);                    // ids 1..injected were given out
      CHECK(frame.positions[3 * i] < 0.5 + 0.5 * s);  // nothing deep in the sink
    }
    for (std::uint32_t id : seen)
      if (!here.count(id) && gone.insert(id).second) {
        // It left through the sink: last seen within a frame's travel of it.
        CHECK(last_x[id] >= 0.5 - v / scene.output.fps - s);
      }
    for (std::size_t i = 0; i < frame.size(); ++i) {
      seen.insert(frame.ids[i]);
      last_x[frame.ids[i]] = frame.positions[3 * i];
      highest = std::max(highest, frame.ids[i]);
    }
    // The initial particle (id 0) was taken at t = 0, before frame 0: every particle seen is an
    // injected one, and those the sink took were seen first (the jet takes 0.4 s to reach it).
    CHECK(frame.size() == injected - gone.size());
    CHECK(new_ids == injected - (seen.size() - new_ids));
    if (f >= 18)  // in steady flow the jet reaches 0.4 m from the disc to the sink: 10 layers
      CHECK(std::abs(static_cast<double>(frame.size()) - 10.0 * per_layer) <= per_layer);
  }
  CHECK(gone.size() > 500);  // the sink took most of what was injected
}

TEST_CASE("runs with an emitter, a sink and a moving collider are bitwise reproducible, and resumed chunks equal one long run",
          "[scene][emitters][determinism]") {
  // A jet arcing under gravity into a pool drained by a sink and stirred by a turning paddle; the
  // emitter stops mid-run.
  const Scene scene = load_scene_from_string(R"(name: spout
output: { fps: 30, frames: 16 }
solver: { particle_spacing: 0.04 }
domain: { min: [0, 0, 0], max: [0.8, 0.6, 0.4] }
fluid:
  - box: { min: [0, 0, 0], max: [0.8, 0.08, 0.4] }
emitters:
  - disc: { center: [0.1, 0.3, 0.2], normal: [1, 0.5, 0], radius: 0.06 }
    speed: 1.5
    end: 0.4
sinks:
  - box: { min: [0.6, 0, 0], max: [0.8, 0.05, 0.2] }
colliders:
  - box: { min: [0.35, 0.0, 0.18], max: [0.55, 0.12, 0.22] }
    animation:
      keys: [{ time: 0 }, { time: 1, rotate: [0, 180, 0] }]
)", "spout.yaml");
  const fs::path a = fresh_dir("spout-a"), b = fresh_dir("spout-b"), c = fresh_dir("spout-c");
  run_into(scene, a);
  run_into(scene, b);
  run_into(scene, c, FrameSpan{0, 7});
  const RunSummary resumed = run_into(scene, c, FrameSpan{8, 16}, true);
  REQUIRE(resumed.resumed_from == 7);
  // The count changed (emitted and sunk) across the chunk boundary.
  CHECK(frame_of(scene, a, 7).size() != frame_of(scene, a, 0).size());
  CHECK(frame_of(scene, a, 16).size() != frame_of(scene, a, 7).size());
  for (int f = 0; f <= 16; ++f) {
    const std::string name = frame_file_name(scene.name, f, "vtu");
    INFO(name);
    CHECK(read_file(a / "particles" / name) == read_file(b / "particles" / name));
    CHECK(read_file(a / "particles" / name) == read_file(c / "particles" / name));
  }
  const std::string last = frame_file_name(scene.name, 16, "pbfck");
  CHECK(read_file(a / "checkpoints" / last) == read_file(c / "checkpoints" / last));
}

TEST_CASE("the particle capacity: refused at load when too small or too large, at the frame the flow outgrows it",
          "[cli][emitters]") {
  const fs::path dir = fresh_dir("capacity");
  const std::string head = R"(name: capacity
output: { fps: 30, frames: 10 }
solver:
  particle_spacing: 0.04
  max_particles: )";
  const std::string body = R"(
domain: { min: [0, 0, 0], max: [1, 1, 1] }
fluid:
  - box: { min: [0, 0, 0], max: [0.2, 0.2, 0.2] }
emitters:
  - disc: { center: [0.5, 0.5, 0.5], normal: [1, 0, 0], radius: 0.1 }
    speed: 1
)";
  // 125 particles initially; the disc injects 21 every 0.04 s from t = 0: 9 x 21 by the last frame.
  auto write = [&](const std::string& name, const std::string& capacity, const std::string& extra) {
    const fs::path path = dir / name;
    std::ofstream(path) << head << capacity << body << extra;
    return path;
  };
  SECTION("below the initial fluid") {
    const fs::path scene = write("below_fluid.yaml", "100", "");
    for (const std::string command : {"validate", "run"}) {
      const fs::path cwd = fresh_dir("capacity-run");
      const CommandResult r = run_pbf(command + " " + shell_arg(scene), cwd);
      INFO(r.output);
      CHECK(r.status == 2);
      CHECK_THAT(r.output, Catch::Contains(scene.string() + ":5:18: solver.max_particles: expected at least the "
                                           "initial fluid's 125 particles, got 100"));
      CHECK(fs::is_empty(cwd));
    }
  }
  SECTION("below what the emitters bring, in a scene without sinks") {
    const fs::path scene = write("below_emitted.yaml", "200", "");
    const CommandResult r = run_pbf("run " + shell_arg(scene), fresh_dir("capacity-run"));
    INFO(r.output);
    CHECK(r.status == 2);
    CHECK_THAT(r.output, Catch::Contains(scene.string() + ":5:18: solver.max_particles: expected at least 314 (the initial 125 particles"));
  }
  SECTION("enough with its sink until the flow outgrows it: exit 1 at that frame, the frames before kept") {
    const fs::path scene = write("outgrown.yaml", "170", "sinks:\n  - sphere: { center: [0.9, 0.9, 0.9], radius: 0.05 }\n");
    const fs::path out = fresh_dir("capacity-out");
    const CommandResult v = run_pbf("validate " + shell_arg(scene));
    INFO(v.output);
    CHECK(v.status == 0);
    CHECK_THAT(v.output, Catch::Contains("capacity:    170 particles (solver.max_particles)"));
    const CommandResult r = run_pbf("run " + shell_arg(scene) + " -o " + shell_arg(out));
    INFO(r.output);
    CHECK(r.status == 1);
    CHECK_THAT(r.output, Catch::Contains("more than solver.max_particles (170)"));
    CHECK(fs::exists(out / "particles" / "capacity.0001.vtu"));
  }
  SECTION("emitters that would need 2^31 particles or more, refused at emitters before anything is allocated") {
    const fs::path scene = dir / "huge.yaml";
    std::ofstream(scene) << R"(output: { fps: 0.01, frames: 1000000 }
solver: { particle_spacing: 0.01 }
domain: { min: [0, 0, 0], max: [1, 1, 1] }
fluid:
  - box: { min: [0, 0, 0], max: [0.1, 0.1, 0.1] }
emitters:
  - disc: { center: [0.5, 0.5, 0.5], radius: 0.4 }
    speed: 10000
)";
    const fs::path cwd = fresh_dir("capacity-run");
    const CommandResult r = run_pbf("run " + shell_arg(scene), cwd);
    INFO(r.output);
    CHECK(r.status == 2);
    CHECK_THAT(r.output, Catch::Contains(scene.string() + ":7:3: emitters: expected emitters injecting fewer than 2^31"));
    CHECK(fs::is_empty(cwd));
  }
  SECTION("auto: the initial fluid plus everything the emitters inject") {
    const fs::path scene = write("auto.yaml", "auto", "");
    const CommandResult r = run_pbf("validate " + shell_arg(scene));
    INFO(r.output);
    CHECK(r.status == 0);
    CHECK_THAT(r.output, Catch::Contains("capacity:    314 particles (auto"));
  }
}

TEST_CASE("emitters and sinks are part of the scene's physics, its capacity is not", "[scene][emitters]") {
  const Scene base = jet(0.2, "sinks:\n  - box: { min: [0.5, 0, 0], max: [1.2, 1, 1] }\n");
  Scene raised = base, faster = base, sink_moved = base;
  raised.solver.max_particles = 100000;  // a chunk that ran out of room may resume with more
  faster.emitters[0].velocity[0] = 1.5;
  sink_moved.sinks[0].box.min[0] = 0.6;
  CHECK(scene_hash(raised) == scene_hash(base));
  CHECK(scene_hash(faster) != scene_hash(base));
  CHECK(scene_hash(sink_moved) != scene_hash(base));
}

TEST_CASE("every output follows a count that changes per frame, empty frames included", "[scene][emitters]") {
  // The initial fluid lies in the sink (frames 0-2 are empty); the emitter starts at 0.1 s.
  const fs::path dir = fresh_dir("outputs"), scene = dir / "drain.yaml";
  std::ofstream(scene) << "name: drain\n"
                          "output:\n"
                          "  fps: 30\n"
                          "  frames: 8\n"
                          "  particles: { format: [vtu, ply] }\n"
                       << "  surface: { enabled: " << (surface_available() ? "true" : "false") << " }\n"
                       << "  preview: { enabled: " << (preview_available() ? "true" : "false") << ", width: 64, height: 48 }\n"
                       << R"(solver: { particle_spacing: 0.04 }
domain: { min: [0, 0, 0], max: [1.0, 1.0, 1.0] }
fluid:
  - box: { min: [0, 0, 0], max: [1.0, 0.2, 1.0] }
emitters:
  - disc: { center: [0.5, 0.8, 0.5], normal: [0, -1, 0], radius: 0.08 }
    speed: 1
    start: 0.1
sinks:
  - box: { min: [-1, -1, -1], max: [2, 0.3, 2] }
)";
  const fs::path out = dir / "out";
  const CommandResult r = run_pbf("run " + shell_arg(scene) + " -o " + shell_arg(out) + " --log-format json");
  INFO(r.output);
  REQUIRE(r.status == 0);
  std::map<int, std::size_t> logged;  // frame -> "particles" of its JSON line
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    int frame = -1;
    std::size_t particles = 0;
    const std::size_t at = line.find("\"particles\": ");
    if (std::sscanf(line.c_str(), "{\"frame\": %d,", &frame) == 1 && at != std::string::npos &&
        std::sscanf(line.c_str() + at, "\"particles\": %zu", &particles) == 1)
      logged[frame] = particles;
  }
  const StatsTable stats = StatsTable::load(out / "stats.csv");
  REQUIRE(stats.rows().size() == 9);
  const std::string pvd = read_file(out / "particles" / "drain.pvd");
  std::size_t datasets = 0;
  for (std::size_t at = pvd.find("<DataSet"); at != std::string::npos; at = pvd.find("<DataSet", at + 1)) ++datasets;
  CHECK(datasets == 9);
#if PBF_WITH_OPENVDB
  openvdb::initialize();
#endif
  std::set<std::size_t> counts;
  for (int f = 0; f <= 8; ++f) {
    INFO("frame " << f);
    const ParticleFrame vtu = read_vtu(out / "particles" / frame_file_name("drain", f, "vtu"));
    const ParticleFrame ply = read_ply(out / "particles" / frame_file_name("drain", f, "ply"));
    const std::size_t n = stats.rows()[static_cast<std::size_t>(f)].particles;
    counts.insert(n);
    CHECK(vtu.size() == n);
    CHECK(ply.size() == n);
    CHECK(logged[f] == n);
    CHECK(vtu.ids == ply.ids);
    CHECK(std::is_sorted(vtu.ids.begin(), vtu.ids.end()));
    if (f <= 2) CHECK(n == 0);
#if PBF_WITH_OPENVDB
    openvdb::io::File file((out / "surface" / frame_file_name("drain", f, "vdb")).string());
    file.open();
    const openvdb::GridBase::Ptr surface = file.readGrid("surface");
    CHECK((surface->activeVoxelCount() > 0) == (n > 0));  // an empty frame gives an empty level set
    file.close();
#endif
    if (preview_available()) CHECK(read_png(out / "preview" / frame_file_name("drain", f, "png")).width == 64);
  }
  CHECK(counts.size() >= 5);  // the count changed from frame to frame
}

TEST_CASE("a frame redone for longer neighbor lists injects its batches once, and stays reproducible",
          "[scene][emitters][determinism]") {
  // A box emitter inside a resting pool puts a batch onto the pool's own lattice points at
  // 0.05 s: twice the neighbors, so frame 2's lists overflow, grow, and the frame is redone.
  const Scene scene = load_scene_from_string(R"(name: grow
output: { fps: 30, frames: 6 }
solver: { particle_spacing: 0.04 }
domain: { min: [0, 0, 0], max: [0.6, 0.6, 0.4] }
fluid:
  - box: { min: [0, 0, 0], max: [0.6, 0.2, 0.4] }
emitters:
  - box: { min: [0.2, 0.04, 0.12], max: [0.4, 0.16, 0.28] }
    velocity: [0, 0.5, 0]
    start: 0.05
    end: 0.1
)", "grow.yaml");
  std::vector<std::string> notes;
  RunOptions options;
  options.on_note = [&](const std::string& note) { notes.push_back(note); };
  const fs::path a = fresh_dir("grow-a"), b = fresh_dir("grow-b");
  options.output_dir = a;
  run_scene(scene, options);
  REQUIRE(std::any_of(notes.begin(), notes.end(), [](const std::string& n) {
    return n.find("frame 2: neighbor lists grew") != std::string::npos;
  }));
  // 750 particles at rest, one batch of 5 x 3 x 4: ids 0..809, each once.
  const ParticleFrame last = frame_of(scene, a, 6);
  REQUIRE(last.size() == 810);
  for (std::size_t i = 0; i < last.size(); ++i) CHECK(last.ids[i] == i);
  run_into(scene, b, FrameSpan{0, 1});
  CHECK(run_into(scene, b, FrameSpan{2, 6}, true).resumed_from == 1);
  for (int f = 0; f <= 6; ++f) {
    const std::string name = frame_file_name(scene.name, f, "vtu");
    INFO(name);
    CHECK(read_file(a / "particles" / name) == read_file(b / "particles" / name));
  }
}

TEST_CASE("a disc injects pi r^2 x speed per second between start and end, nothing outside its window, all along "
          "its normal at its speed",
          "[scene][emitters][window]") {
  // A nozzle of radius 10 spacings tilted 45 degrees, on from 0.1 to 0.3 s, in an empty tank
  // without gravity: every particle keeps the velocity it left with. One resting particle (id 0)
  // sits in a far corner, since a scene needs fluid.
  const Scene scene = load_scene_from_string(R"(name: nozzle
output: { fps: 30, frames: 15 }
solver: { particle_spacing: 0.04, gravity: [0, 0, 0], substeps: 4 }
domain: { min: [0, 0, 0], max: [1.6, 1.6, 1.2] }
fluid:
  - box: { min: [1.52, 0, 0], max: [1.56, 0.04, 0.04] }
emitters:
  - disc: { center: [0.45, 0.45, 0.6], normal: [1, 1, 0], radius: 0.4 }
    speed: 1.5
    start: 0.1
    end: 0.3
)",
                                             "nozzle.yaml");
  const double s = 0.04, r = 0.4, speed = 1.5, start = 0.1, end = 0.3, fps = 30;
  const Vec3 centre{0.45, 0.45, 0.6}, normal{std::sqrt(0.5), std::sqrt(0.5), 0};
  std::size_t capacity = 0;
  const std::vector<ParticleFrame> frames = simulate(scene, &capacity);
  const double layer = M_PI * r * r * s;  // m^3
  for (int f = 0; f <= scene.output.frames; ++f) {
    const ParticleFrame& frame = frames[static_cast<std::size_t>(f)];
    const double t = f / fps, on = std::clamp(t - start, 0.0, end - start);
    const double injected = (static_cast<double>(frame.size()) - 1) * s * s * s, requested = M_PI * r * r * speed * on;
    INFO("frame " << f << " (t = " << t << "): " << frame.size() << " particles, injected " << injected
                  << " m^3, requested " << requested << " m^3");
    if (t <= start) CHECK(frame.size() == 1);  // nothing before start
    // pi r^2 x speed x time on, within one layer and the lattice's 1% share of the disc's area
    CHECK(std::abs(injected - requested) <= layer + 0.01 * requested);
    if (t >= end + 1 / fps) CHECK(frame.size() == frames.back().size());  // nothing after end
    std::size_t off_axis = 0, off_velocity = 0, off_window = 0, off_layer = 0;
    for (std::size_t i = 0; i < frame.size(); ++i) {
      if (frame.ids[i] == 0) continue;
      const Vec3 x = position(frame, i), d = minus(x, centre);
      const double along = dot3(d, normal);
      const Vec3 radial{d[0] - along * normal[0], d[1] - along * normal[1], d[2] - along * normal[2]};
      off_axis += norm(radial) > r + 1e-4;
      for (int a = 0; a < 3; ++a) off_velocity += std::abs(frame.velocities[3 * i + a] - speed * normal[a]) > 1e-3 * speed;
      // Born in [start, end): at speed x its age from the disc, the oldest left at start.
      off_window += along < speed * (t - std::min(t, end)) - 1e-4 || along > speed * (t - start) + 1e-4;
      // Layers a spacing apart, counted from the first.
      const double behind = (speed * (t - start) - along) / s;
      off_layer += std::abs(behind - std::round(behind)) > 1e-2;
    }
    CHECK(off_axis == 0);
    CHECK(off_velocity == 0);
    CHECK(off_window == 0);
    CHECK(off_layer == 0);
  }
  // 0.2 s at 1.5 m/s from a disc of 0.5 m^2: about 2,400 particles, all the capacity auto allocated.
  CHECK(frames.back().size() > 2000);
  CHECK(capacity == frames.back().size());
}

TEST_CASE("box and sphere emitters inject their lattice volume every (extent + spacing) / |v| between start and end, "
          "at their velocity",
          "[scene][emitters][window]") {
  struct Case {
    std::string shape;  // the emitter's YAML shape
    Vec3 velocity;
    double batch;       // the shape's volume in particles: lattice points inside it
    double tolerance;   // of the lattice count against it
    double interval;    // s between batches: its extent along v, plus a spacing, over |v|
    bool (*inside)(const Vec3&);
  };
  const double s = 0.04, start = 0.05, end = 0.4, fps = 30, dt = 1 / (fps * 4);
  // A 0.2 m cube on lattice boundaries (5 x 5 x 5 points) and a ball of 0.2 m radius centred on a
  // lattice point (poles on the lattice, 2 x 0.2 m of extent).
  const Case box{"box: { min: [0.08, 0.4, 0.4], max: [0.28, 0.6, 0.6] }", {1.5, 0, 0}, 125, 0, 0.2 / 1.5,
                 [](const Vec3& x) {
                   return x[0] > 0.08 && x[0] < 0.28 && x[1] > 0.4 && x[1] < 0.6 && x[2] > 0.4 && x[2] < 0.6;
                 }};
  const Case sphere{"sphere: { center: [0.3, 0.5, 0.5], radius: 0.2 }", {2, 0, 0}, 4 * M_PI / 3 * 125, 0.03,
                    (0.4 + s) / 2, [](const Vec3& x) { return norm(minus(x, {0.3, 0.5, 0.5})) <= 0.2 + 1e-4; }};
  for (const Case& c : {box, sphere}) {
    const Scene scene = load_scene_from_string(R"(name: volume_source
output: { fps: 30, frames: 15 }
solver: { particle_spacing: 0.04, gravity: [0, 0, 0], substeps: 4 }
domain: { min: [0, 0, 0], max: [2.0, 1.0, 1.0] }
fluid:
  - box: { min: [1.92, 0, 0], max: [1.96, 0.04, 0.04] }
emitters:
  - )" + c.shape + "\n    velocity: [" + std::to_string(c.velocity[0]) + ", 0, 0]\n    start: 0.05\n    end: 0.4\n",
                                               "volume_source.yaml");
    std::size_t capacity = 0;
    const std::vector<ParticleFrame> frames = simulate(scene, &capacity);
    // The batches born by each frame's last step: at start + j x interval, before end.
    auto births_by = [&](double t) {
      int b = 0;
      while (start + b * c.interval <= t - dt + 1e-9 && start + b * c.interval < end) ++b;
      return b;
    };
    // One batch's size, from the first frame that has exactly one.
    int first = 0;
    while (births_by(first / fps) == 0) ++first;
    REQUIRE(births_by(first / fps) == 1);
    const double batch = static_cast<double>(frames[static_cast<std::size_t>(first)].size()) - 1;
    INFO(c.shape << ": " << batch << " particles a batch, " << c.batch << " inside the shape");
    CHECK(std::abs(batch - c.batch) <= c.tolerance * c.batch);
    for (int f = 0; f <= scene.output.frames; ++f) {
      const ParticleFrame& frame = frames[static_cast<std::size_t>(f)];
      const double t = f / fps;
      INFO("frame " << f << " (t = " << t << "): " << frame.size() << " particles, " << births_by(t) << " batches due");
      CHECK(static_cast<double>(frame.size()) - 1 == batch * births_by(t));
      std::size_t off_velocity = 0, outside = 0;
      for (std::size_t i = 0; i < frame.size(); ++i) {
        if (frame.ids[i] == 0) continue;
        for (int a = 0; a < 3; ++a) off_velocity += std::abs(frame.velocities[3 * i + a] - c.velocity[a]) > 1e-3;
        // In one batch's shape, carried from the emitter by the velocity for the batch's age.
        bool in_a_batch = false;
        const Vec3 x = position(frame, i);
        for (int b = 0; b < births_by(t); ++b) {
          const double age = t - (start + b * c.interval);
          in_a_batch = in_a_batch || c.inside({x[0] - c.velocity[0] * age, x[1], x[2]});
        }
        outside += !in_a_batch;
      }
      CHECK(off_velocity == 0);
      CHECK(outside == 0);
    }
    CHECK(births_by(scene.output.frames / fps) >= 2);
    CHECK(capacity == frames.back().size());  // auto: the initial particle and every batch of the window
  }
}

TEST_CASE("a sink, sphere or box, removes every particle whose path enters it and none other, fluid inside it at t = 0 "
          "included",
          "[scene][emitters][sinks]") {
  // A jet (radius 5 spacings, 81 points a layer) along +x without gravity through a sink on its
  // axis that only its core meets: a sphere of 3.25 spacings (the 37 points within 0.13 m of the
  // axis pass through it) or a cube of 5 spacings (the 25 within 0.1 m in y and z). The rest fly
  // past. A second sink, a sphere in a corner, holds 7 lattice points of a resting block at t = 0.
  struct Case {
    std::string sink;
    std::size_t through;                 // points of a layer whose path meets the sink
    bool (*meets)(double y, double z);   // the path of a particle at (y, z) meets it
    double (*distance)(const Vec3& x);   // signed distance to its surface, negative inside
    double back;                         // x of its far side
  };
  const Case sphere{"sphere: { center: [0.5, 0.5, 0.5], radius: 0.13 }", 37,
                    [](double y, double z) { return std::hypot(y - 0.5, z - 0.5) < 0.13; },
                    [](const Vec3& x) { return norm(minus(x, {0.5, 0.5, 0.5})) - 0.13; }, 0.63};
  const Case box{"box: { min: [0.4, 0.4, 0.4], max: [0.6, 0.6, 0.6] }", 25,
                 [](double y, double z) { return std::abs(y - 0.5) < 0.1 && std::abs(z - 0.5) < 0.1; },
                 [](const Vec3& x) {
                   double outside = 0, inside = -1e9;
                   for (int a = 0; a < 3; ++a) {
                     const double d = std::abs(x[a] - 0.5) - 0.1;
                     outside += std::max(d, 0.0) * std::max(d, 0.0);
                     inside = std::max(inside, d);
                   }
                   return inside > 0 ? std::sqrt(outside) : inside;
                 },
                 0.6};
  for (const Case& c : {sphere, box}) {
    const Scene scene = load_scene_from_string(R"(name: sink
output: { fps: 30, frames: 24 }
solver: { particle_spacing: 0.04, gravity: [0, 0, 0], substeps: 4 }
domain: { min: [0, 0, 0], max: [1.0, 1.0, 1.0] }
fluid:
  - box: { min: [0.8, 0.8, 0.8], max: [1.0, 1.0, 1.0] }
emitters:
  - disc: { center: [0.1, 0.5, 0.5], normal: [1, 0, 0], radius: 0.2 }
    speed: 1
sinks:
  - )" + c.sink + R"(
  - sphere: { center: [1.0, 1.0, 1.0], radius: 0.1 }
)",
                                               "sink.yaml");
    const double s = 0.04, fps = 30, dt = 1 / (fps * 4);
    const std::vector<ParticleFrame> frames = simulate(scene);
    const std::size_t block = 125 - 7, per_layer = 81;  // the block's ids are 0..124, the jet's from 125 on
    std::set<std::uint32_t> seen, gone;
    std::map<std::uint32_t, Vec3> last;
    for (int f = 0; f <= scene.output.frames; ++f) {
      const ParticleFrame& frame = frames[static_cast<std::size_t>(f)];
      const double t = f / fps;
      // Layers are born every s / v from t = 0; the frame holds those of its last step's start.
      const std::size_t layers = f == 0 ? 0 : static_cast<std::size_t>(std::floor((t - dt) / s + 1e-9)) + 1;
      std::size_t jet = 0, past_the_sink = 0, deep_inside = 0, beside = 0;
      std::set<std::uint32_t> here;
      for (std::size_t i = 0; i < frame.size(); ++i) {
        const Vec3 x = position(frame, i);
        here.insert(frame.ids[i]);
        // The frame's last step may carry one in by a step's travel (1/120 m) before the next takes it.
        deep_inside += c.distance(x) < -0.5 * s;
        if (frame.ids[i] < 125) continue;
        ++jet;
        beside += !c.meets(x[1], x[2]);
        past_the_sink += c.meets(x[1], x[2]) && x[0] > c.back;
      }
      std::size_t wrongly_taken = 0, taken_far = 0;
      for (std::uint32_t id : seen)
        if (!here.count(id) && gone.insert(id).second) {
          const Vec3 x = last[id];
          // Its straight path meets the sink, and it was last seen within a frame's travel of it.
          wrongly_taken += !c.meets(x[1], x[2]);
          taken_far += c.distance(x) > 1 / fps + 0.1 * s;
        }
      for (std::size_t i = 0; i < frame.size(); ++i) {
        seen.insert(frame.ids[i]);
        last[frame.ids[i]] = position(frame, i);
      }
      INFO(c.sink << ", frame " << f << " (t = " << t << "): " << frame.size() << " particles, " << layers
                  << " layers injected, " << gone.size() << " taken");
      CHECK(frame.size() - jet == block);  // the corner sink took its 7 at once (frame 0 is without them), no more
      CHECK(deep_inside == 0);
      CHECK(wrongly_taken == 0);
      CHECK(taken_far == 0);
      CHECK(past_the_sink == 0);                          // nothing that meets the sink gets through it
      CHECK(beside == (per_layer - c.through) * layers);  // and everything else flies past it
      CHECK(jet == per_layer * layers - gone.size());     // what the sink took, and nothing else, is gone
    }
    // The layers born by 0.43 s have met the sink everywhere across it (its near side is at most
    // 0.37 m from the disc): at least 11 layers' worth taken.
    INFO(c.sink);
    CHECK(gone.size() >= c.through * 11);
  }
}
