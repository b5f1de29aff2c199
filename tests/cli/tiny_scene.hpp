#pragma once
// The scene the binary's tests run when what it simulates does not matter.
namespace pbf::test {

/// A 3-frame scene of a few hundred particles.
inline const char* const kTinyScene = R"(name: tiny
output: { fps: 30, frames: 3 }
solver: { particle_spacing: 0.04 }
domain: { min: [0, 0, 0], max: [0.6, 0.5, 0.4] }
fluid:
  - box: { min: [0, 0, 0], max: [0.2, 0.3, 0.4] }
)";

}  // namespace pbf::test
