#pragma once
/// @file geometry.hpp
/// @brief Solids and fluid volumes given as files: triangle meshes (OBJ, PLY, STL through Assimp)
/// and OpenVDB level sets, placed in the scene and turned into a dense signed-distance grid
/// (OpenVDB's meshToSignedDistanceField) that the solver samples on the device.
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "pbf/shapes.hpp"

namespace pbf {

/// A geometry file that cannot be used; the message says why (the scene loader adds file:line:col).
struct GeometryError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A placed solid: its triangles (for previews and importers) and its signed distance, negative
/// inside, on a dense grid in the scene's rest frame.
struct SolidShape {
  std::vector<std::array<float, 3>> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::size_t open_edges = 0;  ///< edges with one face: not closed, so the distance is unsigned
  Box bounds;                  ///< of the placed vertices
  Vec3 origin{0, 0, 0};        ///< centre of voxel (0, 0, 0)
  double voxel = 0;
  std::array<int, 3> dims{0, 0, 0};
  std::vector<float> distance;  ///< x fastest, then y, then z

  bool closed() const { return open_edges == 0; }
  /// Trilinear distance at x (rest frame); `far` beyond the grid.
  double distance_at(const Vec3& x, double far) const;
};

/// Loads `file` (a mesh, or with `level_set` an OpenVDB file's level-set grid `grid`, the first one
/// when empty), places it (scale, rotate, translate) and samples its signed distance with `voxel`
/// spacing over its bounds grown by `band` and cut to `clip` (grown by `band`) when `clip` is given.
/// Refuses missing or unreadable files, meshes without faces, non-finite vertices, shapes wider
/// than `max_extent`, and grids or narrow bands of more than `max_voxels`.
SolidShape load_solid_shape(const std::string& file, bool level_set, const std::string& grid,
                            const Placement& placement, double voxel, double band, const Box* clip,
                            std::size_t max_voxels, double max_extent);

/// Whether this build can read geometry files (OpenVDB and Assimp were found).
bool geometry_available();

}  // namespace pbf
