#pragma once
/// @file scene_math.hpp
/// @brief The Vec3 and Box arithmetic that more than one file of libpbf/scene/ needs.
#include <algorithm>

#include "pbf/scene.hpp"

namespace pbf::scene_math {

inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/// The axis-aligned box around a sphere.
inline Box sphere_bounds(const Sphere& s) {
  Box b;
  for (int a = 0; a < 3; ++a) {
    b.min[a] = s.center[a] - s.radius;
    b.max[a] = s.center[a] + s.radius;
  }
  return b;
}

/// The box's size along its longest axis.
inline double largest_extent(const Box& b) {
  return std::max({b.max[0] - b.min[0], b.max[1] - b.min[1], b.max[2] - b.min[2]});
}

}  // namespace pbf::scene_math
