// Whitewater through whole runs: a still pool makes none; a dam break makes spray, foam and
// bubbles where it breaks, after its front gets going, inside the domain and the cap, with unique
// ids and ages within the lifetimes; the fluid is the same with whitewater on and off; runs are
// bitwise reproducible and a resumed run equals the uninterrupted one; none gets into a collider; the files are what the
// docs say (PLY read here byte by byte, VTU read back with VTK, the PVD listing every frame).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include "pbf/cl.hpp"
#include "pbf/io.hpp"
#include "pbf/scene.hpp"
#include "pbf/solver.hpp"
#include "support/files.hpp"
#include "support/run_into.hpp"
#include "support/temp_dir.hpp"

using namespace pbf;
using namespace pbf::test;

namespace {

// The dam break at 4 cm (1,728 particles), whitewater on at its defaults.
Scene dam_break(int frames, const std::string& whitewater = "{ enabled: true }") {
  return load_scene_from_string(R"(name: breaking
output: { fps: 30, frames: )" + std::to_string(frames) + R"(, particles: { format: [vtu, ply] } }
solver: { particle_spacing: 0.04 }
domain: { min: [0, 0, 0], max: [1.6, 0.8, 0.5] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.6, 0.5] }
whitewater: )" + whitewater + "\n",
                                "breaking.yaml");
}

struct Counts {
  std::size_t spray = 0, foam = 0, bubble = 0;
  std::size_t total() const { return spray + foam + bubble; }
};

Counts count_types(const WhitewaterFrame& w) {
  Counts c;
  for (std::uint8_t t : w.types) {
    REQUIRE(t <= 2);
    (t == 0 ? c.spray : t == 1 ? c.foam : c.bubble) += 1;
  }
  return c;
}

void require_same(const WhitewaterFrame& a, const WhitewaterFrame& b) {
  REQUIRE(a.ids == b.ids);
  REQUIRE(a.types == b.types);
  REQUIRE(std::memcmp(a.positions.data(), b.positions.data(), 4 * a.positions.size()) == 0);
  REQUIRE(std::memcmp(a.velocities.data(), b.velocities.data(), 4 * a.velocities.size()) == 0);
  REQUIRE(std::memcmp(a.ages.data(), b.ages.data(), 4 * a.ages.size()) == 0);
}

}  // namespace

TEST_CASE("a pool at rest makes no whitewater", "[scene][whitewater]") {
  const Scene scene = load_scene_from_string(R"(name: pool
output: { fps: 30, frames: 30 }
solver: { particle_spacing: 0.04 }
domain: { min: [0, 0, 0], max: [0.8, 0.6, 0.4] }
fluid:
  - box: { min: [0, 0, 0], max: [0.8, 0.2, 0.4] }
whitewater: { enabled: true }
)", "pool.yaml");
  ClContext cl;
  Solver solver(scene, cl);
  for (int f = 1; f <= scene.output.frames; ++f) {
    solver.advance_frame();
    INFO("frame " << f);
    REQUIRE(solver.read_whitewater(f).size() == 0);
  }
}

TEST_CASE("a dam break makes spray, foam and bubbles where it breaks, in the domain, the cap and the lifetimes",
          "[scene][whitewater]") {
  const Scene scene = dam_break(45);
  ClContext cl;
  Solver solver(scene, cl);
  Solver plain(dam_break(45, "{ enabled: false }"), cl);
  const double lifetime = scene.whitewater.lifetime;
  Counts most;
  std::size_t first_frame = 0, peak = 0;
  std::set<std::uint32_t> ever;
  for (int f = 1; f <= scene.output.frames; ++f) {
    solver.advance_frame();
    plain.advance_frame();
    const ParticleFrame frame = solver.read_frame(f);
    const WhitewaterFrame& w = frame.whitewater;
    INFO("frame " << f << ": " << w.size() << " whitewater particles");
    // Whitewater rides on the fluid and never acts on it.
    const ParticleFrame without = plain.read_frame(f);
    REQUIRE(without.whitewater.size() == 0);
    REQUIRE(frame.ids == without.ids);
    REQUIRE(std::memcmp(frame.positions.data(), without.positions.data(), 4 * frame.positions.size()) == 0);

    const Counts c = count_types(w);
    if (c.total() > 0 && first_frame == 0) first_frame = static_cast<std::size_t>(f);
    most.spray = std::max(most.spray, c.spray);
    most.foam = std::max(most.foam, c.foam);
    most.bubble = std::max(most.bubble, c.bubble);
    peak = std::max(peak, c.total());
    REQUIRE(w.size() <= 2 * solver.capacity());
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (i > 0) REQUIRE(w.ids[i] > w.ids[i - 1]);  // sorted, unique
      for (int a = 0; a < 3; ++a) {
        REQUIRE(w.positions[3 * i + a] >= scene.domain.box.min[a]);
        REQUIRE(w.positions[3 * i + a] <= scene.domain.box.max[a]);
      }
      REQUIRE(w.ages[i] >= 0);  // 0: emitted in the frame's last step
      REQUIRE(w.ages[i] <= 5 * lifetime + 1e-3);
      if (w.types[i] == WhitewaterFrame::kFoam) REQUIRE(w.ages[i] <= 1.5 * lifetime + 1e-3);
      ever.insert(w.ids[i]);
    }
  }
  INFO("first at frame " << first_frame << "; most spray " << most.spray << ", foam " << most.foam << ", bubbles "
                         << most.bubble << "; peak " << peak << "; " << ever.size() << " different ids");
  CHECK(first_frame >= 2);  // the column starts at rest: nothing until its front moves
  CHECK(most.spray > 0);
  CHECK(most.foam > 50);
  CHECK(most.bubble > 0);
  CHECK(peak > 200);
}

TEST_CASE("whitewater stays out of colliders: what flies into one lands on its surface", "[scene][whitewater]") {
  // A block in the surge's way, and a ball above the floor where the run-up falls back.
  const Scene scene = load_scene_from_string(R"(name: blocked
output: { fps: 30, frames: 36 }
solver: { particle_spacing: 0.04 }
domain: { min: [0, 0, 0], max: [1.6, 0.8, 0.5] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.6, 0.5] }
colliders:
  - box: { min: [0.9, 0, 0.1], max: [1.1, 0.2, 0.4] }
  - sphere: { center: [1.3, 0.3, 0.25], radius: 0.1 }
whitewater: { enabled: true }
)", "blocked.yaml");
  ClContext cl;
  Solver solver(scene, cl);
  std::size_t near = 0;
  for (int f = 1; f <= scene.output.frames; ++f) {
    solver.advance_frame();
    const WhitewaterFrame w = solver.read_whitewater(f);
    INFO("frame " << f);
    for (std::size_t i = 0; i < w.size(); ++i) {
      const Vec3 x{w.positions[3 * i], w.positions[3 * i + 1], w.positions[3 * i + 2]};
      // Inside the box by more than float rounding?
      double inside_box = 1e30;
      for (int a = 0; a < 3; ++a)
        inside_box = std::min({inside_box, x[a] - scene.colliders[0].box.min[a], scene.colliders[0].box.max[a] - x[a]});
      const Vec3& c = scene.colliders[1].sphere.center;
      const double inside_ball =
          scene.colliders[1].sphere.radius -
          std::sqrt((x[0] - c[0]) * (x[0] - c[0]) + (x[1] - c[1]) * (x[1] - c[1]) + (x[2] - c[2]) * (x[2] - c[2]));
      INFO("particle " << w.ids[i] << " at " << x[0] << " " << x[1] << " " << x[2]);
      REQUIRE(inside_box < 1e-5);
      REQUIRE(inside_ball < 1e-5);
      near += inside_box > -0.04 || inside_ball > -0.04;
    }
  }
  INFO(near << " particle-frames within a spacing of a collider");
  CHECK(near > 100);  // the colliders are where the whitewater goes
}

TEST_CASE("whitewater is bitwise reproducible, and a resumed run equals the uninterrupted one", "[scene][whitewater]") {
  const Scene scene = dam_break(24);
  const fs::path a = fresh_dir("whitewater-a"), b = fresh_dir("whitewater-b"), c = fresh_dir("whitewater-c");
  run_into(scene, a);
  run_into(scene, b);
  run_into(scene, c, FrameSpan{0, 12});
  REQUIRE(run_into(scene, c, FrameSpan{13, 24}, true).resumed_from == 12);
  std::size_t written = 0;
  for (int f = 0; f <= 24; ++f)
    for (const char* ext : {"ply", "vtu"}) {
      const std::string name = "whitewater/" + frame_file_name(scene.name, f, ext);
      INFO(name);
      REQUIRE(fs::exists(a / name));
      CHECK(read_file(a / name) == read_file(b / name));
      CHECK(read_file(a / name) == read_file(c / name));
      written += read_file(a / name).size();
    }
  CHECK(written > 10000);  // not a run of empty frames
  const std::string last = frame_file_name(scene.name, 24, "pbfck");
  CHECK(read_file(a / "checkpoints" / last) == read_file(c / "checkpoints" / last));

  // The same from the solver: the state a checkpoint carries continues the whitewater exactly.
  ClContext cl;
  Solver whole(scene, cl), first(scene, cl);
  for (int f = 1; f <= 12; ++f) whole.advance_frame(), first.advance_frame();
  const SolverState state = first.save_state();
  REQUIRE_FALSE(state.white_ids.empty());
  Solver second(scene, cl);
  second.load_state(state, 12);
  for (int f = 13; f <= 18; ++f) whole.advance_frame(), second.advance_frame();
  require_same(whole.read_whitewater(18), second.read_whitewater(18));
}

TEST_CASE("whitewater files: PLY as the docs lay it out, VTU with VTK's reader, a PVD of every frame",
          "[scene][whitewater][io]") {
  const Scene scene = dam_break(20);
  const fs::path dir = fresh_dir("whitewater-files");
  run_into(scene, dir);
  ClContext cl;
  Solver solver(scene, cl);
  for (int f = 1; f <= 20; ++f) solver.advance_frame();
  const WhitewaterFrame want = solver.read_whitewater(20);
  REQUIRE(want.size() > 0);

  // PLY: the header, then 33 packed bytes a vertex.
  const std::string ply = read_file(dir / "whitewater" / frame_file_name(scene.name, 20, "ply"));
  const std::string header_end = "end_header\n";
  const std::size_t body = ply.find(header_end) + header_end.size();
  const std::string header = ply.substr(0, body);
  CHECK(header.find("comment pbf whitewater\n") != std::string::npos);
  CHECK(header.find("comment frame 20\n") != std::string::npos);
  CHECK(header.find("element vertex " + std::to_string(want.size()) + "\n") != std::string::npos);
  CHECK(header.find("property float x\nproperty float y\nproperty float z\nproperty float vx\nproperty float vy\n"
                    "property float vz\nproperty uchar type\nproperty float age\nproperty uint id\nend_header\n") !=
        std::string::npos);
  REQUIRE(ply.size() - body == 33 * want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    const char* r = ply.data() + body + 33 * i;
    float x[3], age;
    std::uint32_t id;
    std::memcpy(x, r, 12);
    std::memcpy(&age, r + 25, 4);
    std::memcpy(&id, r + 29, 4);
    INFO("vertex " << i);
    REQUIRE(std::memcmp(x, &want.positions[3 * i], 12) == 0);
    REQUIRE(static_cast<std::uint8_t>(r[24]) == want.types[i]);
    REQUIRE(age == want.ages[i]);
    REQUIRE(id == want.ids[i]);
  }

  // VTU, through VTK.
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  const std::string vtu = (dir / "whitewater" / frame_file_name(scene.name, 20, "vtu")).string();
  reader->SetFileName(vtu.c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  REQUIRE(grid->GetNumberOfPoints() == static_cast<vtkIdType>(want.size()));
  vtkDataArray* type = grid->GetPointData()->GetArray("type");
  vtkDataArray* age = grid->GetPointData()->GetArray("age");
  vtkDataArray* id = grid->GetPointData()->GetArray("id");
  vtkDataArray* velocity = grid->GetPointData()->GetArray("velocity");
  REQUIRE(type);
  REQUIRE(age);
  REQUIRE(id);
  REQUIRE(velocity);
  CHECK(type->GetDataType() == VTK_UNSIGNED_CHAR);
  for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i) {
    double p[3];
    grid->GetPoint(i, p);
    INFO("point " << i);
    REQUIRE(static_cast<float>(p[0]) == want.positions[3 * i]);
    REQUIRE(type->GetTuple1(i) == want.types[i]);
    REQUIRE(static_cast<float>(age->GetTuple1(i)) == want.ages[i]);
    REQUIRE(id->GetTuple1(i) == want.ids[i]);
    REQUIRE(static_cast<float>(velocity->GetComponent(i, 1)) == want.velocities[3 * i + 1]);
  }

  const std::string pvd = read_file(dir / "whitewater" / (scene.name + ".pvd"));
  for (int f = 0; f <= 20; ++f) CHECK(pvd.find(frame_file_name(scene.name, f, "vtu")) != std::string::npos);
}
