#pragma once
/// @file memory.hpp
/// @brief Host memory: how much this machine offers, and what the host-side stages of a scene
/// (the lattice fill, surfacing, previews) need, estimated before anything is allocated, so a
/// scene that cannot fit is refused at its key (exit 2) instead of swapping or dying later.
///
/// The estimates are lower bounds (the data the stage cannot do without), so a refusal is never
/// wrong; a scene that passes may still need somewhat more.
#include <cstdint>
#include <string>

#include "pbf/scene.hpp"

namespace pbf {

/// Physical memory of this machine, or the memory limit of its cgroup (a container, a farm
/// job's allocation) when that is lower.
std::uint64_t host_memory_bytes();

/// The lattice fill of `particles` particles (positions, velocities, the set of taken points).
std::uint64_t estimate_lattice_memory(double particles);

/// Voxels the density splat of `particles` fluid particles fills at least: the fluid's volume
/// (one spacing^3 per particle) in voxels of output.surface.voxel_size.
double estimate_surface_voxels(const Scene& scene, double particles);

/// Surfacing one frame: the density grid and the level set over those voxels (plus the velocity
/// grid when asked), and the particles binned by leaf.
std::uint64_t estimate_surface_memory(const Scene& scene, double particles);

/// Rendering one preview: OSMesa's colour and depth buffers and the image at output.preview's
/// size, and the particles' vertex data.
std::uint64_t estimate_preview_memory(const Scene& scene, double particles);

/// Refuses (SceneError at output.surface.voxel_size or output.preview.width) a scene whose
/// surfacing (when `surface`) or preview (when `preview`) of `particles` needs more than
/// `available` bytes. `pbf run` checks the outputs the scene enables, `pbf surface` and
/// `pbf preview` the one they make.
void check_outputs_fit_memory(const Scene& scene, double particles, std::uint64_t available, bool surface,
                              bool preview);

/// check_outputs_fit_memory for the outputs the scene enables, against host_memory_bytes().
void check_enabled_outputs_fit_memory(const Scene& scene, double particles);

/// "12 MiB", "3.2 GiB": for messages.
std::string format_bytes(double bytes);

}  // namespace pbf
