/// @file read_shapes.cpp
/// @brief Box, sphere, mesh and vdb shapes as the volume sections give them, and the `fluid` list.
#include <algorithm>
#include <filesystem>
#include <memory>
#include <system_error>

#include "pbf/geometry.hpp"
#include "scene_math.hpp"
#include "section_readers.hpp"

namespace pbf::scene_yaml {

using scene_limits::kMaxCoordinate;
using scene_math::largest_extent;

namespace {

/// Metres. Lets a volume touch the domain walls although its bounds went through decimal text.
constexpr double kInsideTolerance = 1e-9;

/// The largest signed-distance grid of one shape (4 bytes a voxel, on the host and the device).
constexpr std::size_t kMaxShapeVoxels = std::size_t{1} << 26;

/// A file path relative to the scene file's folder (or the working folder for text scenes).
std::string resolve_path(const Field& f) {
  if (!is_plain_scalar(f.node) || f.node.Scalar().empty()) f.expected("a file name");
  std::filesystem::path p(f.node.Scalar());
  if (p.is_relative()) {
    const std::filesystem::path scene_dir = std::filesystem::path(*f.file).parent_path();
    std::error_code ec;
    if (!scene_dir.empty() && std::filesystem::is_directory(scene_dir, ec)) p = scene_dir / p;
  }
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(p, ec);
  return (ec ? p : absolute).lexically_normal().string();
}

Vec3 to_scale(const Field& f) {
  const Range positive = interval(1e-6, 1e6, "[]");
  if (f.node.IsSequence()) return to_vec3(f, positive);
  const double s = to_number(f, positive);
  return {s, s, s};
}

/// `mesh: {file, scale, rotate, translate}` or `vdb: {file, grid, ...}`, loaded and placed; a mesh
/// that is not closed is accepted with a warning (a thin shell).
ShapeFile read_shape_file(const Field& f, bool level_set, const ShapeContext& ctx) {
  const MapReader m(f, level_set ? std::vector<std::string>{"file", "grid", "scale", "rotate", "translate"}
                                 : std::vector<std::string>{"file", "scale", "rotate", "translate"});
  ShapeFile sf;
  const Field file = m.require("file");
  sf.file = resolve_path(file);
  if (auto g = m.get("grid")) {
    if (!is_plain_scalar(g->node) || g->node.Scalar().empty()) g->expected("a grid name");
    sf.grid = g->node.Scalar();
  }
  if (auto sc = m.get("scale")) sf.placement.scale = to_scale(*sc);
  opt_vec3(m, "rotate", sf.placement.rotate, interval(-1e5, 1e5, "[]", "degrees"));
  if (auto t = m.get("translate")) sf.placement.translate = to_position(*t);
  const SolverSettings& solver = *ctx.solver;
  const double voxel = solver.particle_spacing / 2;
  const double band = 2 * solver.particle_spacing + std::max(solver.kernel_radius, 2 * solver.particle_spacing);
  try {
    sf.shape = std::make_shared<const SolidShape>(
        load_solid_shape(sf.file, level_set, sf.grid, sf.placement, voxel, band, ctx.clip, kMaxShapeVoxels,
                         10 * ctx.domain_extent));
  } catch (const GeometryError& e) {
    file.fail(e.what());
  }
  if (!sf.shape->closed() && ctx.warnings) {
    const FileLoc at = file.loc();
    ctx.warnings->push_back(at.file + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) + ": " +
                            file.path + ": mesh is not closed (" + std::to_string(sf.shape->open_edges) +
                            " edges with one face): it is a thin shell (unsigned distance), and fluid passes its holes");
  }
  return sf;
}

}  // namespace

Box read_min_max(const MapReader& m) {
  Box b;
  b.min = to_position(m.require("min"));
  const Field max = m.require("max");
  b.max = to_position(max);
  for (int a = 0; a < 3; ++a) {
    if (!(b.min[a] < b.max[a])) {
      max.fail("expected every coordinate greater than min " + format_vec(b.min) + ", got " +
               format_vec(b.max));
    }
  }
  return b;
}

Shape read_shape(const MapReader& m, const ShapeContext* files) {
  const std::string kind = require_one_of(m, files ? std::vector<std::string>{"box", "sphere", "mesh", "vdb"}
                                                  : std::vector<std::string>{"box", "sphere"});
  Shape s;
  const auto box = m.get("box");
  const auto sphere = m.get("sphere");
  if (box) {
    s.field = *box;
    s.box = read_min_max(MapReader(*box, {"min", "max"}));
    s.bounds = s.box;
    return s;
  }
  if (!sphere) {
    s.level_set = kind == "vdb";
    s.field = *m.get(kind);
    s.file = read_shape_file(s.field, s.level_set, *files);
    s.bounds = s.file->shape->bounds;
    return s;
  }
  s.is_sphere = true;
  s.field = *sphere;
  const MapReader sm(*sphere, {"center", "radius"});
  s.sphere.center = to_position(sm.require("center"));
  s.sphere.radius = to_number(sm.require("radius"), interval(0, kMaxCoordinate, "(]"));
  s.bounds = scene_math::sphere_bounds(s.sphere);
  return s;
}

std::string describe_volume(const Shape& s) {
  return (s.is_sphere ? "a sphere reaching " : s.file ? "a shape reaching " : "") + format_box(s.bounds);
}

// An axis-aligned box holds a sphere exactly when it holds the sphere's bounding box.
bool inside(const Box& inner, const Box& outer) {
  for (int a = 0; a < 3; ++a) {
    if (inner.min[a] < outer.min[a] - kInsideTolerance || inner.max[a] > outer.max[a] + kInsideTolerance) {
      return false;
    }
  }
  return true;
}

bool overlaps(const Shape& s, const Box& domain) {
  if (!s.is_sphere) {
    for (int a = 0; a < 3; ++a) {
      if (!(s.bounds.min[a] < domain.max[a] && s.bounds.max[a] > domain.min[a])) return false;
    }
    return true;
  }
  double d2 = 0;  // squared distance from the centre to the nearest point of the domain
  for (int a = 0; a < 3; ++a) {
    const double nearest_point = std::clamp(s.sphere.center[a], domain.min[a], domain.max[a]);
    d2 += (s.sphere.center[a] - nearest_point) * (s.sphere.center[a] - nearest_point);
  }
  return d2 < s.sphere.radius * s.sphere.radius;
}

Range velocity_range() { return interval(-1e4, 1e4, "[]"); }

std::vector<FluidVolume> read_fluid(const Field& f, const Box& domain, const SolverSettings& solver,
                                    std::vector<std::string>& warnings) {
  if (!f.node.IsSequence() || f.node.size() == 0) f.expected("a non-empty sequence of fluid volumes");
  // Counted before reading: each volume costs a pass of the lattice fill.
  if (f.node.size() > scene_limits::kMaxFluidVolumes) {
    f.fail("expected at most " + std::to_string(scene_limits::kMaxFluidVolumes) + " fluid volumes, got " +
           std::to_string(f.node.size()));
  }
  std::vector<FluidVolume> volumes;
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    const MapReader m(f.item(i), {"box", "sphere", "mesh", "vdb", "velocity"});
    const ShapeContext files{&solver, &domain, largest_extent(domain), &warnings};
    const Shape s = read_shape(m, &files);
    if (s.file && !s.file->shape->closed())
      s.field.fail("expected a closed mesh to fill with fluid, got one with " +
                   std::to_string(s.file->shape->open_edges) + " edges that have only one face");
    if (!inside(s.bounds, domain)) {
      s.field.fail("expected a volume inside the domain " + format_box(domain) + ", got " +
                   describe_volume(s));
    }
    FluidVolume v;
    v.shape = s.file ? (s.level_set ? FluidVolume::Shape::Vdb : FluidVolume::Shape::Mesh)
                     : s.is_sphere ? FluidVolume::Shape::Sphere : FluidVolume::Shape::Box;
    if (s.file) v.file = *s.file;
    if (s.is_sphere) v.sphere = s.sphere; else v.box = s.box;
    opt_vec3(m, "velocity", v.velocity, velocity_range());
    volumes.push_back(v);
  }
  return volumes;
}

}  // namespace pbf::scene_yaml
