/// @file cmd_preview.cpp
/// @brief `pbf preview DIR [--frames A:B]`: preview PNGs from the particle frames in an output
/// folder, one frame after another, so a farm can split a sequence across machines by range.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "frame_folder.hpp"
#include "pbf/io.hpp"
#include "pbf/memory.hpp"
#include "pbf/preview.hpp"
#include "pbf/scene.hpp"

namespace pbf::app {

namespace {

namespace fs = std::filesystem;

struct PreviewArgs {
  std::string dir;
  std::string frames;  ///< "A:B", empty for every frame
  bool quiet = false;
};

int run_preview(const PreviewArgs& args) {
  const FrameFolder folder = open_frame_folder(args.dir);
  const std::vector<int> frames = frames_to_process(folder, args.frames);
  if (!preview_available()) {  // after the input checks, so bad input still exits 2
    std::cerr << "pbf preview: " << preview_unavailable_reason() << "\n";
    return 1;
  }
  const auto png = [&](int f) { return folder.dir / "preview" / frame_file_name(folder.scene.name, f, "png"); };
  return process_frames(
      "preview", folder, frames, args.quiet, true, [&](int f) { return std::vector<fs::path>{png(f)}; },
      [&](const ParticleFrame& frame) {
        check_outputs_fit_memory(folder.scene, static_cast<double>(frame.size()), host_memory_bytes(), false, true);
        write_preview(folder.scene, frame, png(frame.frame));  // as `pbf run` does inline; keeps its renderer between frames
      });
}

}  // namespace

void add_preview_command(CLI::App& app, Commands& commands) {
  auto args = std::make_shared<PreviewArgs>();
  CLI::App* sub = app.add_subcommand("preview", "Render preview PNGs from the particle frames in an output folder");
  sub->footer(
      "Reads DIR/scene.yaml and DIR/particles/<name>.<FFFF>.vtu (.ply in a folder without VTU), and\n"
      "DIR/whitewater/<name>.<FFFF>.ply where the scene has whitewater on, writes DIR/preview/<name>.<FFFF>.png\n"
      "(the same images `pbf run` renders inline when output.preview.enabled). Rendering is off-screen\n"
      "(OSMesa), so no display or GPU is needed; split a sequence across farm jobs with --frames.\n"
      "Exit status: 0 all frames written, 1 some frames failed (each is reported), 2 bad input.");
  sub->add_option("DIR", args->dir, "Output folder written by `pbf run`")->required();
  sub->add_option("--frames", args->frames, "Only frames A to B (inclusive), e.g. 0:29; default all")
      ->type_name("A:B");
  sub->add_flag("-q,--quiet", args->quiet, "No progress lines on stderr (errors are still printed)");
  commands.push_back({sub, [args] { return run_preview(*args); }});
}

}  // namespace pbf::app
