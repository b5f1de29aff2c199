/// @file lattice.cpp
/// @brief The initial fluid: the global particle lattice's points inside the fluid volumes and
/// outside the colliders (see lattice.hpp).
#include "pbf/lattice.hpp"

#include "pbf/geometry.hpp"
#include "scene_math.hpp"
#include "scene_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_set>

namespace pbf {

namespace {

using scene_text::short_number;

// Membership with a tolerance, so a volume edge exactly on a lattice point includes it.
bool inside(const Box& b, const Vec3& p, double eps) {
  for (int a = 0; a < 3; ++a)
    if (p[a] < b.min[a] - eps || p[a] > b.max[a] + eps) return false;
  return true;
}

bool inside(const Sphere& s, const Vec3& p, double eps) {
  double d2 = 0;
  for (int a = 0; a < 3; ++a) d2 += (p[a] - s.center[a]) * (p[a] - s.center[a]);
  return d2 <= (s.radius + eps) * (s.radius + eps);
}

Box bounds_of(const FluidVolume& v) {
  if (v.shape == FluidVolume::Shape::Box) return v.box;
  if (v.file.shape) return v.file.shape->bounds;
  return scene_math::sphere_bounds(v.sphere);
}

bool inside_volume(const FluidVolume& v, const Vec3& p, double eps) {
  switch (v.shape) {
    case FluidVolume::Shape::Box: return inside(v.box, p, eps);
    case FluidVolume::Shape::Sphere: return inside(v.sphere, p, eps);
    case FluidVolume::Shape::Mesh:
    case FluidVolume::Shape::Vdb: return v.file.shape && v.file.shape->distance_at(p, 1.0) <= eps;
  }
  return false;
}

// Strictly inside a solid (where it is at time 0): lattice points on its surface stay fluid.
bool inside_collider(const Collider& c, const Vec3& p) { return collider_signed_distance(c, 0.0, p) < 0; }

}  // namespace

LatticeFill fill_lattice(const Scene& scene) {
  const double s = scene.solver.particle_spacing;
  const double bound = particle_count_upper_bound(scene);
  if (!(bound <= 2147483647.0))  // also NaN and inf
    throw SceneError(scene.where("solver.particle_spacing"), "solver.particle_spacing",
                     "expected a spacing giving fewer than 2^31 particles, got " + short_number(s) + " (about " +
                         short_number(bound) + " particles)");
  const Vec3& origin = scene.domain.box.min;
  const double eps = 1e-9 * s;
  std::int64_t dims[3];
  for (int a = 0; a < 3; ++a)
    dims[a] = static_cast<std::int64_t>(std::floor((scene.domain.box.max[a] - origin[a]) / s + 1e-9));

  LatticeFill fill;
  std::unordered_set<std::int64_t> taken;
  for (const FluidVolume& volume : scene.fluid) {
    const Box bounds = bounds_of(volume);
    std::int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil((bounds.min[a] - eps - origin[a]) / s - 0.5)));
      hi[a] = std::min<std::int64_t>(dims[a] - 1, static_cast<std::int64_t>(std::floor((bounds.max[a] + eps - origin[a]) / s - 0.5)));
    }
    for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
        for (std::int64_t i = lo[0]; i <= hi[0]; ++i) {
          const Vec3 p{origin[0] + s * (i + 0.5), origin[1] + s * (j + 0.5), origin[2] + s * (k + 0.5)};
          if (!inside_volume(volume, p, eps)) continue;
          if (std::any_of(scene.colliders.begin(), scene.colliders.end(),
                          [&](const Collider& c) { return inside_collider(c, p); }))
            continue;
          if (!taken.insert(i + dims[0] * (j + dims[1] * k)).second) continue;
          fill.positions.push_back(p);
          fill.velocities.push_back(volume.velocity);
        }
  }
  return fill;
}

double particle_count_upper_bound(const Scene& scene) {
  const double s = scene.solver.particle_spacing;
  double bound = 0;
  for (const FluidVolume& v : scene.fluid) {
    const Box b = bounds_of(v);
    double cells = 1;
    for (int a = 0; a < 3; ++a) cells *= std::floor((b.max[a] - b.min[a]) / s) + 1;
    bound += cells;
  }
  return bound;
}

std::size_t count_particles(const Scene& scene) { return fill_lattice(scene).positions.size(); }

}  // namespace pbf
