/// @file motion.cpp
/// @brief Where the moving parts of a scene are at time t: the domain's animated wall, and each
/// collider's rigid pose and its signed distance.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "pbf/geometry.hpp"
#include "pbf/scene.hpp"

namespace pbf {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Inward travel of the animated wall at time t, in [0, amplitude].
double wall_travel(const WallAnimation& anim, double t) {
  const double phase = t / anim.period;
  switch (anim.type) {
    case WallAnimation::Type::Sine:
      return anim.amplitude * 0.5 * (1.0 - std::cos(2.0 * kPi * phase));
    case WallAnimation::Type::Ramp:
      return anim.amplitude * std::min(phase, 1.0);
    case WallAnimation::Type::Compress: {
      const double f = phase - std::floor(phase);
      return anim.amplitude * (f < 0.5 ? 2.0 * f : 2.0 - 2.0 * f);
    }
  }
  return 0;
}

}  // namespace

Box domain_box_at(const Scene& scene, double t) {
  Box box = scene.domain.box;
  if (!scene.domain.animation) return box;
  const WallAnimation& anim = *scene.domain.animation;
  const double d = wall_travel(anim, t);
  using W = WallAnimation::Wall;
  if (anim.wall == W::MinX || anim.wall == W::BothX) box.min[0] += d;
  if (anim.wall == W::MaxX || anim.wall == W::BothX) box.max[0] -= d;
  if (anim.wall == W::MinZ || anim.wall == W::BothZ) box.min[2] += d;
  if (anim.wall == W::MaxZ || anim.wall == W::BothZ) box.max[2] -= d;
  return box;
}

namespace {

using Matrix = std::array<double, 9>;

Matrix multiply(const Matrix& a, const Matrix& b) {
  Matrix m{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) m[3 * r + c] += a[3 * r + k] * b[3 * k + c];
  return m;
}

struct Offset {
  Vec3 translate{0, 0, 0};
  Vec3 rotate{0, 0, 0};
};

// Catmull-Rom tangent at key k: the slope between its neighbors (one-sided at the ends).
double tangent(const std::vector<ColliderAnimation::Key>& keys, std::size_t k, int axis, bool rotate) {
  const std::size_t lo = k > 0 ? k - 1 : k, hi = k + 1 < keys.size() ? k + 1 : k;
  if (lo == hi) return 0;
  const Vec3& a = rotate ? keys[lo].rotate : keys[lo].translate;
  const Vec3& b = rotate ? keys[hi].rotate : keys[hi].translate;
  return (b[axis] - a[axis]) / (keys[hi].time - keys[lo].time);
}

Offset keyed_offset(const ColliderAnimation& anim, double t) {
  const auto& keys = anim.keys;
  if (keys.empty()) return {};
  if (t <= keys.front().time) return {keys.front().translate, keys.front().rotate};
  if (t >= keys.back().time) return {keys.back().translate, keys.back().rotate};
  // The segment [k, k + 1] holding t: k + 1 is the first key at or past t.
  const auto next = std::lower_bound(keys.begin() + 1, keys.end(), t,
                                     [](const ColliderAnimation::Key& key, double time) { return key.time < time; });
  const std::size_t k = static_cast<std::size_t>(next - keys.begin()) - 1;
  const double t0 = keys[k].time, t1 = keys[k + 1].time, span = t1 - t0, u = (t - t0) / span;
  Offset o;
  for (int rotate = 0; rotate < 2; ++rotate)
    for (int a = 0; a < 3; ++a) {
      const double p0 = rotate ? keys[k].rotate[a] : keys[k].translate[a];
      const double p1 = rotate ? keys[k + 1].rotate[a] : keys[k + 1].translate[a];
      double v = p0 + u * (p1 - p0);
      if (anim.interpolation == ColliderAnimation::Interpolation::Smooth) {
        // cubic Hermite with Catmull-Rom tangents: smooth through every key
        const double m0 = tangent(keys, k, a, rotate) * span, m1 = tangent(keys, k + 1, a, rotate) * span;
        const double u2 = u * u, u3 = u2 * u;
        v = (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * m1;
      }
      (rotate ? o.rotate : o.translate)[a] = v;
    }
  return o;
}

Offset animation_offset(const ColliderAnimation& anim, double t) {
  if (anim.type == ColliderAnimation::Type::Keys) return keyed_offset(anim, t);
  WallAnimation profile;
  profile.type = anim.type == ColliderAnimation::Type::Sine   ? WallAnimation::Type::Sine
                 : anim.type == ColliderAnimation::Type::Ramp ? WallAnimation::Type::Ramp
                                                              : WallAnimation::Type::Compress;
  profile.amplitude = 1;
  profile.period = anim.period;
  const double f = wall_travel(profile, t);
  Offset o;
  for (int a = 0; a < 3; ++a) {
    o.translate[a] = f * anim.translate[a];
    o.rotate[a] = f * anim.rotate[a];
  }
  return o;
}

// The pose without velocities.
RigidPose placement_at(const Collider& c, double t) {
  RigidPose pose;
  pose.pivot = collider_centre(c);
  pose.origin = pose.pivot;
  if (!c.animation) return pose;
  const Offset o = animation_offset(*c.animation, t);
  pose.rotation = rotation_matrix(o.rotate);
  for (int a = 0; a < 3; ++a) pose.origin[a] += o.translate[a];
  return pose;
}

}  // namespace

Vec3 collider_centre(const Collider& c) {
  if (c.shape == Collider::Shape::Sphere) return c.sphere.center;
  const bool from_file = c.shape == Collider::Shape::Mesh || c.shape == Collider::Shape::Vdb;
  if (from_file && !c.file.shape) return c.file.placement.translate;  // not loaded (yet)
  const Box& b = from_file ? c.file.shape->bounds : c.box;
  return {(b.min[0] + b.max[0]) / 2, (b.min[1] + b.max[1]) / 2, (b.min[2] + b.max[2]) / 2};
}

RigidPose collider_pose_at(const Collider& c, double t) {
  RigidPose pose = placement_at(c, t);
  if (!c.animation) return pose;
  // Velocities by central differences of the placement: exact for linear keys inside a segment.
  const double d = 1e-4;
  const RigidPose before = placement_at(c, t - d), after = placement_at(c, t + d);
  for (int a = 0; a < 3; ++a) pose.velocity[a] = (after.origin[a] - before.origin[a]) / (2 * d);
  // dR/dt R^T is the skew matrix of the angular velocity.
  Matrix rate{}, rt{};
  for (int k = 0; k < 9; ++k) rate[k] = (after.rotation[k] - before.rotation[k]) / (2 * d);
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) rt[3 * r + col] = pose.rotation[3 * col + r];
  const Matrix w = multiply(rate, rt);
  pose.spin = {(w[7] - w[5]) / 2, (w[2] - w[6]) / 2, (w[3] - w[1]) / 2};
  return pose;
}

Vec3 collider_rotation_at(const Collider& c, double t) {
  return c.animation ? animation_offset(*c.animation, t).rotate : Vec3{0, 0, 0};
}

double collider_signed_distance(const Collider& c, double t, const Vec3& world, double far) {
  const Vec3 x = to_rest_frame(collider_pose_at(c, t), world);
  switch (c.shape) {
    case Collider::Shape::Sphere: {
      double d2 = 0;
      for (int a = 0; a < 3; ++a) d2 += (x[a] - c.sphere.center[a]) * (x[a] - c.sphere.center[a]);
      return std::sqrt(d2) - c.sphere.radius;
    }
    case Collider::Shape::Box: {
      double outside2 = 0, inside = -1e300;
      for (int a = 0; a < 3; ++a) {
        const double d = std::max(c.box.min[a] - x[a], x[a] - c.box.max[a]);
        if (d > 0) outside2 += d * d;
        inside = std::max(inside, d);
      }
      return outside2 > 0 ? std::sqrt(outside2) : inside;
    }
    case Collider::Shape::Mesh:
    case Collider::Shape::Vdb: return c.file.shape ? c.file.shape->distance_at(x, far) : far;
  }
  return far;
}

Vec3 to_rest_frame(const RigidPose& pose, const Vec3& world) {
  Vec3 d, out;
  for (int a = 0; a < 3; ++a) d[a] = world[a] - pose.origin[a];
  for (int a = 0; a < 3; ++a)  // R^T d
    out[a] = pose.rotation[a] * d[0] + pose.rotation[3 + a] * d[1] + pose.rotation[6 + a] * d[2] + pose.pivot[a];
  return out;
}

Vec3 to_world_frame(const RigidPose& pose, const Vec3& rest) {
  Vec3 d, out;
  for (int a = 0; a < 3; ++a) d[a] = rest[a] - pose.pivot[a];
  for (int a = 0; a < 3; ++a)
    out[a] = pose.rotation[3 * a] * d[0] + pose.rotation[3 * a + 1] * d[1] + pose.rotation[3 * a + 2] * d[2] + pose.origin[a];
  return out;
}

}  // namespace pbf
