#pragma once
// The scenes the farm tests run: the chunked dam break that checkpoints every 5 frames, and a
// longer, finer one that is still running when a test signals it.
#include <string>

#include "pbf/scene.hpp"

namespace pbf::test {

/// A small dam break (spacing 0.05) for `frames` frames at 30 fps, a checkpoint every 5 frames,
/// the newest 10 kept.
inline std::string chunked_scene_text(int frames) {
  return R"(name: chunked
output: { fps: 30, frames: )" +
         std::to_string(frames) + R"(, checkpoint_every: 5, checkpoint_keep: 10 }
solver: { particle_spacing: 0.05 }
domain: { min: [0, 0, 0], max: [1.6, 0.8, 0.5] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.6, 0.5] }
)";
}

inline Scene chunked_scene(int frames) { return load_scene_from_string(chunked_scene_text(frames), "chunked.yaml"); }

/// 60 frames of a finer dam break: seconds of work, so a test can signal it mid-run.
inline const char* const kLongScene = R"(name: long
output: { fps: 30, frames: 60 }
solver: { particle_spacing: 0.025 }
domain: { min: [0, 0, 0], max: [1.6, 0.8, 0.5] }
fluid:
  - box: { min: [0, 0, 0], max: [0.5, 0.6, 0.5] }
)";

}  // namespace pbf::test
