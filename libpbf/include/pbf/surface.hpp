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

#include "pbf/errors.hpp"
#include "pbf/frame.hpp"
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
  double iso = 0.5;                ///< zero crossing where density = iso x rest density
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

/// "+y" for gravity along -y (pbf's default), generally the axis opposite the largest
/// component of gravity; "+y" without gravity.
std::string up_axis(const Vec3& gravity);

/// File-level metadata of a frame's .vdb: frame (int), time (s), fps, scene (name), creator
/// ("pbf X.Y.Z"), pbf_version, units ("m"), velocity_units ("m/s"), up_axis (see up_axis()).
openvdb::MetaMap surface_file_metadata(const Scene& scene, const ParticleFrame& frame);

/// rasterize_density + density_to_level_set, with the extra grids named and classed for the file.
SurfaceGrids build_surface(const ParticleFrame& frame, const SurfaceParams& params);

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

#endif

}  // namespace pbf
