#pragma once
/// @file grid_util.hpp
/// @brief (internal) What the surfacing passes share: integer cell coordinates packed into one
/// sortable key, and 4-float vectors for the voxel rows.
#include <array>
#include <cstdint>
#include <cstring>

namespace pbf::surface_detail {

/// Cell coordinates packed 21 bits per axis (x highest, so keys sort like (x, y, z)): +-2^20
/// cells per axis.
constexpr int kKeyBits = 21;
constexpr std::int64_t kKeyBias = std::int64_t(1) << (kKeyBits - 1);

inline std::uint64_t pack_cell(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (static_cast<std::uint64_t>(x + kKeyBias) << (2 * kKeyBits)) |
         (static_cast<std::uint64_t>(y + kKeyBias) << kKeyBits) | static_cast<std::uint64_t>(z + kKeyBias);
}

inline std::array<std::int64_t, 3> unpack_cell(std::uint64_t key) {
  const std::uint64_t mask = (std::uint64_t(1) << kKeyBits) - 1;
  return {static_cast<std::int64_t>((key >> (2 * kKeyBits)) & mask) - kKeyBias,
          static_cast<std::int64_t>((key >> kKeyBits) & mask) - kKeyBias,
          static_cast<std::int64_t>(key & mask) - kKeyBias};
}

/// Four floats that GCC and Clang operate on lane by lane (SSE, NEON or plain scalar code).
typedef float Float4 __attribute__((vector_size(16)));

inline Float4 load4(const float* p) {
  Float4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

inline void store4(float* p, const Float4& v) { std::memcpy(p, &v, sizeof v); }

}  // namespace pbf::surface_detail
