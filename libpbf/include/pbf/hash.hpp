#pragma once
/// @file hash.hpp
/// @brief 64-bit FNV-1a (Fowler, Noll, Vo), the one hash pbf writes into files: the scene hash
/// that output folders and checkpoints carry, the checkpoint checksum, the kernel sources' digest
/// and the host tag. Its values are part of those formats and never change.
#include <cstdint>
#include <string_view>

namespace pbf {

/// FNV-1a's 64-bit offset basis: the hash of no bytes.
constexpr std::uint64_t kFnv1a64Basis = 14695981039346656037ull;

/// FNV-1a of `bytes`, continuing from `hash` (the hash of the bytes before them), so that
/// `fnv1a64(b, fnv1a64(a)) == fnv1a64(a + b)`.
std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t hash = kFnv1a64Basis);

}  // namespace pbf
