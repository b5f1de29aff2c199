/// @file memory.cpp
/// @brief Host memory available, and lower-bound estimates of what the host-side stages need.
#include "pbf/memory.hpp"

#include "scene_text.hpp"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>

namespace pbf {

namespace {

constexpr double kMiB = 1024.0 * 1024.0;

std::uint64_t saturate(double bytes) {
  if (!(bytes < 1.8e19)) return std::numeric_limits<std::uint64_t>::max();  // also NaN
  return bytes > 0 ? static_cast<std::uint64_t>(bytes) : 0;
}

/// cgroup v2's memory.max of this process's cgroup ("max" or a byte count), if there is one.
std::uint64_t cgroup_limit() {
  std::ifstream in("/sys/fs/cgroup/memory.max");
  std::string text;
  std::uint64_t limit = std::numeric_limits<std::uint64_t>::max();
  if (in >> text && text != "max") {
    std::uint64_t value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec == std::errc() && end == text.data() + text.size() && value > 0) limit = value;
  }
  return limit;
}

}  // namespace

std::uint64_t host_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGE_SIZE);
  const std::uint64_t physical = pages > 0 && page_size > 0
                                     ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page_size)
                                     : std::numeric_limits<std::uint64_t>::max();
  return std::min(physical, cgroup_limit());
}

std::string format_bytes(double bytes) {
  char text[32];
  if (!(bytes < 1.8e19)) return "more than 16 EiB";
  if (bytes >= 1024 * 1024 * kMiB)
    std::snprintf(text, sizeof text, "%.3g TiB", bytes / (1024 * 1024 * kMiB));
  else if (bytes >= 1024 * kMiB)
    std::snprintf(text, sizeof text, "%.3g GiB", bytes / (1024 * kMiB));
  else
    std::snprintf(text, sizeof text, "%.0f MiB", std::max(1.0, bytes / kMiB + 0.5));
  return text;
}

std::uint64_t estimate_lattice_memory(double particles) {
  // Position and velocity (3 doubles each), one node of the taken-points hash set.
  return saturate(particles * (2 * 24 + 32));
}

double estimate_surface_voxels(const Scene& scene, double particles) {
  const double cells_per_particle = scene.solver.particle_spacing / scene.output.surface.voxel_size;
  return particles * cells_per_particle * cells_per_particle * cells_per_particle;
}

std::uint64_t estimate_surface_memory(const Scene& scene, double particles) {
  const SurfaceOutput& s = scene.output.surface;
  // float density and float level set per voxel (in 8^3 leaf nodes, whose masks add 3%), a
  // Vec3s when the velocity grid is asked; per particle its binned position (and velocity) and
  // its sort key.
  const double per_voxel = 4.0 + 4.0 + (s.velocity_grid ? 12.0 : 0.0);
  const double per_particle = 12.0 + 16.0 + (s.velocity_grid ? 12.0 : 0.0);
  return saturate(estimate_surface_voxels(scene, particles) * per_voxel * 1.03 + particles * per_particle);
}

std::uint64_t estimate_preview_memory(const Scene& scene, double particles) {
  const PreviewOutput& p = scene.output.preview;
  const double pixels = static_cast<double>(p.width) * p.height;
  // OSMesa's RGBA colour buffer and its 24-bit depth buffer (stored in 32 bits), the RGB image;
  // per particle a position and a speed.
  return saturate(pixels * (4 + 4 + 3) + particles * 16.0);
}

void check_outputs_fit_memory(const Scene& scene, double particles, std::uint64_t available, bool surface,
                              bool preview) {
  const std::string machine = "this machine's memory (" + format_bytes(static_cast<double>(available)) + ")";
  if (surface) {
    const double need = static_cast<double>(estimate_surface_memory(scene, particles));
    if (need > static_cast<double>(available)) {
      const std::string voxels = scene_text::short_number(estimate_surface_voxels(scene, particles));
      const std::string key = "output.surface.voxel_size";
      throw SceneError(scene.where(key), key,
                       "expected a voxel size whose surfacing fits " + machine + ", got " +
                           scene_text::format_number(scene.output.surface.voxel_size) + " (at least " + voxels +
                           " voxels for " + std::to_string(static_cast<std::uint64_t>(particles)) +
                           " particles, " + format_bytes(need) + "): use a larger voxel_size");
    }
  }
  if (preview) {
    const double need = static_cast<double>(estimate_preview_memory(scene, particles));
    if (need > static_cast<double>(available)) {
      const std::string key = "output.preview.width";
      throw SceneError(scene.where(key), key,
                       "expected a preview size that fits " + machine + ", got " +
                           std::to_string(scene.output.preview.width) + "x" +
                           std::to_string(scene.output.preview.height) + " (" + format_bytes(need) + ")");
    }
  }
}

void check_enabled_outputs_fit_memory(const Scene& scene, double particles) {
  check_outputs_fit_memory(scene, particles, host_memory_bytes(), scene.output.surface.enabled,
                           scene.output.preview.enabled);
}

}  // namespace pbf
