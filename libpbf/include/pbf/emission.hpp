#pragma once
/// @file emission.hpp
/// @brief When and where the scene's emitters inject particles: a schedule that depends on
/// simulated time alone, so that runs stay bitwise reproducible and resumable.
///
/// Emitter e injects batch j (j = 0, 1, ...) at time start + j x interval while that is before
/// its end. A batch is the emitter's volume on the particle lattice (a disc: one layer of it), so
/// `interval` is the time the previous batch takes to move clear of the volume at the emitter's
/// velocity: spacing / (v . n) for a disc, (extent along v + spacing) / |v| for a box or sphere.
/// Batches never overlap each other and the injected volume is rate x time within one batch.
#include <array>
#include <cstdint>
#include <vector>

#include "pbf/scene.hpp"

namespace pbf {

struct EmitterPlan {
  std::vector<Vec3> points;  ///< one batch's particle positions at its birth
  Vec3 velocity{0, 0, 0};
  double start = 0, end = 0;  ///< s; end may be infinite
  double interval = 0;        ///< s between batches
  /// Batches born at or before simulated time t (and before end).
  std::uint64_t batches_until(double t) const;
  /// Birth time of batch j.
  double birth(std::uint64_t j) const { return start + static_cast<double>(j) * interval; }
  /// Requested volume rate, m^3/s: the batch's lattice volume / interval.
  double volume_rate(double spacing) const;
};

/// Two unit vectors spanning a disc's plane (u, w; u x w = normal for a unit normal). u is
/// perpendicular to the axis least aligned with the normal, so it is the same every run, and
/// the disc's injected layer and its outline in previews share it.
std::array<Vec3, 2> disc_axes(const Vec3& normal);

/// The scene's emitters, in scene order.
std::vector<EmitterPlan> plan_emitters(const Scene& scene);

/// Particles every emitter together injects by simulated time t.
std::uint64_t particles_emitted_until(const std::vector<EmitterPlan>& plans, double t);

/// The device's particle capacity: solver.max_particles, or by default the initial particles
/// plus everything the emitters inject by the last frame. Throws SceneError at
/// solver.max_particles when that is fewer than the initial particles, or (in a scene without
/// sinks, where nothing is ever removed) fewer than the run can reach.
std::uint64_t particle_capacity(const Scene& scene, const std::vector<EmitterPlan>& plans, std::uint64_t initial);

}  // namespace pbf
