#pragma once
/// @file scene_text.hpp
/// @brief How scene/ spells its words and numbers: the enum names the loader and writer share,
/// number text that reads back exactly, and short numbers for messages.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace pbf::scene_text {

// Names in the same order as the enums in scene.hpp.
inline const std::vector<std::string> kAnimationTypes = {"sine", "ramp", "compress"};
inline const std::vector<std::string> kColliderMotions = {"keys", "sine", "ramp", "compress"};
inline const std::vector<std::string> kInterpolations = {"linear", "smooth"};
inline const std::vector<std::string> kSlips = {"no_slip", "free_slip"};
inline const std::vector<std::string> kWalls = {"min_x", "max_x", "min_z", "max_z", "both_x", "both_z"};
inline const std::vector<std::string> kSurfaceMethods = {"density", "spray", "anisotropic"};
inline const std::vector<std::string> kMeshFormats = {"ply", "vtp", "obj"};

/// Shortest text that reads back as the same double ("0.02", not "0.020000000000000000"),
/// with whole numbers in plain digits ("100000", not "1e+05").
inline std::string format_number(double v) {
  char buf[32];
  const bool whole = std::abs(v) < 1e15 && v == std::floor(v);
  const auto end = whole ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed).ptr
                         : std::to_chars(buf, buf + sizeof buf, v).ptr;
  return std::string(buf, end);
}

/// Three significant digits ("1e-30", "1.25e+89", "0.02"), for messages about a double that may
/// lie far outside any integer type.
inline std::string short_number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

}  // namespace pbf::scene_text
