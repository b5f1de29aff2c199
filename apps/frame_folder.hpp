#pragma once
// Post-processing of an output folder frame by frame (`pbf surface`, `pbf preview`): the folder's
// scene and frames, the frames a --frames range asks for, and one loop that reports each frame
// and carries on past a bad one, so one broken frame never costs a farm job the rest.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "pbf/frame.hpp"
#include "pbf/scene.hpp"

namespace pbf::app {

struct FrameFolder {
  std::filesystem::path dir;
  Scene scene;               ///< DIR/scene.yaml, the resolved scene `pbf run` wrote
  std::vector<int> present;  ///< frames with a DIR/particles/<name>.<FFFF>.vtu regular file
  std::vector<int> named;    ///< frames with anything of that name: files, folders, dangling links
  std::string format = "vtu";  ///< vtu, or ply for a folder with PLY particles only
};

/// Throws InputError for a missing folder, a missing scene.yaml, or a folder without frames.
FrameFolder open_frame_folder(const std::filesystem::path& dir);

/// The frames of `range_text` ("A:B"), or when it is empty every frame from the sequence's first
/// to its last; missing ones are included so that each is reported. Throws InputError for bad
/// syntax or a range with no frame.
std::vector<int> frames_to_process(const FrameFolder& folder, const std::string& range_text);

/// Reads each frame's particles (VTU, or PLY in a folder without VTU), and with `whitewater` its
/// whitewater/<name>.<FFFF>.ply where the scene has whitewater on, lists the files
/// `outputs(frame)` names in DIR/.pbf/files/ (so that a later `pbf run` can tell they are pbf's:
/// a file under a final name is always listed, even when the job is killed while writing) and
/// calls `process` to write them. A frame that cannot be read (missing, a folder or a dangling
/// link in its place, unreadable) is reported and nothing is listed for it. One line per frame on
/// stderr unless quiet. Returns 0, or 1 if any failed.
/// A SceneError from `process` (a setting refused before any work) propagates: exit 2.
int process_frames(const std::string& tool, const FrameFolder& folder, const std::vector<int>& frames, bool quiet,
                   bool whitewater, const std::function<std::vector<std::filesystem::path>(int frame)>& outputs,
                   const std::function<void(const ParticleFrame&)>& process);

}  // namespace pbf::app
