#include "frame_folder.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "commands.hpp"
#include "pbf/errors.hpp"
#include "pbf/io.hpp"

namespace pbf::app {

namespace fs = std::filesystem;

FrameFolder open_frame_folder(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": no such folder");
  const fs::path scene_file = dir / "scene.yaml";
  if (!fs::is_regular_file(scene_file))
    throw InputError(scene_file.string() + ": not found (DIR must be an output folder of `pbf run`)");
  FrameFolder folder{dir, load_scene(scene_file.string()), {}};
  folder.present = list_frames(dir / "particles", folder.scene.name, "vtu");
  if (folder.present.empty()) {
    const std::vector<int> ply = list_frames(dir / "particles", folder.scene.name, "ply");
    if (!ply.empty()) folder.present = ply, folder.format = "ply";
  }
  if (folder.present.empty())
    throw InputError((dir / "particles" / (folder.scene.name + ".*.vtu")).string() + ": no particle frames");
  return folder;
}

std::vector<int> frames_to_process(const FrameFolder& folder, const std::string& range_text) {
  if (range_text.empty()) return folder.present;
  const FrameSpan range = parse_frame_range(range_text);
  std::vector<int> frames;
  for (int f = range.first; f <= range.last; ++f) frames.push_back(f);
  const bool any = std::any_of(frames.begin(), frames.end(), [&](int f) {
    return std::binary_search(folder.present.begin(), folder.present.end(), f);
  });
  if (!any)
    throw InputError("--frames " + range_text + ": no particle frames in that range (" +
                     std::to_string(folder.present.front()) + ".." + std::to_string(folder.present.back()) +
                     " are in " + (folder.dir / "particles").string() + ")");
  return frames;
}

int process_frames(const std::string& tool, const FrameFolder& folder, const std::vector<int>& frames, bool quiet,
                   const std::function<fs::path(const ParticleFrame&)>& process) {
  std::size_t failed = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const int f = frames[k];
    const fs::path file = folder.dir / "particles" / frame_file_name(folder.scene.name, f, folder.format);
    const auto start = std::chrono::steady_clock::now();
    try {
      if (!std::binary_search(folder.present.begin(), folder.present.end(), f))
        throw IoError(file.string() + ": not found");
      ParticleFrame frame = folder.format == "ply" ? read_ply(file) : read_vtu(file);
      frame.frame = f;  // the file's number is the frame, whatever else the file says
      const fs::path written = process(frame);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!quiet)
        std::fprintf(stderr, "%s: frame %d (%zu/%zu): %zu particles, %.2f s -> %s\n", tool.c_str(), f, k + 1,
                     frames.size(), frame.size(), seconds, written.string().c_str());
    } catch (const std::exception& e) {
      ++failed;
      std::fprintf(stderr, "pbf %s: frame %d failed: %s\n", tool.c_str(), f, e.what());
    }
  }
  if (failed == 0) return 0;
  std::fprintf(stderr, "pbf %s: %zu of %zu frames failed\n", tool.c_str(), failed, frames.size());
  return 1;
}

}  // namespace pbf::app
