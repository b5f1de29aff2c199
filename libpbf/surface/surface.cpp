/// @file surface.cpp
/// @brief The surfacing stage's entry points: scene settings -> kernels -> field -> level set
/// -> one .vdb and/or meshes per frame.
#include <cmath>
#include <string>

#include "pbf/io.hpp"
#include "pbf/surface.hpp"

namespace pbf {

bool surface_available() { return true; }

SurfaceParams surface_params(const Scene& scene) {
  const SurfaceOutput& out = scene.output.surface;
  SurfaceParams p;
  p.particle_spacing = scene.solver.particle_spacing;
  p.method = out.method;
  const double scale = out.kernel_scale > 0 ? out.kernel_scale
                       : scene.solver.kernel_radius > 0 ? scene.solver.kernel_radius / p.particle_spacing
                                                        : 2.0;
  p.kernel_radius = scale * p.particle_spacing;
  p.voxel_size = out.voxel_size > 0 ? out.voxel_size : p.particle_spacing / (out.resolution > 0 ? out.resolution : 2);
  p.iso = out.iso > 0 ? out.iso : surface_default_iso(out.method);
  p.smoothing = out.smoothing;
  p.density_grid = out.density_grid;
  p.velocity_grid = out.velocity_grid;
  p.half_float = out.half_float;
  const std::string where = scene.source.empty() ? "scene" : scene.source;
  if (!(p.particle_spacing > 0) || !(p.voxel_size > 0) || !(p.kernel_radius >= p.particle_spacing))
    throw InputError(where + ": surfacing needs solver.particle_spacing > 0, output.surface.voxel_size > 0 and "
                     "a kernel radius >= particle_spacing");
  if (!(p.iso > 0) || p.smoothing < 0)
    throw InputError(where + ": output.surface: iso must be > 0 and smoothing >= 0");
  return p;
}

SurfaceGrids build_surface(const ParticleFrame& frame, const SurfaceParams& params, bool with_velocity) {
  openvdb::initialize();
  const bool velocity = params.velocity_grid || with_velocity;
  DensityField field = params.method == SurfaceMethod::Anisotropic
                           ? rasterize_kernels(particle_kernels(frame, params), frame, params, velocity)
                           : rasterize_density(frame, params, velocity);
  if (params.method != SurfaceMethod::Density) add_spray_drops(*field.density, frame, params);
  SurfaceGrids grids;
  grids.surface = density_to_level_set(*field.density, params);
  grids.surface->setCreator("pbf");
  grids.surface->insertMeta("pbf_iso", openvdb::FloatMetadata(static_cast<float>(params.iso)));
  grids.surface->insertMeta("pbf_kernel_radius", openvdb::FloatMetadata(static_cast<float>(params.kernel_radius)));
  grids.surface->insertMeta("pbf_smoothing", openvdb::Int32Metadata(params.smoothing));
  static const char* const kMethodNames[] = {"density", "spray", "anisotropic"};
  grids.surface->insertMeta("pbf_method",
                            openvdb::StringMetadata(kMethodNames[static_cast<int>(params.method)]));
  if (params.density_grid) {
    grids.density = field.density;  // the method's field: 1 in the bulk, a fog volume for renderers
    grids.density->setCreator("pbf");
  }
  if (velocity) {
    grids.velocity = field.velocity;  // m/s, world space
    grids.velocity->setName("vel");   // the name Blender detects as velocity and Houdini expects
    grids.velocity->setCreator("pbf");
  }
  return grids;
}

std::string up_axis(const Vec3& gravity) {
  int axis = 1;
  for (int a = 0; a < 3; ++a)
    if (std::abs(gravity[a]) > std::abs(gravity[axis])) axis = a;
  const bool down_is_negative = !(gravity[axis] > 0);  // no gravity: +y
  return std::string(down_is_negative ? "+" : "-") + "xyz"[axis];
}

openvdb::MetaMap surface_file_metadata(const Scene& scene, const ParticleFrame& frame) {
  openvdb::MetaMap meta;
  meta.insertMeta("frame", openvdb::Int32Metadata(frame.frame));
  meta.insertMeta("time", openvdb::DoubleMetadata(frame.time));
  meta.insertMeta("fps", openvdb::DoubleMetadata(scene.output.fps));
  meta.insertMeta("scene", openvdb::StringMetadata(scene.name));
  meta.insertMeta("creator", openvdb::StringMetadata(std::string("pbf ") + PBF_VERSION));
  meta.insertMeta("pbf_version", openvdb::StringMetadata(PBF_VERSION));
  meta.insertMeta("units", openvdb::StringMetadata("m"));
  meta.insertMeta("velocity_units", openvdb::StringMetadata("m/s"));
  meta.insertMeta("up_axis", openvdb::StringMetadata(up_axis(scene.solver.gravity)));
  return meta;
}

void write_surface(const Scene& scene, const ParticleFrame& frame, const std::filesystem::path& vdb_path) {
  const SurfaceParams params = surface_params(scene);
  SurfaceGrids grids = build_surface(frame, params);
  grids.metadata = surface_file_metadata(scene, frame);
  write_vdb(grids, params, vdb_path);
}

std::vector<std::filesystem::path> write_surface_outputs(const Scene& scene, const ParticleFrame& frame,
                                                         const std::filesystem::path& dir, bool vdb, bool mesh) {
  if (!vdb && !mesh) return {};
  const SurfaceParams params = surface_params(scene);
  SurfaceGrids grids = build_surface(frame, params, mesh);
  grids.metadata = surface_file_metadata(scene, frame);
  if (mesh) {
    const SurfaceMesh m = level_set_to_mesh(*grids.surface, grids.velocity.get(), scene.output.mesh.adaptivity);
    for (MeshOutput::Format format : scene.output.mesh.formats) {
      write_mesh(m, format, frame.time, mesh_file(scene, frame.frame, dir, format));
      if (format == MeshOutput::Format::Vtp) write_pvd(dir / "mesh", scene.name, scene.output.fps, "vtp");
    }
  }
  if (vdb) {
    if (!params.velocity_grid) grids.velocity = nullptr;  // sampled for the mesh only
    write_vdb(grids, params, surface_file(scene, frame.frame, dir));
  }
  return surface_output_paths(scene, frame.frame, dir, vdb, mesh);
}

}  // namespace pbf
