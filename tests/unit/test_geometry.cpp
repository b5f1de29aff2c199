// Shapes from files: the signed-distance grid of a box and a sphere given as meshes against their
// analytic distances, level sets read back as colliders, and collider motion (keys, the seed's
// motions, velocities).

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include "pbf/geometry.hpp"
#include "pbf/lattice.hpp"
#include "pbf/scene.hpp"
#include "support/files.hpp"
#include "support/source_path.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using namespace pbf;
using namespace pbf::test;

namespace {

// An icosphere of radius 1 subdivided `levels` times, as OBJ.
std::string icosphere_obj(int levels) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  auto unit = [](Vec3 p) {
    const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    return Vec3{p[0] / l, p[1] / l, p[2] / l};
  };
  for (auto& p : v) p = unit(p);
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> middle;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      if (auto it = middle.find(key); it != middle.end()) return it->second;
      v.push_back(unit({(v[a][0] + v[b][0]) / 2, (v[a][1] + v[b][1]) / 2, (v[a][2] + v[b][2]) / 2}));
      return middle[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& tri : f) {
      const int a = mid(tri[0], tri[1]), b = mid(tri[1], tri[2]), c = mid(tri[2], tri[0]);
      next.insert(next.end(), {{tri[0], a, c}, {tri[1], b, a}, {tri[2], c, b}, {a, b, c}});
    }
    f = next;
  }
  std::string obj;
  for (const auto& p : v) obj += "v " + std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
  for (const auto& tri : f)
    obj += "f " + std::to_string(tri[0] + 1) + " " + std::to_string(tri[1] + 1) + " " + std::to_string(tri[2] + 1) + "\n";
  return obj;
}

const std::string kCube = source_path("tests/data/meshes/cube.obj");

double box_distance(const Box& b, const Vec3& x) {
  double outside2 = 0, inside = -1e300;
  for (int a = 0; a < 3; ++a) {
    const double d = std::max(b.min[a] - x[a], x[a] - b.max[a]);
    if (d > 0) outside2 += d * d;
    inside = std::max(inside, d);
  }
  return outside2 > 0 ? std::sqrt(outside2) : inside;
}

}  // namespace

TEST_CASE("a box given as a mesh has the box's signed distance, to half a voxel", "[geometry]") {
  Placement place;
  place.scale = {0.3, 0.2, 0.4};
  place.translate = {0.1, 0.05, -0.2};
  const double voxel = 0.01, band = 0.06;
  const SolidShape shape = load_solid_shape(kCube, false, "", place, voxel, band, nullptr, 1u << 26, 100);
  CHECK(shape.closed());
  CHECK(shape.triangles.size() == 12);
  const Box box{{0.1, 0.05, -0.2}, {0.4, 0.25, 0.2}};
  for (int a = 0; a < 3; ++a) {
    CHECK(shape.bounds.min[a] == Approx(box.min[a]).margin(1e-6));
    CHECK(shape.bounds.max[a] == Approx(box.max[a]).margin(1e-6));
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  int inside = 0, outside = 0, single_face = 0;
  for (int k = 0; k < 4000; ++k) {
    // points within the band of the surface, inside and out (near faces, edges and corners)
    const Vec3 x{box.min[0] + (k % 2 ? 0.3 : 0.0) + u(rng), box.min[1] + 0.1 + 2 * u(rng), box.min[2] + 0.2 + 4 * u(rng)};
    const double want = box_distance(box, x);
    if (std::abs(want) > band - 2 * voxel) continue;
    const double got = shape.distance_at(x, 1.0);
    INFO("x " << x[0] << " " << x[1] << " " << x[2] << ": got " << got << ", want " << want);
    // Trilinear interpolation of exact samples: a quarter voxel outside (where it rounds edges);
    // inside, where the distance has kinks (two or three faces equally near), and within a voxel of
    // an edge or corner, half a voxel.
    int near_faces = 0;
    for (int a = 0; a < 3; ++a)
      near_faces += std::abs(x[a] - box.min[a]) < voxel || std::abs(x[a] - box.max[a]) < voxel;
    REQUIRE(got == Approx(want).margin((near_faces >= 2 || want < 0 ? 0.5 : 0.25) * voxel));
    // Where one face is nearest by more than two voxels, the distance is linear: exact samples give
    // it to float precision.
    std::vector<double> faces;
    for (int a = 0; a < 3; ++a) faces.insert(faces.end(), {std::abs(x[a] - box.min[a]), std::abs(x[a] - box.max[a])});
    std::sort(faces.begin(), faces.end());
    if (faces[1] - faces[0] > 2 * voxel && want < 0) {
      REQUIRE(got == Approx(want).margin(0.01 * voxel));
      ++single_face;
    }
    (want < 0 ? inside : outside) += 1;
  }
  CHECK(inside > 500);
  CHECK(outside > 500);
  CHECK(single_face > 100);
}

TEST_CASE("a sphere given as a mesh has the sphere's signed distance within half a voxel", "[geometry]") {
  const std::string file = write_file(fresh_dir("geometry") / "ball.obj", icosphere_obj(4));
  Placement place;
  place.scale = {0.15, 0.15, 0.15};
  place.translate = {0.5, 0.4, 0.3};
  const double voxel = 0.0075, band = 0.05;
  const SolidShape shape = load_solid_shape(file, false, "", place, voxel, band, nullptr, 1u << 26, 100);
  CHECK(shape.closed());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  double worst = 0, sum = 0;
  for (int k = 0; k < 3000; ++k) {
    Vec3 dir{u(rng), u(rng), u(rng)};
    const double l = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    const double r = 0.15 + 0.04 * u(rng);
    const Vec3 x{0.5 + r * dir[0] / l, 0.4 + r * dir[1] / l, 0.3 + r * dir[2] / l};
    const double got = shape.distance_at(x, 1.0), want = r - 0.15;
    worst = std::max(worst, std::abs(got - want));
    sum += got - want;
  }
  INFO("worst deviation " << worst << " m, mean " << sum / 3000 << " m, voxel " << voxel);
  CHECK(worst < 0.5 * voxel);
  CHECK(std::abs(sum / 3000) < 0.05 * voxel);  // no bias: the facets sit within 0.03 voxels of the sphere
}

TEST_CASE("a mesh that is not closed has an unsigned distance and says so", "[geometry]") {
  const std::string open = source_path("tests/data/meshes/open_box.obj");
  const SolidShape shape = load_solid_shape(open, false, "", Placement{}, 0.05, 0.2, nullptr, 1u << 26, 100);
  CHECK(shape.open_edges == 4);
  CHECK_FALSE(shape.closed());
  CHECK(shape.distance_at({0.5, 0.5, 0.5}, 1.0) > 0.3);  // the middle of the open box: no inside
}

TEST_CASE("a shape cut to the domain keeps its distances there and costs only that region", "[geometry]") {
  Placement place;
  place.scale = {10, 0.1, 10};  // a floor slab far wider than the domain
  place.translate = {-5, -0.1, -5};
  const Box domain{{0, 0, 0}, {1, 1, 1}};
  const SolidShape cut = load_solid_shape(kCube, false, "", place, 0.02, 0.1, &domain, 1u << 26, 100);
  CHECK(cut.dims[0] * 0.02 < 1.3);
  CHECK(cut.distance_at({0.5, 0.03, 0.5}, 1.0) == Approx(0.03).margin(0.002));
  CHECK(cut.distance_at({0.5, -0.03, 0.5}, 1.0) == Approx(-0.03).margin(0.002));
}

TEST_CASE("collider keys interpolate linearly or smoothly and give the collider's velocity", "[geometry][animation]") {
  Collider c;
  c.box = {{0, 0, 0}, {0.2, 0.4, 0.2}};  // centre (0.1, 0.2, 0.1)
  ColliderAnimation a;
  a.keys = {{1.0, {0, 0, 0}, {0, 0, 0}}, {2.0, {0.4, 0, 0}, {0, 90, 0}}, {4.0, {0.4, 0.2, 0}, {0, 90, 0}}};
  c.animation = a;
  // held before the first and after the last key
  CHECK(collider_pose_at(c, 0.5).origin[0] == Approx(0.1));
  CHECK(collider_pose_at(c, 9.0).origin[1] == Approx(0.4));
  const RigidPose mid = collider_pose_at(c, 1.5);
  CHECK(mid.origin[0] == Approx(0.3));
  CHECK(mid.velocity[0] == Approx(0.4).epsilon(1e-4));
  CHECK(mid.spin[1] == Approx(M_PI / 2).epsilon(1e-4));  // 90 degrees a second about +y
  // a quarter turn about +y takes the box's +x face centre to -z
  const RigidPose end = collider_pose_at(c, 2.0);
  const Vec3 face = to_world_frame(end, {0.2, 0.2, 0.1});
  CHECK(face[0] == Approx(0.5).margin(1e-9));
  CHECK(face[2] == Approx(0.0).margin(1e-9));
  const Vec3 back = to_rest_frame(end, face);
  CHECK(back[0] == Approx(0.2).margin(1e-12));
  // smooth: through the keys, with the neighbors' slope at a key instead of a kink
  c.animation->interpolation = ColliderAnimation::Interpolation::Smooth;
  CHECK(collider_pose_at(c, 2.0).origin[0] == Approx(0.5));
  CHECK(collider_pose_at(c, 2.0 - 1e-3).velocity[0] == Approx(collider_pose_at(c, 2.0 + 1e-3).velocity[0]).epsilon(0.02));
}

TEST_CASE("the seed's motions move a collider by their profile", "[geometry][animation]") {
  Collider c;
  c.sphere = {{0.5, 0.5, 0.5}, 0.1};
  c.shape = Collider::Shape::Sphere;
  ColliderAnimation a;
  a.translate = {0.2, 0, 0};
  a.period = 2;
  for (auto [type, t, want] : {std::tuple{ColliderAnimation::Type::Sine, 1.0, 0.2},
                               std::tuple{ColliderAnimation::Type::Sine, 2.0, 0.0},
                               std::tuple{ColliderAnimation::Type::Ramp, 1.0, 0.1},
                               std::tuple{ColliderAnimation::Type::Ramp, 5.0, 0.2},
                               std::tuple{ColliderAnimation::Type::Compress, 0.5, 0.1},
                               std::tuple{ColliderAnimation::Type::Compress, 1.5, 0.1}}) {
    a.type = type;
    c.animation = a;
    INFO("type " << static_cast<int>(type) << " t " << t);
    CHECK(collider_pose_at(c, t).origin[0] - 0.5 == Approx(want).margin(1e-9));
  }
}

TEST_CASE("an OpenVDB level set is a collider and a fluid volume, placed and scaled", "[geometry][vdb]") {
  openvdb::initialize();
  // A sphere of radius 0.5 at the origin, voxel 0.02, written as a level-set grid named "ball".
  openvdb::FloatGrid::Ptr ball = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(0.5f, openvdb::Vec3f(0), 0.02f);
  ball->setName("ball");
  const fs::path path = fresh_dir("geometry") / "ball.vdb";
  openvdb::io::File(path.string()).write({ball});
  Placement place;
  place.scale = {0.2, 0.2, 0.2};  // radius 0.1
  place.translate = {0.3, 0.25, 0.2};
  const double voxel = 0.005;
  const SolidShape shape = load_solid_shape(path.string(), true, "ball", place, voxel, 0.03, nullptr, 1u << 26, 100);
  CHECK(shape.triangles.size() > 100);  // its zero crossing, for previews and importers
  CHECK(shape.closed());
  // Re-distanced from the zero crossing: right beyond the file's own narrow band (0.012 m here).
  for (const auto& [x, want] : std::vector<std::pair<Vec3, double>>{
           {{0.3, 0.25, 0.2}, -0.1}, {{0.42, 0.25, 0.2}, 0.02}, {{0.3, 0.33, 0.2}, -0.02}, {{0.3, 0.25, 0.31}, 0.01}}) {
    INFO("x " << x[0] << " " << x[1] << " " << x[2]);
    CHECK(shape.distance_at(x, 1.0) == Approx(want).margin(0.3 * voxel));
  }
  CHECK_THROWS_WITH(load_solid_shape(path.string(), true, "nope", place, voxel, 0.03, nullptr, 1u << 26, 100),
                    Catch::Contains("has no grid named \"nope\" (grids: ball)"));
  Placement stretched = place;  // an ellipsoid: distances stay exact under any placement
  stretched.scale = {0.2, 0.3, 0.2};
  const SolidShape tall = load_solid_shape(path.string(), true, "", stretched, voxel, 0.03, nullptr, 1u << 26, 100);
  CHECK(tall.distance_at({0.3, 0.25 + 0.15 + 0.01, 0.2}, 1.0) == Approx(0.01).margin(0.3 * voxel));
  CHECK(tall.bounds.max[1] == Approx(0.25 + 0.15).margin(voxel));
}

TEST_CASE("fluid from a closed mesh fills the lattice points inside it, as the same box does", "[geometry][lattice]") {
  auto scene_with = [](const std::string& volume) {
    return load_scene_from_string("domain: {min: [0, 0, 0], max: [1, 1, 1]}\nsolver: {particle_spacing: 0.05}\nfluid:\n  - " +
                                      volume + "\n",
                                  "fill.yaml");
  };
  const Scene box = scene_with("box: {min: [0.1, 0.1, 0.1], max: [0.4, 0.6, 0.3]}");
  const Scene mesh = scene_with("mesh: {file: " + kCube + ", scale: [0.3, 0.5, 0.2], translate: [0.1, 0.1, 0.1]}");
  REQUIRE(mesh.fluid[0].shape == FluidVolume::Shape::Mesh);
  const LatticeFill a = fill_lattice(box), b = fill_lattice(mesh);
  CHECK(a.positions.size() == 6 * 10 * 4);
  CHECK(b.positions == a.positions);
}
