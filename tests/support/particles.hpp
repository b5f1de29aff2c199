#pragma once
// One particle of a ParticleFrame: read its position or speed, or append one.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "pbf/frame.hpp"
#include "pbf/scene.hpp"

namespace pbf::test {

inline Vec3 position(const ParticleFrame& f, std::size_t i) {
  return {f.positions[3 * i], f.positions[3 * i + 1], f.positions[3 * i + 2]};
}

/// |v| of particle i, in double precision.
inline double speed(const ParticleFrame& f, std::size_t i) {
  double v2 = 0;
  for (int c = 0; c < 3; ++c) v2 += double(f.velocities[3 * i + c]) * f.velocities[3 * i + c];
  return std::sqrt(v2);
}

/// Appends a particle at p moving with v, at rest density 1000, with the next id.
inline void add_particle(ParticleFrame& f, const Vec3& p, const Vec3& v = {0, 0, 0}) {
  for (int c = 0; c < 3; ++c) {
    f.positions.push_back(static_cast<float>(p[c]));
    f.velocities.push_back(static_cast<float>(v[c]));
  }
  f.densities.push_back(1000.f);
  f.ids.push_back(static_cast<std::uint32_t>(f.ids.size()));
}

}  // namespace pbf::test
