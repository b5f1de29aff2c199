#pragma once
// Golden statistics of the scenes in scenes/: each run at half resolution for 12 frames. The
// regression test compares against them; pbf-update-goldens (scripts/dev/update-goldens.sh) writes
// them, deliberately, after a change meant to alter the simulation. No switch turns the test
// into a writer.
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "pbf/io.hpp"
#include "pbf/scene.hpp"

namespace pbf::test {

constexpr int kGoldenFrames = 12;
inline const char* const kGoldenHeader = "frame,particles,density_error,max_speed,kinetic_energy";

/// The scene at half the resolution (1/8 of the particles) and for `frames` frames.
inline Scene coarse(Scene s, int frames) {
  s.solver.particle_spacing *= 2;
  s.solver.kernel_radius *= 2;
  s.solver.relaxation = 0;  // the solver's choice at the new resolution
  s.output.surface.voxel_size *= 2;
  s.output.frames = frames;
  s.output.surface.enabled = false;
  s.output.preview.enabled = false;
  return s;
}

inline void write_golden(const fs::path& path, const StatsTable& stats) {
  std::ofstream out(path);
  out << kGoldenHeader << "\n";
  char line[256];
  for (const FrameStats& r : stats.rows()) {
    std::snprintf(line, sizeof line, "%d,%zu,%.6g,%.6g,%.6g\n", r.frame, r.particles, r.density_error, r.max_speed,
                  r.kinetic_energy);
    out << line;
  }
  if (!out) throw IoError(path.string() + ": cannot write the golden statistics");
}

/// Empty when the file is missing or malformed (the test then fails naming it).
inline std::vector<FrameStats> read_golden(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<FrameStats> rows;
  if (!std::getline(in, line) || line != kGoldenHeader) return rows;
  while (std::getline(in, line)) {
    FrameStats r;
    if (std::sscanf(line.c_str(), "%d,%zu,%lf,%lf,%lf", &r.frame, &r.particles, &r.density_error, &r.max_speed,
                    &r.kinetic_energy) != 5)
      return {};
    rows.push_back(r);
  }
  return rows;
}

}  // namespace pbf::test
