#pragma once
/// @file shapes.hpp
/// @brief The geometric primitives that scenes and geometry files share: points, boxes,
/// spheres, and the placement of a file's shape in the scene.
#include <array>

namespace pbf {

using Vec3 = std::array<double, 3>;

struct Box {
  Vec3 min{0, 0, 0};
  Vec3 max{0, 0, 0};
};

struct Sphere {
  Vec3 center{0, 0, 0};
  double radius = 0;
};

/// Where a mesh or level-set file goes in the scene: scaled about its own origin, rotated
/// (degrees about x, then y, then z), then moved.
struct Placement {
  Vec3 scale{1, 1, 1};
  Vec3 rotate{0, 0, 0};
  Vec3 translate{0, 0, 0};
};

}  // namespace pbf
