/// @file geometry.cpp
/// @brief Mesh and level-set files -> placed triangles + a dense signed-distance grid.
#include "pbf/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <new>
#include <string>

#if PBF_GEOMETRY_AVAILABLE
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>
#endif

namespace pbf {

namespace {
constexpr double kPi = 3.14159265358979323846;
using Matrix = std::array<double, 9>;
Matrix product(const Matrix& a, const Matrix& b) {
  Matrix m{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) m[3 * r + c] += a[3 * r + k] * b[3 * k + c];
  return m;
}
}  // namespace

std::array<double, 9> rotation_matrix(const Vec3& degrees) {
  const double x = degrees[0] * kPi / 180, y = degrees[1] * kPi / 180, z = degrees[2] * kPi / 180;
  const Matrix rx{1, 0, 0, 0, std::cos(x), -std::sin(x), 0, std::sin(x), std::cos(x)};
  const Matrix ry{std::cos(y), 0, std::sin(y), 0, 1, 0, -std::sin(y), 0, std::cos(y)};
  const Matrix rz{std::cos(z), -std::sin(z), 0, std::sin(z), std::cos(z), 0, 0, 0, 1};
  return product(rz, product(ry, rx));
}

double SolidShape::distance_at(const Vec3& x, double far) const {
  double u[3];
  int i[3];
  for (int a = 0; a < 3; ++a) {
    u[a] = (x[a] - origin[a]) / voxel;
    if (!(u[a] >= 0 && u[a] <= dims[a] - 1)) return far;
    i[a] = std::min(static_cast<int>(u[a]), dims[a] - 2);
    u[a] -= i[a];
  }
  auto at = [&](int dx, int dy, int dz) {
    return static_cast<double>(
        distance[(static_cast<std::size_t>(i[2] + dz) * dims[1] + (i[1] + dy)) * dims[0] + (i[0] + dx)]);
  };
  auto lerp = [](double a, double b, double t) { return a + t * (b - a); };
  const double x00 = lerp(at(0, 0, 0), at(1, 0, 0), u[0]), x10 = lerp(at(0, 1, 0), at(1, 1, 0), u[0]);
  const double x01 = lerp(at(0, 0, 1), at(1, 0, 1), u[0]), x11 = lerp(at(0, 1, 1), at(1, 1, 1), u[0]);
  return lerp(lerp(x00, x10, u[1]), lerp(x01, x11, u[1]), u[2]);
}

#if PBF_GEOMETRY_AVAILABLE

namespace {

using Point = std::array<float, 3>;

std::string describe_file(const std::string& path) { return "\"" + path + "\""; }

void require_regular_file(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw GeometryError("no such file " + describe_file(path));
  if (!std::filesystem::is_regular_file(status)) throw GeometryError(describe_file(path) + " is not a regular file");
}

Vec3 place(const Placement& p, const std::array<double, 9>& r, const Vec3& v) {
  Vec3 s{v[0] * p.scale[0], v[1] * p.scale[1], v[2] * p.scale[2]}, out;
  for (int a = 0; a < 3; ++a) out[a] = r[3 * a] * s[0] + r[3 * a + 1] * s[1] + r[3 * a + 2] * s[2] + p.translate[a];
  return out;
}

// Triangles of every mesh in the file, vertices welded by exact position (files repeat a corner
// once per face and per normal; an edge is shared only between welded vertices).
void read_mesh(const std::string& path, const Placement& placement, SolidShape& shape) {
  require_regular_file(path);
  Assimp::Importer importer;
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_SortByPType);
  if (!scene) {
    const std::string why = importer.GetErrorString();
    if (why.find("No meshes") != std::string::npos) throw GeometryError("mesh " + describe_file(path) + " has no faces");
    throw GeometryError("cannot read mesh " + describe_file(path) + ": " + why);
  }
  const std::array<double, 9> r = rotation_matrix(placement.rotate);
  std::map<Point, std::uint32_t> welded;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    std::vector<std::uint32_t> index(mesh->mNumVertices);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw GeometryError("mesh " + describe_file(path) + " has a vertex that is not a finite number (vertex " +
                            std::to_string(v) + ")");
      const Vec3 q = place(placement, r, {p.x, p.y, p.z});
      const Point key{static_cast<float>(q[0]), static_cast<float>(q[1]), static_cast<float>(q[2])};
      const auto [it, fresh] = welded.emplace(key, static_cast<std::uint32_t>(shape.vertices.size()));
      if (fresh) shape.vertices.push_back(key);
      index[v] = it->second;
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      const std::array<std::uint32_t, 3> t{index[face.mIndices[0]], index[face.mIndices[1]], index[face.mIndices[2]]};
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // degenerate after welding
      shape.triangles.push_back(t);
    }
  }
  if (shape.triangles.empty()) throw GeometryError("mesh " + describe_file(path) + " has no faces");
}

// Edges with one face: a closed surface has none.
std::size_t count_open_edges(const SolidShape& shape) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const auto& t : shape.triangles)
    for (int k = 0; k < 3; ++k) ++edges[std::minmax(t[k], t[(k + 1) % 3])];
  std::size_t open = 0;
  for (const auto& [edge, faces] : edges) open += faces == 1;
  return open;
}

openvdb::FloatGrid::Ptr read_level_set(const std::string& path, const std::string& name) {
  require_regular_file(path);
  openvdb::initialize();
  openvdb::io::File file(path);
  openvdb::GridBase::Ptr base;
  std::string names;
  // Opening reads the header and grid descriptors; reading a grid decompresses its data, which
  // fails on a truncated or corrupt file: both are the file's fault, said at its key.
  try {
    file.open(false);
    for (auto it = file.beginName(); it != file.endName(); ++it) {
      names += (names.empty() ? "" : ", ") + it.gridName();
      if (base) continue;
      openvdb::GridBase::Ptr g = file.readGrid(it.gridName());
      const bool wanted = name.empty() ? g->getGridClass() == openvdb::GRID_LEVEL_SET : it.gridName() == name;
      if (wanted) base = g;
    }
    file.close();
  } catch (const std::bad_alloc&) {
    throw GeometryError("cannot read OpenVDB file " + describe_file(path) +
                        ": truncated or corrupt (its grid data asks for more memory than there is)");
  } catch (const std::exception& e) {
    throw GeometryError("cannot read OpenVDB file " + describe_file(path) + ": " + e.what());
  }
  if (!base) {
    throw GeometryError("OpenVDB file " + describe_file(path) + " has no " +
                        (name.empty() ? std::string("level-set grid") : "grid named \"" + name + "\"") +
                        " (grids: " + (names.empty() ? "none" : names) + ")");
  }
  openvdb::FloatGrid::Ptr grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
  if (!grid) throw GeometryError("grid \"" + base->getName() + "\" of " + describe_file(path) + " is not a float grid");
  if (grid->activeVoxelCount() == 0) throw GeometryError("grid \"" + base->getName() + "\" of " + describe_file(path) + " is empty");
  return grid;
}

// The grid's zero crossing as triangles, placed: what previews and importers draw.
void level_set_triangles(const openvdb::FloatGrid& grid, const Placement& placement, SolidShape& shape) {
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(grid, points, triangles, quads, 0.0);
  const std::array<double, 9> r = rotation_matrix(placement.rotate);
  for (const auto& p : points) {
    const Vec3 q = place(placement, r, {p.x(), p.y(), p.z()});
    shape.vertices.push_back({static_cast<float>(q[0]), static_cast<float>(q[1]), static_cast<float>(q[2])});
  }
  for (const auto& t : triangles) shape.triangles.push_back({t.x(), t.y(), t.z()});
  for (const auto& q : quads) {
    shape.triangles.push_back({q[0], q[1], q[2]});
    shape.triangles.push_back({q[0], q[2], q[3]});
  }
  if (shape.triangles.empty()) throw GeometryError("the level set has no zero crossing (no surface)");
}

void set_bounds(SolidShape& shape) {
  shape.bounds.min = {1e300, 1e300, 1e300};
  shape.bounds.max = {-1e300, -1e300, -1e300};
  for (const Point& v : shape.vertices)
    for (int a = 0; a < 3; ++a) {
      shape.bounds.min[a] = std::min<double>(shape.bounds.min[a], v[a]);
      shape.bounds.max[a] = std::max<double>(shape.bounds.max[a], v[a]);
    }
}

// The dense grid's lattice: VDB index-space voxels voxel * (i0 + i, ...), over the bounds grown by
// band, cut to clip grown by band.
openvdb::Coord lay_out_grid(SolidShape& shape, double voxel, double band, const Box* clip, std::size_t max_voxels) {
  Box region = shape.bounds;
  for (int a = 0; a < 3; ++a) {
    region.min[a] -= band;
    region.max[a] += band;
    if (clip) {
      region.min[a] = std::max(region.min[a], clip->min[a] - band);
      region.max[a] = std::min(region.max[a], clip->max[a] + band);
    }
  }
  openvdb::Coord first;
  double count = 1;
  for (int a = 0; a < 3; ++a) {
    if (region.max[a] <= region.min[a]) region.max[a] = region.min[a] + voxel;  // outside the clip: a token grid
    const double lo = std::floor(region.min[a] / voxel), hi = std::ceil(region.max[a] / voxel);
    first[a] = static_cast<int>(lo);
    shape.dims[a] = static_cast<int>(hi - lo) + 1;
    shape.origin[a] = lo * voxel;
    count *= shape.dims[a];
  }
  if (count > static_cast<double>(max_voxels)) {
    throw GeometryError("its signed-distance grid would need " + std::to_string(shape.dims[0]) + " x " +
                        std::to_string(shape.dims[1]) + " x " + std::to_string(shape.dims[2]) + " voxels of " +
                        std::to_string(voxel) + " m (" + std::to_string(static_cast<long long>(count * 4 / 1e6)) +
                        " MB), more than the limit of " + std::to_string(max_voxels * 4 / 1000000) +
                        " MB: use a larger solver.particle_spacing or a smaller shape");
  }
  shape.voxel = voxel;
  return first;
}

// A shape far larger than the domain is a unit mistake (millimetres read as metres).
void check_extent(const SolidShape& shape, double max_extent) {
  double extent = 0;
  for (int a = 0; a < 3; ++a) extent = std::max(extent, shape.bounds.max[a] - shape.bounds.min[a]);
  if (extent > max_extent) {
    char text[160];
    std::snprintf(text, sizeof text, "expected a shape at most 10 x the domain's largest extent (%g m), got one %g m across",
                  max_extent, extent);
    throw GeometryError(std::string(text) + "; check the file's units and the scale");
  }
}

// OpenVDB builds the narrow band over the whole surface: area / voxel^2 x band voxels.
void check_band_size(const SolidShape& shape, double voxel, double band_voxels, std::size_t max_voxels) {
  double area = 0;
  for (const auto& t : shape.triangles) {
    double e1[3], e2[3];
    for (int a = 0; a < 3; ++a) {
      e1[a] = shape.vertices[t[1]][a] - shape.vertices[t[0]][a];
      e2[a] = shape.vertices[t[2]][a] - shape.vertices[t[0]][a];
    }
    const double c[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    area += 0.5 * std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  }
  const double voxels = area / (voxel * voxel) * 2 * band_voxels;
  if (voxels > static_cast<double>(max_voxels)) {
    char text[200];
    std::snprintf(text, sizeof text, "its surface (%g m^2) needs a narrow band of about %.3g voxels of %g m, more than the limit of %zu",
                  area, voxels, voxel, max_voxels);
    throw GeometryError(std::string(text) + ": use a larger solver.particle_spacing or a smaller shape");
  }
}

template <class Sample>
void fill_grid(SolidShape& shape, Sample&& sample) {
  shape.distance.resize(static_cast<std::size_t>(shape.dims[0]) * shape.dims[1] * shape.dims[2]);
  std::size_t n = 0;
  for (int k = 0; k < shape.dims[2]; ++k)
    for (int j = 0; j < shape.dims[1]; ++j)
      for (int i = 0; i < shape.dims[0]; ++i) shape.distance[n++] = sample(i, j, k);
}

}  // namespace

bool geometry_available() { return true; }

SolidShape load_solid_shape(const std::string& file, bool level_set, const std::string& grid_name,
                            const Placement& placement, double voxel, double band, const Box* clip,
                            std::size_t max_voxels, double max_extent) {
  SolidShape shape;
  openvdb::initialize();
  const float exterior = static_cast<float>(std::ceil(band / voxel) + 2);
  if (level_set) {
    // The level set's zero crossing, re-distanced like a mesh: the file's own narrow band may be
    // narrower than the kernel's reach, and any placement (non-uniform scale too) stays exact.
    level_set_triangles(*read_level_set(file, grid_name), placement, shape);
  } else {
    read_mesh(file, placement, shape);
  }
  shape.open_edges = count_open_edges(shape);
  set_bounds(shape);
  check_extent(shape, max_extent);
  check_band_size(shape, voxel, exterior, max_voxels);
  const openvdb::Coord first = lay_out_grid(shape, voxel, band, clip, max_voxels);
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  for (const Point& v : shape.vertices) points.emplace_back(v[0] / voxel, v[1] / voxel, v[2] / voxel);
  for (const auto& t : shape.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  // Points in index space with a unit transform: the dense grid's voxels are the VDB's.
  const auto xform = openvdb::math::Transform::createLinearTransform(1.0);
  openvdb::FloatGrid::Ptr sdf =
      shape.closed() ? openvdb::tools::meshToSignedDistanceField<openvdb::FloatGrid>(
                           *xform, points, triangles, {}, exterior, std::numeric_limits<float>::max())
                     : openvdb::tools::meshToUnsignedDistanceField<openvdb::FloatGrid>(*xform, points, triangles, {},
                                                                                         exterior);
  const auto accessor = sdf->getConstAccessor();
  fill_grid(shape, [&](int i, int j, int k) {
    return accessor.getValue(first.offsetBy(i, j, k)) * static_cast<float>(voxel);
  });
  return shape;
}

#else

bool geometry_available() { return false; }

SolidShape load_solid_shape(const std::string&, bool, const std::string&, const Placement&, double, double, const Box*,
                            std::size_t, double) {
  throw GeometryError("this build of pbf has no OpenVDB or Assimp: mesh and level-set shapes are not available");
}

#endif

}  // namespace pbf
