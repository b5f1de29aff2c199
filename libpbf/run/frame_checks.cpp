// What `pbf run` refuses: outputs this build cannot make, a --frames range outside the scene, a frame that diverged.
#include <algorithm>
#include <cmath>
#include <string>

#include "pbf/preview.hpp"
#include "pbf/surface.hpp"
#include "run_internal.hpp"

namespace pbf::run_detail {

void check_outputs_available(const Scene& scene) {
  if (scene.output.surface.enabled && !surface_available())
    throw SceneError(FileLoc{scene.source}, "output.surface.enabled",
                     "expected false: this pbf was built without OpenVDB (rebuild with libopenvdb-dev installed)");
  if (scene.output.mesh.enabled && !surface_available())
    throw SceneError(FileLoc{scene.source}, "output.mesh.enabled",
                     "expected false: this pbf was built without OpenVDB (rebuild with libopenvdb-dev installed)");
  if (scene.output.preview.enabled && !preview_available())
    throw SceneError(FileLoc{scene.source}, "output.preview.enabled",
                     "expected false: this pbf was built without OSMesa (rebuild with libosmesa6-dev installed)");
}

FrameSpan checked_frame_span(const Scene& scene, const std::optional<FrameSpan>& frames) {
  const FrameSpan span = frames.value_or(FrameSpan{0, scene.output.frames});
  if (span.first < 0 || span.last < span.first || span.last > scene.output.frames)
    throw InputError("--frames: expected A:B with 0 <= A <= B <= " + std::to_string(scene.output.frames) +
                     " (output.frames), got " + std::to_string(span.first) + ":" + std::to_string(span.last));
  return span;
}

// A step that produced NaN, moved particles out of the domain, or gave a particle a speed that
// would carry it across the whole domain in one step cannot be trusted: stop. (Positions stay in
// the box, so the speed the solver derives from them never gets there; vorticity confinement
// with too large an epsilon does, and its speeds only grow. The initial velocities are the
// scene's own, so the speed is checked only once the solver has stepped.)
void check_frame_is_sane(const ParticleFrame& frame, const Scene& scene, int substeps) {
  const Box& domain = scene.domain.box;
  const double tolerance = 1e-3 * scene.solver.particle_spacing;
  const double dt = 1.0 / (scene.output.fps * std::max(1, substeps));
  double diagonal2 = 0;
  for (int a = 0; a < 3; ++a) diagonal2 += (domain.max[a] - domain.min[a]) * (domain.max[a] - domain.min[a]);
  const double max_speed2 = diagonal2 / (dt * dt);
  for (std::size_t i = 0; i < frame.size(); ++i) {
    double speed2 = 0;
    for (int a = 0; a < 3; ++a) {
      const float x = frame.positions[3 * i + a];
      const float v = frame.velocities[3 * i + a];
      if (!std::isfinite(x) || !std::isfinite(v))
        throw DivergenceError("frame " + std::to_string(frame.frame) + ": the simulation diverged (particle " +
                              std::to_string(frame.ids[i]) + " has a non-finite position or velocity)");
      if (x < domain.min[a] - tolerance || x > domain.max[a] + tolerance)
        throw DivergenceError("frame " + std::to_string(frame.frame) + ": particle " + std::to_string(frame.ids[i]) +
                              " escaped the domain");
      speed2 += double(v) * v;
    }
    if (frame.time > 0 && speed2 > max_speed2)
      throw DivergenceError("frame " + std::to_string(frame.frame) + ": the simulation diverged (particle " +
                            std::to_string(frame.ids[i]) + " moves at " + std::to_string(std::sqrt(speed2)) +
                            " m/s, across the whole domain in one step)");
  }
}

}  // namespace pbf::run_detail
