#pragma once
/// @file frame.hpp
/// @brief One output frame of particles, read back from the device (or from a VTU file).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pbf {

/// Whitewater's diffuse particles at a frame, sorted by id (kernels/whitewater.cl).
struct WhitewaterFrame {
  enum Type : std::uint8_t { kSpray = 0, kFoam = 1, kBubble = 2 };
  int frame = 0;
  double time = 0;
  std::vector<float> positions;   ///< x, y, z interleaved
  std::vector<float> velocities;  ///< x, y, z interleaved
  std::vector<std::uint8_t> types;
  std::vector<float> ages;  ///< s since emission
  std::vector<uint32_t> ids;
  std::uint64_t dropped = 0;  ///< emissions refused at whitewater.max_particles, over the run

  std::size_t size() const { return ids.size(); }
};

/// Particles in id order: index i holds the particle whose stable id is ids[i].
struct ParticleFrame {
  int frame = 0;
  double time = 0;                 ///< simulated seconds, = frame / fps
  std::vector<float> positions;    ///< x, y, z interleaved (3 per particle)
  std::vector<float> velocities;   ///< x, y, z interleaved
  std::vector<float> densities;    ///< kg/m^3
  std::vector<uint32_t> ids;
  WhitewaterFrame whitewater;  ///< at the same time; empty where whitewater is off

  std::size_t size() const { return ids.size(); }
};

}  // namespace pbf
