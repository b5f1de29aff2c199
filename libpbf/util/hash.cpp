/// @file hash.cpp
/// @brief 64-bit FNV-1a (see pbf/hash.hpp).
#include "pbf/hash.hpp"

namespace pbf {

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t hash) {
  constexpr std::uint64_t kPrime = 1099511628211ull;
  for (const char c : bytes) hash = (hash ^ static_cast<unsigned char>(c)) * kPrime;
  return hash;
}

}  // namespace pbf
