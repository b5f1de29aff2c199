/// @file scene_geometry.cpp
/// @brief Domain outline and collider meshes for the preview.
#include "scene_geometry.hpp"

#include <algorithm>
#include <cmath>

#include "pbf/geometry.hpp"
#include "vec_math.hpp"

namespace pbf::preview {

namespace {

void push(std::vector<float>& out, const Vec3& v) {
  for (double x : v) out.push_back(static_cast<float>(x));
}

/// Sphere tessellation: fine enough that silhouettes look round at preview sizes.
constexpr int kSphereSlices = 32;
constexpr int kSphereStacks = 16;

/// A circle of radius r about c in the plane spanned by the unit vectors u and w, as line segments.
void append_circle_edges(const Vec3& c, const Vec3& u, const Vec3& w, double r, std::vector<float>& lines) {
  const double pi = 3.14159265358979323846;
  auto at = [&](int k) {
    const double a = 2 * pi * k / kSphereSlices;
    return c + r * (std::cos(a) * u + std::sin(a) * w);
  };
  for (int k = 0; k < kSphereSlices; ++k) {
    push(lines, at(k));
    push(lines, at(k + 1));
  }
}

/// Emitters and sinks as outlines: boxes by their edges (a sink cut to the domain, which it may
/// reach through), spheres by three great circles, discs by their rim.
void append_volume_edges(bool is_sphere, const Box& box, const Sphere& sphere, const Box& domain,
                         std::vector<float>& lines) {
  if (is_sphere) {
    const Vec3 x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
    append_circle_edges(sphere.center, x, y, sphere.radius, lines);
    append_circle_edges(sphere.center, y, z, sphere.radius, lines);
    append_circle_edges(sphere.center, z, x, sphere.radius, lines);
    return;
  }
  Box cut;
  for (int a = 0; a < 3; ++a) {
    cut.min[a] = std::max(box.min[a], domain.min[a]);
    cut.max[a] = std::min(box.max[a], domain.max[a]);
    if (!(cut.min[a] < cut.max[a])) return;
  }
  append_box_edges(cut, lines);
}

void append_disc_edges(const Emitter& e, std::vector<float>& lines) {
  const Vec3& n = e.normal;
  int least = 0;  // the axis least aligned with the normal gives the plane's first direction
  for (int a = 1; a < 3; ++a)
    if (std::abs(n[a]) < std::abs(n[least])) least = a;
  Vec3 axis{0, 0, 0};
  axis[least] = 1;
  Vec3 u{n[1] * axis[2] - n[2] * axis[1], n[2] * axis[0] - n[0] * axis[2], n[0] * axis[1] - n[1] * axis[0]};
  const double length = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  for (double& c : u) c /= length;
  const Vec3 w{n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]};
  append_circle_edges(e.sphere.center, u, w, e.sphere.radius, lines);
}

}  // namespace

void append_box_edges(const Box& box, std::vector<float>& lines) {
  const auto c = corners(box);
  // Corner i has bit 0 = x max, bit 1 = y max, bit 2 = z max: edges join corners one bit apart.
  for (int i = 0; i < 8; ++i)
    for (int bit : {1, 2, 4})
      if (!(i & bit)) {
        push(lines, c[i]);
        push(lines, c[i | bit]);
      }
}

void append_box_faces(const Box& box, std::vector<float>& triangles) {
  const auto c = corners(box);
  for (int axis = 0; axis < 3; ++axis) {
    const int bit = 1 << axis;
    const int u = 1 << ((axis + 1) % 3);
    const int v = 1 << ((axis + 2) % 3);
    for (int side = 0; side < 2; ++side) {
      Vec3 normal{0, 0, 0};
      normal[axis] = side ? 1 : -1;
      const int base = side ? bit : 0;
      // (u, v) is right-handed about +axis: reverse the winding on the min side.
      int quad[4] = {base, base | u, base | u | v, base | v};
      if (!side) std::swap(quad[1], quad[3]);
      for (int k : {0, 1, 2, 0, 2, 3}) {
        push(triangles, c[quad[k]]);
        push(triangles, normal);
      }
    }
  }
}

void append_sphere_faces(const Sphere& sphere, std::vector<float>& triangles) {
  constexpr double kPi = 3.14159265358979323846;
  auto normal_at = [](int stack, int slice) {
    const double theta = kPi * stack / kSphereStacks;  // from +y down
    const double phi = 2 * kPi * slice / kSphereSlices;
    return Vec3{std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi)};
  };
  for (int stack = 0; stack < kSphereStacks; ++stack)
    for (int slice = 0; slice < kSphereSlices; ++slice) {
      const Vec3 n[4] = {normal_at(stack, slice), normal_at(stack + 1, slice),
                         normal_at(stack + 1, slice + 1), normal_at(stack, slice + 1)};
      for (int k : {0, 1, 2, 0, 2, 3}) {
        push(triangles, sphere.center + sphere.radius * n[k]);
        push(triangles, n[k]);
      }
    }
}

namespace {

// A mesh collider's triangles with flat normals (x, y, z, nx, ny, nz per vertex), rest frame.
void append_mesh_faces(const SolidShape& shape, std::vector<float>& triangles) {
  for (const auto& t : shape.triangles) {
    Vec3 p[3];
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) p[k][a] = shape.vertices[t[k]][a];
    Vec3 n = cross(p[1] - p[0], p[2] - p[0]);
    if (length(n) > 0) n = normalize(n);
    for (int k = 0; k < 3; ++k) {
      push(triangles, p[k]);
      push(triangles, n);
    }
  }
}

// Moves vertices (stride floats each: a position, then with normals a normal) from the rest
// frame to where the pose puts them.
void pose_vertices(const RigidPose& pose, std::vector<float>& data, std::size_t from, std::size_t stride) {
  for (std::size_t i = from; i + stride <= data.size(); i += stride) {
    const Vec3 world = to_world_frame(pose, {data[i], data[i + 1], data[i + 2]});
    for (int a = 0; a < 3; ++a) data[i + a] = static_cast<float>(world[a]);
    if (stride == 6) {
      const Vec3 n{data[i + 3], data[i + 4], data[i + 5]};
      for (int a = 0; a < 3; ++a)
        data[i + 3 + a] = static_cast<float>(pose.rotation[3 * a] * n[0] + pose.rotation[3 * a + 1] * n[1] +
                                             pose.rotation[3 * a + 2] * n[2]);
    }
  }
}

}  // namespace

std::vector<float> outline_lines(const Scene& scene, double t) {
  std::vector<float> lines;
  append_box_edges(domain_box_at(scene, t), lines);
  for (const Collider& collider : scene.colliders) {
    if (collider.shape != Collider::Shape::Box) continue;
    const std::size_t from = lines.size();
    append_box_edges(collider.box, lines);
    pose_vertices(collider_pose_at(collider, t), lines, from, 3);
  }
  for (const Emitter& e : scene.emitters) {
    if (e.shape == Emitter::Shape::Disc) append_disc_edges(e, lines);
    else append_volume_edges(e.shape == Emitter::Shape::Sphere, e.box, e.sphere, scene.domain.box, lines);
  }
  for (const Sink& k : scene.sinks)
    append_volume_edges(k.shape == Sink::Shape::Sphere, k.box, k.sphere, scene.domain.box, lines);
  return lines;
}

std::vector<float> collider_triangles(const Scene& scene, double t) {
  std::vector<float> triangles;
  for (const Collider& collider : scene.colliders) {
    const std::size_t from = triangles.size();
    switch (collider.shape) {
      case Collider::Shape::Box: append_box_faces(collider.box, triangles); break;
      case Collider::Shape::Sphere: append_sphere_faces(collider.sphere, triangles); break;
      case Collider::Shape::Mesh:
      case Collider::Shape::Vdb:
        if (collider.file.shape) append_mesh_faces(*collider.file.shape, triangles);
        break;
    }
    pose_vertices(collider_pose_at(collider, t), triangles, from, 6);
  }
  return triangles;
}

}  // namespace pbf::preview
