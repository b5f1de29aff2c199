#pragma once
// Two output folders of the same scene compared: the same particle frames, the same statistics.
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "pbf/io.hpp"
#include "support/files.hpp"

namespace pbf::test {

/// Frames first..last of particles/<name> exist in both folders and hold the same bytes.
inline void require_same_frames(const fs::path& a, const fs::path& b, const std::string& name, int first, int last) {
  for (int f = first; f <= last; ++f) {
    const std::string file = "particles/" + frame_file_name(name, f, "vtu");
    INFO(file);
    REQUIRE(fs::exists(a / file));
    REQUIRE(fs::exists(b / file));
    REQUIRE(read_file(a / file) == read_file(b / file));
  }
}

/// stats.csv rows without the wall-clock column, which no two runs share.
inline std::vector<std::string> stats_without_seconds(const fs::path& dir) {
  std::vector<std::string> rows;
  for (const FrameStats& r : StatsTable::load(dir / "stats.csv").rows())
    rows.push_back(std::to_string(r.frame) + " " + std::to_string(r.particles) + " " + std::to_string(r.density_error) +
                   " " + std::to_string(r.max_speed) + " " + std::to_string(r.kinetic_energy));
  return rows;
}

}  // namespace pbf::test
