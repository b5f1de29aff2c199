#pragma once
/// @file surface.hpp
/// @brief Fluid surfaces as OpenVDB narrow-band level sets, built from particle frames.
///
/// The particles' SPH density (poly6 kernel of the solver's radius, normalised so that the
/// rest lattice has density 1) is splatted onto a sparse grid; the level set `surface` has its
/// zero crossing where that density falls to `output.surface.iso` of rest density, re-distanced
/// (a true signed distance to the iso-surface, negative inside), optionally smoothed with
/// OpenVDB's level-set filter. Optional extra grids: `density` (fog volume) and `velocity`.
///
/// Without OpenVDB (PBF_WITH_OPENVDB=OFF) only surface_available() and write_surface() exist,
/// and write_surface() throws.
#include <filesystem>
#include <string>
#include <vector>

#include "pbf/errors.hpp"
#include "pbf/frame.hpp"
#include "pbf/io.hpp"
#include "pbf/scene.hpp"

#if defined(PBF_WITH_OPENVDB) && PBF_WITH_OPENVDB
#include <openvdb/openvdb.h>
#endif

namespace pbf {

#if defined(PBF_WITH_OPENVDB) && PBF_WITH_OPENVDB

/// True: this build writes VDB surfaces.
bool surface_available();

/// Builds the grids `scene.output.surface` asks for from one frame and writes them to vdb_path
/// with the file metadata of surface_file_metadata(),
/// atomically (temporary file + rename). Identical input gives a bitwise-identical file.
/// Ignores `output.surface.enabled`: the caller decides whether to surface. Throws IoError.
void write_surface(const Scene& scene, const ParticleFrame& frame, const std::filesystem::path& vdb_path);

/// Which scalar field the level set is drawn from (docs/surface.md compares them):
///  - Density: the SPH density rho / rho_rest (poly6); sparse spray falls below iso and is lost.
///  - Spray: each particle's kernel weighted by 1 / its own density (the SPH colour field of
///    V_i = m / rho_i): 1 in the bulk and at a lone particle's centre, so spray keeps its volume.
///  - Anisotropic: Yu & Turk 2013: smoothed centres, ellipsoids from a weighted PCA of the
///    neighbors, weighted like Spray and by det G so that each kernel keeps its integral.
using SurfaceMethod = SurfaceOutput::Method;

/// How the density is turned into a signed distance (see level_set.cpp).
enum class Redistance {
  ClosestPoint,  ///< distance to Newton-projected iso-surface points (default: fast, 2nd order)
  FastSweeping,  ///< OpenVDB's tools::fogToSdf on the band (first order; reference)
};

/// Everything surfacing needs, resolved from a scene (or set directly by tests and benchmarks).
struct SurfaceParams {
  double voxel_size = 0.01;        ///< world units per voxel
  double particle_spacing = 0.02;  ///< rest lattice spacing; with kernel_radius sets the density scale
  double kernel_radius = 0.04;     ///< poly6 support radius of the density splat
  double iso = 0.5;                ///< zero crossing where the field = iso (1 in the resting bulk)
  SurfaceMethod method = SurfaceMethod::Density;
  int smoothing = 0;               ///< mean-value filter passes on the level set
  int half_width = 3;              ///< narrow band, voxels on each side of the zero crossing
  bool density_grid = false;       ///< also write `density`
  bool velocity_grid = false;      ///< also write `vel`
  bool half_float = false;         ///< store floats as 16-bit halves in the file
  Redistance redistance = Redistance::ClosestPoint;
};

/// scene.output.surface and scene.solver, with defaults resolved (voxel = spacing / 2,
/// kernel radius = 2 x spacing when zero). Throws InputError on non-positive sizes.
SurfaceParams surface_params(const Scene& scene);

/// One frame's particles as splat kernels: w_i (1 - |G_i (x - c_i)|^2)^3, normalised so that
/// the rest lattice sums to 1. `metrics` holds M_i = G_i^T G_i (xx, xy, xz, yy, yz, zz, in
/// 1/m^2) for anisotropic kernels and is empty for spheres of `radius`.
struct SplatKernels {
  std::vector<float> centres;  ///< 3 per particle, metres
  std::vector<float> weights;  ///< 1 per particle
  std::vector<float> metrics;  ///< 6 per particle, or empty
  double radius = 0;           ///< the largest sphere radius or ellipsoid semi-axis
};

/// The kernels of `params.method` for one frame (spheres of the kernel radius but for the
/// anisotropic method). The anisotropic method's neighbors (for the PCA) come from
/// a uniform grid of kernel-radius cells built here on the host: a ParticleFrame has no access to
/// the solver's device grid. Deterministic: each particle sums its neighbors in one fixed order.
SplatKernels particle_kernels(const ParticleFrame& frame, const SurfaceParams& params);

/// The splat of one frame: normalised density rho / rho_rest (fog volume, 0 outside, active
/// where > 0) and, when asked, the kernel-weighted mean velocity on the same voxels.
struct DensityField {
  openvdb::FloatGrid::Ptr density;
  openvdb::Vec3SGrid::Ptr velocity;  ///< null unless with_velocity
};

/// Splats the particles' poly6 kernels, in parallel over leaf nodes; only voxels within the
/// kernel radius of a particle are touched. Deterministic: each voxel sums its particles in
/// particle order whatever the thread count.
DensityField rasterize_density(const ParticleFrame& frame, const SurfaceParams& params, bool with_velocity);

/// The field of any method: the kernels splatted like rasterize_density (same leaf gather, same
/// determinism). With velocity, the kernel-weighted mean particle velocity on the same voxels.
DensityField rasterize_kernels(const SplatKernels& kernels, const ParticleFrame& frame, const SurfaceParams& params,
                               bool with_velocity);

/// The spray-preserving step: every particle the field leaves outside its iso-surface (field
/// below iso at the particle) gets a drop of its own rest volume s^3: a poly6 bump of the kernel
/// radius whose iso-crossing is at (3 / 4 pi)^(1/3) s, combined by max (not summed), so a lone
/// particle becomes a sphere of volume s^3 and bulk water is left alone. Returns the drop count.
std::size_t add_spray_drops(openvdb::FloatGrid& field, const ParticleFrame& frame, const SurfaceParams& params);

/// The narrow-band level set (class level set, background half_width x voxel) whose zero
/// crossing is the iso-density surface, re-distanced (params.redistance) and smoothed
/// `params.smoothing` times. Named "surface".
openvdb::FloatGrid::Ptr density_to_level_set(const openvdb::FloatGrid& density, const SurfaceParams& params);

/// The grids of one output file, in file order. density and velocity (named `vel`) are null
/// unless the params ask for them.
struct SurfaceGrids {
  openvdb::FloatGrid::Ptr surface;
  openvdb::FloatGrid::Ptr density;
  openvdb::Vec3SGrid::Ptr velocity;
  openvdb::MetaMap metadata;  ///< file-level metadata (write_surface: see surface_file_metadata)
};

/// particle_kernels + rasterize_kernels + density_to_level_set, with the extra grids named and
/// classed for the file. with_velocity forces the velocity grid (meshes sample it) even when the
/// params do not ask to write it.
SurfaceGrids build_surface(const ParticleFrame& frame, const SurfaceParams& params, bool with_velocity = false);

/// A closed triangle mesh of the level set's zero crossing, counter-clockwise seen from outside.
struct SurfaceMesh {
  std::vector<openvdb::Vec3s> points;      ///< metres
  std::vector<openvdb::Vec3I> triangles;   ///< indices into points
  std::vector<openvdb::Vec3s> normals;     ///< unit, outward (level-set gradient), per point
  std::vector<openvdb::Vec3s> velocities;  ///< m/s per point (from the velocity grid; 0 without one)
};

/// tools::volumeToMesh at 0 with `adaptivity` (0: uniform quads), quads split into triangles
/// along their shorter diagonal, normals from the level set, velocities sampled trilinearly.
SurfaceMesh level_set_to_mesh(const openvdb::FloatGrid& surface, const openvdb::Vec3SGrid* velocity,
                              double adaptivity);

/// Mesh file formats (output.mesh.formats).
using MeshFormat = MeshOutput::Format;

/// Writes the mesh atomically: binary little-endian PLY (vertex x y z nx ny nz vx vy vz, face
/// list), VTK XML PolyData (Normals, velocity, field TimeValue = time) or Wavefront OBJ (v, vn,
/// f; no velocity). Identical meshes give identical bytes. Throws IoError.
void write_mesh(const SurfaceMesh& mesh, MeshFormat format, double time, const std::filesystem::path& path);

/// The surface and mesh outputs one scene asks for on one frame, to the files of the output
/// folder `dir` (surface/<name>.<FFFF>.vdb when `vdb`, mesh/<name>.<FFFF>.<ext> when `mesh`),
/// from one level set. Returns the files written: surface_output_paths().
std::vector<std::filesystem::path> write_surface_outputs(const Scene& scene, const ParticleFrame& frame,
                                                         const std::filesystem::path& dir, bool vdb, bool mesh);
/// "+y" for gravity along -y (pbf's default), generally the axis opposite the largest
/// component of gravity; "+y" without gravity.
std::string up_axis(const Vec3& gravity);

/// File-level metadata of a frame's .vdb: frame (int), time (s), fps, scene (name), creator
/// ("pbf X.Y.Z"), pbf_version, units ("m"), velocity_units ("m/s"), up_axis (see up_axis()).
openvdb::MetaMap surface_file_metadata(const Scene& scene, const ParticleFrame& frame);


/// Writes the non-null grids to path atomically (Blosc-compressed; sets each grid's
/// saveFloatAsHalf to params.half_float). The file's UUID is derived from its contents, so
/// identical grids give identical bytes. Throws IoError.
void write_vdb(const SurfaceGrids& grids, const SurfaceParams& params, const std::filesystem::path& path);

#else  // built without OpenVDB

inline bool surface_available() { return false; }

inline void write_surface(const Scene&, const ParticleFrame&, const std::filesystem::path& vdb_path) {
  throw IoError(vdb_path.string() + ": this pbf was built without OpenVDB (PBF_WITH_OPENVDB=OFF); "
                "VDB surfaces are unavailable");
}

inline std::vector<std::filesystem::path> write_surface_outputs(const Scene&, const ParticleFrame&,
                                                                const std::filesystem::path& dir, bool, bool) {
  throw IoError(dir.string() + ": this pbf was built without OpenVDB (PBF_WITH_OPENVDB=OFF); "
                "surfaces and meshes are unavailable");
}

#endif

/// Frame `frame`'s level set in the output folder `dir`: surface/<name>.<FFFF>.vdb.
inline std::filesystem::path surface_file(const Scene& scene, int frame, const std::filesystem::path& dir) {
  return dir / "surface" / frame_file_name(scene.name, frame, "vdb");
}

/// Frame `frame`'s mesh in `format` in the output folder `dir`: mesh/<name>.<FFFF>.<ply|vtp|obj>.
inline std::filesystem::path mesh_file(const Scene& scene, int frame, const std::filesystem::path& dir,
                                       MeshOutput::Format format) {
  static const char* const kExtensions[] = {"ply", "vtp", "obj"};
  return dir / "mesh" / frame_file_name(scene.name, frame, kExtensions[static_cast<int>(format)]);
}

/// The files write_surface_outputs() writes for frame `frame` into the output folder `dir`:
/// surface/<name>.<FFFF>.vdb when `vdb`; when `mesh`, mesh/<name>.<FFFF>.<ext> for each of
/// output.mesh.formats and, with vtp among them, the series mesh/<name>.pvd it rewrites. `pbf
/// surface` and `pbf mesh` list them in DIR/.pbf/files/ before writing them.
inline std::vector<std::filesystem::path> surface_output_paths(const Scene& scene, int frame,
                                                               const std::filesystem::path& dir, bool vdb, bool mesh) {
  std::vector<std::filesystem::path> paths;
  if (vdb) paths.push_back(surface_file(scene, frame, dir));
  if (!mesh) return paths;
  bool vtp = false;
  for (MeshOutput::Format format : scene.output.mesh.formats) {
    paths.push_back(mesh_file(scene, frame, dir, format));
    vtp = vtp || format == MeshOutput::Format::Vtp;
  }
  if (vtp) paths.push_back(dir / "mesh" / (scene.name + ".pvd"));
  return paths;
}

}  // namespace pbf
