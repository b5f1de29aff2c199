#pragma once
// Running a scene through the library into a given folder, optionally a range or a resume,
// collecting the notes it gives.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pbf/run.hpp"
#include "pbf/scene.hpp"

namespace pbf::test {

/// run_scene into `dir`; the run's notes and warnings go to `notes` when given.
inline RunSummary run_into(const Scene& scene, const std::filesystem::path& dir, std::optional<FrameSpan> frames = {},
                           bool resume = false, std::vector<std::string>* notes = nullptr) {
  RunOptions options;
  options.output_dir = dir;
  options.frames = frames;
  options.resume = resume;
  if (notes) options.on_note = [notes](const std::string& m) { notes->push_back(m); };
  return run_scene(scene, options);
}

/// True when one of the lines contains `text`.
inline bool any_contains(const std::vector<std::string>& lines, const std::string& text) {
  for (const std::string& line : lines)
    if (line.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace pbf::test
