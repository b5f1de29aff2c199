#pragma once
// Bitwise comparison of arrays, for outputs that must match exactly (so -0.0 and 0.0 differ).
#include <cstring>
#include <vector>

namespace pbf::test {

/// True when both hold the same number of elements with the same bytes.
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace pbf::test
