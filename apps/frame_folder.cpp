#include "frame_folder.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <set>

#include "commands.hpp"
#include "pbf/checkpoint.hpp"
#include "pbf/errors.hpp"
#include "pbf/io.hpp"
#include "pbf/output_folder.hpp"
#include "pbf/solver.hpp"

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
  std::error_code ec;
  for (fs::directory_iterator it(dir / "particles", ec), end; !ec && it != end; it.increment(ec)) {
    const int f = frame_of_file_name(it->path().filename().string(), folder.scene.name, folder.format);
    if (f >= 0) folder.named.push_back(f);
  }
  std::sort(folder.named.begin(), folder.named.end());
  if (folder.present.empty())
    throw InputError((dir / "particles" / (folder.scene.name + ".*.vtu")).string() + ": no particle frames");
  return folder;
}

std::vector<int> frames_to_process(const FrameFolder& folder, const std::string& range_text) {
  if (range_text.empty()) {
    std::vector<int> frames;  // first to last, so that a frame missing in between is reported
    for (int f = folder.named.front(); f <= folder.named.back(); ++f) frames.push_back(f);
    return frames;
  }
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
                   bool whitewater, const std::function<std::vector<fs::path>(int frame)>& outputs,
                   const std::function<void(const ParticleFrame&)>& process) {
  std::size_t failed = 0;
  std::set<std::string> listed;  // a series every frame rewrites (mesh/<name>.pvd) is listed once
  const std::uint64_t hash = scene_hash(resolve_solver_defaults(folder.scene));
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const int f = frames[k];
    const fs::path file = folder.dir / "particles" / frame_file_name(folder.scene.name, f, folder.format);
    const auto start = std::chrono::steady_clock::now();
    try {
      if (!std::binary_search(folder.present.begin(), folder.present.end(), f)) {
        std::error_code ec;
        const fs::file_status link = fs::symlink_status(file, ec);
        if (fs::is_symlink(link) && !fs::exists(file, ec)) throw IoError(file.string() + ": is a dangling symbolic link");
        if (fs::is_directory(file, ec)) throw IoError(file.string() + ": is a folder, not a particle file");
        if (fs::exists(link)) throw IoError(file.string() + ": is not a regular file");
        throw IoError(file.string() + ": not found (missing from the sequence)");
      }
      ParticleFrame frame = folder.format == "ply" ? read_ply(file) : read_vtu(file);
      frame.frame = f;  // the file's number is the frame, whatever else the file says
      // The whitewater beside it, where the run wrote it: previews draw it as `pbf run` does inline.
      if (whitewater && folder.scene.whitewater.enabled)
        frame.whitewater = read_whitewater_ply(folder.dir / "whitewater" / frame_file_name(folder.scene.name, f, "ply"));
      const std::vector<fs::path> written = outputs(f);
      for (const fs::path& path : written) {
        const std::string listed_as = manifest_path(folder.dir, path);
        if (listed.insert(listed_as).second) Manifest::record_tool_file(folder.dir, tool, listed_as, hash);
      }
      process(frame);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (!quiet)
        std::fprintf(stderr, "%s: frame %d (%zu/%zu): %zu particles, %.2f s -> %s\n", tool.c_str(), f, k + 1,
                     frames.size(), frame.size(), seconds, written.empty() ? "" : written.front().string().c_str());
    } catch (const SceneError&) {
      throw;  // a scene setting refused (too fine for this machine's memory) fails every frame alike: exit 2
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
