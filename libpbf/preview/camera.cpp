/// @file camera.cpp
/// @brief The preview camera: the scene's, or one framing the domain automatically; its matrices.
#include <algorithm>
#include <cmath>

#include "pbf/preview.hpp"
#include "vec_math.hpp"

namespace pbf {

namespace {

using namespace preview;

constexpr double kPi = 3.14159265358979323846;
constexpr double kAutoFovDegrees = 40;
constexpr double kAutoElevationDegrees = 20;
constexpr double kFrameMargin = 0.92;  ///< the domain fills at most this fraction of the image

/// Up is against gravity (scene format v1: "y is up unless gravity says otherwise").
Vec3 up_direction(const Scene& scene) {
  const Vec3& g = scene.solver.gravity;
  return length(g) > 0 ? normalize(-1.0 * g) : Vec3{0, 1, 0};
}

/// A unit vector perpendicular to up, towards the viewer of a "front" view: +z when up is y.
Vec3 front_direction(const Vec3& up) {
  for (const Vec3& axis : {Vec3{0, 0, 1}, Vec3{1, 0, 0}, Vec3{0, 1, 0}}) {
    const Vec3 horizontal = axis - dot(axis, up) * up;
    if (length(horizontal) > 0.5) return normalize(horizontal);
  }
  return {0, 0, 1};
}

double aspect_of(const Scene& scene) {
  const auto& p = scene.output.preview;
  return p.height > 0 ? static_cast<double>(p.width) / p.height : 16.0 / 9.0;
}

struct Basis {
  Vec3 right, up, forward;  ///< forward points from the eye into the scene
};

Basis camera_basis(const Vec3& eye, const Vec3& target, const Vec3& world_up) {
  Basis b;
  b.forward = normalize(target - eye);
  Vec3 side = cross(b.forward, world_up);
  if (length(side) < 1e-9) side = cross(b.forward, front_direction(world_up));  // looking along up
  b.right = normalize(side);
  b.up = cross(b.right, b.forward);
  return b;
}

Camera auto_camera(const Scene& scene) {
  const Box& box = scene.domain.box;
  const Vec3 center = box_center(box);
  const Vec3 up = up_direction(scene);
  const double elevation = kAutoElevationDegrees * kPi / 180;
  const Vec3 toward_eye = std::cos(elevation) * front_direction(up) + std::sin(elevation) * up;

  // With the eye at center + D * toward_eye, a corner at offset c from the centre sits at depth
  // D - dot(c, toward_eye) and must satisfy |x| <= depth * tan(half fov) on both image axes.
  const Basis basis = camera_basis(center + toward_eye, center, up);
  const double tan_y = std::tan(kAutoFovDegrees * kPi / 360) * kFrameMargin;
  const double tan_x = tan_y * aspect_of(scene);
  double distance = 0;
  for (const Vec3& corner : corners(box)) {
    const Vec3 c = corner - center;
    const double need_x = std::abs(dot(c, basis.right)) / tan_x;
    const double need_y = std::abs(dot(c, basis.up)) / tan_y;
    distance = std::max(distance, std::max(need_x, need_y) + dot(c, toward_eye));
  }
  distance = std::max(distance, 1e-3);
  return Camera{center + distance * toward_eye, center, kAutoFovDegrees};
}

/// Writes a column-major matrix from its rows (reads like the maths).
std::array<float, 16> from_rows(const std::array<std::array<double, 4>, 4>& rows) {
  std::array<float, 16> m{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m[c * 4 + r] = static_cast<float>(rows[r][c]);
  return m;
}

}  // namespace

Camera preview_camera(const Scene& scene) {
  if (scene.output.preview.camera) return *scene.output.preview.camera;
  return auto_camera(scene);
}

CameraMatrices preview_camera_matrices(const Scene& scene) {
  using namespace preview;  // Vec3 arithmetic
  const Camera camera = preview_camera(scene);
  if (length(camera.look_at - camera.position) <= 0)
    throw InputError("output.preview.camera: position and look_at must differ");
  const Basis b = camera_basis(camera.position, camera.look_at, up_direction(scene));
  const Vec3& e = camera.position;

  CameraMatrices m;
  m.view = from_rows({{{b.right[0], b.right[1], b.right[2], -dot(b.right, e)},
                       {b.up[0], b.up[1], b.up[2], -dot(b.up, e)},
                       {-b.forward[0], -b.forward[1], -b.forward[2], dot(b.forward, e)},
                       {0, 0, 0, 1}}});

  // Near and far hug the domain (grown by a particle radius) for the best depth precision;
  // a camera inside the domain keeps a near plane at a thousandth of the far one.
  const double pad = scene.solver.particle_spacing;
  double nearest = 1e300, farthest = 0;
  for (const Vec3& corner : corners(scene.domain.box)) {
    const double depth = dot(corner - e, b.forward);
    nearest = std::min(nearest, depth);
    farthest = std::max(farthest, depth);
  }
  const double far_plane = std::max(farthest + pad, 1e-3);
  const double near_plane = std::max(nearest - pad, far_plane * 1e-3);

  const double f = 1.0 / std::tan(camera.fov * kPi / 360);
  const double a = aspect_of(scene);
  const double n = near_plane, fa = far_plane;
  m.projection = from_rows({{{f / a, 0, 0, 0},
                             {0, f, 0, 0},
                             {0, 0, (fa + n) / (n - fa), 2 * fa * n / (n - fa)},
                             {0, 0, -1, 0}}});
  return m;
}

}  // namespace pbf
