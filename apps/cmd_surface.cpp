/// @file cmd_surface.cpp
/// @brief `pbf surface DIR [--frames A:B]`: VDB level sets from the particle frames already in
/// an output folder, one file per frame, so a render farm can split surfacing frame by frame.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "frame_folder.hpp"
#include "pbf/errors.hpp"
#include "pbf/io.hpp"
#include "pbf/scene.hpp"
#include "pbf/surface.hpp"

#if PBF_WITH_OPENVDB
#include <tbb/global_control.h>
#endif

namespace pbf::app {
namespace {

namespace fs = std::filesystem;

struct SurfaceOptions {
  std::string dir;
  std::string frames;  ///< "A:B" or "A"; empty: every frame in DIR/particles
  bool quiet = false;
  int threads = 0;     ///< 0: all cores
  std::optional<double> voxel_size;
  std::optional<double> iso;
  std::optional<int> smoothing;
};

constexpr const char* kFooter =
    "Reads DIR/scene.yaml (the resolved scene `pbf run` wrote there) and the particle frames\n"
    "DIR/particles/<name>.<FFFF>.vtu (.ply in a folder without VTU); writes DIR/surface/<name>.<FFFF>.vdb\n"
    "with the level set \"surface\" (plus \"density\" and \"vel\" when output.surface asks), each atomically.\n"
    "Settings come from output.surface in DIR/scene.yaml; --voxel-size, --iso, --smoothing\n"
    "override them for this run. Frames are independent: give each farm job its own --frames.\n"
    "Exit status: 0 every frame written; 1 some frames failed (the others are still written);\n"
    "2 bad arguments, folder or scene.";

/// This run's overrides of output.surface.
void apply_overrides(Scene& scene, const SurfaceOptions& o) {
  if (o.voxel_size) {
    if (!(*o.voxel_size > 0)) throw InputError("--voxel-size: expected a length > 0");
    scene.output.surface.voxel_size = *o.voxel_size;
  }
  if (o.iso) {
    if (!(*o.iso > 0 && *o.iso < 1)) throw InputError("--iso: expected a fraction of rest density in (0, 1)");
    scene.output.surface.iso = *o.iso;
  }
  if (o.smoothing) {
    if (*o.smoothing < 0) throw InputError("--smoothing: expected an iteration count >= 0");
    scene.output.surface.smoothing = *o.smoothing;
  }
}

int run_surface(const SurfaceOptions& o) {
  if (!surface_available()) {
    std::fprintf(stderr,
                 "pbf surface: unavailable, this pbf was built without OpenVDB (PBF_WITH_OPENVDB=OFF).\n"
                 "Install libopenvdb-dev and libtbb-dev (scripts/install-deps.sh) and rebuild.\n");
    return 1;
  }
  if (o.threads < 0) throw InputError("--threads: expected a count >= 0");
  if (!o.frames.empty()) parse_frame_range(o.frames);  // bad syntax: exit 2 before any work

  FrameFolder folder = open_frame_folder(o.dir);
  apply_overrides(folder.scene, o);
  const std::vector<int> frames = frames_to_process(folder, o.frames);

#if PBF_WITH_OPENVDB
  std::unique_ptr<tbb::global_control> limit;
  if (o.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, o.threads);
#endif

  return process_frames("surface", folder, frames, o.quiet, [&](const ParticleFrame& frame) {
    const fs::path vdb = folder.dir / "surface" / frame_file_name(folder.scene.name, frame.frame, "vdb");
    write_surface(folder.scene, frame, vdb);
    return vdb;
  });
}

}  // namespace

void add_surface_command(CLI::App& app, Commands& commands) {
  auto o = std::make_shared<SurfaceOptions>();
  CLI::App* sub = app.add_subcommand(
      "surface", "Build OpenVDB level sets from the particle frames already in an output folder");
  sub->footer(kFooter);
  sub->add_option("DIR", o->dir, "Output folder of `pbf run` (holds scene.yaml and particles/)")->required();
  sub->add_option("--frames", o->frames, "Only frames A..B (or just A); missing ones are reported as failed")
      ->type_name("A:B");
  sub->add_flag("-q,--quiet", o->quiet, "No progress lines on stderr (failures are still reported)");
  sub->add_option("-j,--threads", o->threads, "Worker threads for one frame (default 0: all cores)")->type_name("N");
  sub->add_option_function<double>("--voxel-size", [o](double v) { o->voxel_size = v; },
                                   "Override output.surface.voxel_size (metres)")
      ->type_name("M");
  sub->add_option_function<double>("--iso", [o](double v) { o->iso = v; },
                                   "Override output.surface.iso (fraction of rest density)")
      ->type_name("F");
  sub->add_option_function<int>("--smoothing", [o](int v) { o->smoothing = v; },
                                "Override output.surface.smoothing (filter passes)")
      ->type_name("N");
  commands.push_back({sub, [o] { return run_surface(*o); }});
}

}  // namespace pbf::app
