/// @file cmd_surface.cpp
/// @brief `pbf surface DIR [--frames A:B] [--mesh]` and `pbf mesh DIR [--frames A:B]`: VDB level
/// sets and/or triangle meshes from the particle frames already in an output folder, one file per
/// frame and format, so a render farm can split surfacing frame by frame.
#include <algorithm>
#include <chrono>
#include <cmath>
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
#include "pbf/memory.hpp"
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
  std::string method;  ///< empty: output.surface.method
  bool vdb = true;     ///< write DIR/surface/<name>.<FFFF>.vdb
  bool mesh = false;   ///< write DIR/mesh/<name>.<FFFF>.<ext> (output.mesh.formats)
};

constexpr const char* kFooter =
    "Reads DIR/scene.yaml (the resolved scene `pbf run` wrote there) and the particle frames\n"
    "DIR/particles/<name>.<FFFF>.vtu (.ply in a folder without VTU); writes DIR/surface/<name>.<FFFF>.vdb with the level set\n"
    "\"surface\" (plus \"density\" and \"vel\" when output.surface asks), each atomically.\n"
    "With --mesh, also DIR/mesh/<name>.<FFFF>.{ply,vtp,obj} (output.mesh.formats, default ply\n"
    "and vtp) and DIR/mesh/<name>.pvd; `pbf mesh DIR` writes only the meshes.\n"
    "Settings come from output.surface in DIR/scene.yaml; --method, --voxel-size, --iso,\n"
    "--smoothing override them for this run. Frames are independent: give each farm job its\n"
    "own --frames.\n"
    "Exit status: 0 every frame written; 1 some frames failed (the others are still written);\n"
    "2 bad arguments, folder or scene.";

/// This run's overrides of output.surface.
/// This run's overrides of output.surface, in the scene format's ranges; a later refusal about
/// an overridden key (the memory estimate) names the option instead of scene.yaml's line.
void apply_overrides(Scene& scene, const SurfaceOptions& o) {
  if (!o.method.empty()) {
    static const char* const kNames[] = {"density", "spray", "anisotropic"};
    int found = -1;
    for (int m = 0; m < 3; ++m)
      if (o.method == kNames[m]) found = m;
    if (found < 0) throw InputError("--method: expected density, spray or anisotropic, got " + o.method);
    const auto method = static_cast<SurfaceOutput::Method>(found);
    // The scene's iso was resolved for its own method: a new method brings its own default.
    if (method != scene.output.surface.method) scene.output.surface.iso = surface_default_iso(method);
    scene.output.surface.method = method;
  }
  if (o.voxel_size) {
    if (!(std::isfinite(*o.voxel_size) && *o.voxel_size > 0)) throw InputError("--voxel-size: expected a length > 0");
    scene.output.surface.voxel_size = *o.voxel_size;
    scene.locations["output.surface.voxel_size"] = FileLoc{"--voxel-size"};
  }
  if (o.iso) {
    if (!(*o.iso > 0 && *o.iso < 1)) throw InputError("--iso: expected a fraction of rest density in (0, 1)");
    scene.output.surface.iso = *o.iso;
  }
  if (o.smoothing) {
    if (*o.smoothing < 0 || *o.smoothing > 100) throw InputError("--smoothing: expected an iteration count in [0, 100]");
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

  return process_frames(
      o.vdb ? "surface" : "mesh", folder, frames, o.quiet, false,
      [&](int f) { return surface_output_paths(folder.scene, f, folder.dir, o.vdb, o.mesh); },
      [&](const ParticleFrame& frame) {
        // Before the splat allocates: a voxel size too fine for this machine stops the command (exit 2).
        check_outputs_fit_memory(folder.scene, static_cast<double>(frame.size()), host_memory_bytes(), true, false);
        write_surface_outputs(folder.scene, frame, folder.dir, o.vdb, o.mesh);
      });
}

}  // namespace

namespace {

void add_options(CLI::App* sub, const std::shared_ptr<SurfaceOptions>& o) {
  sub->add_option("DIR", o->dir, "Output folder of `pbf run` (holds scene.yaml and particles/)")->required();
  sub->add_option("--frames", o->frames, "Only frames A..B (or just A); missing ones are reported as failed")
      ->type_name("A:B");
  sub->add_flag("-q,--quiet", o->quiet, "No progress lines on stderr (failures are still reported)");
  sub->add_option("-j,--threads", o->threads, "Worker threads for one frame (default 0: all cores)")->type_name("N");
  sub->add_option("--method", o->method, "Override output.surface.method")
      ->check(CLI::IsMember({"density", "spray", "anisotropic"}));
  sub->add_option_function<double>("--voxel-size", [o](double v) { o->voxel_size = v; },
                                   "Override output.surface.voxel_size (metres)")
      ->type_name("M");
  sub->add_option_function<double>("--iso", [o](double v) { o->iso = v; },
                                   "Override output.surface.iso (fraction of the bulk's field value)")
      ->type_name("F");
  sub->add_option_function<int>("--smoothing", [o](int v) { o->smoothing = v; },
                                "Override output.surface.smoothing (filter passes)")
      ->type_name("N");
}

}  // namespace

void add_surface_command(CLI::App& app, Commands& commands) {
  auto o = std::make_shared<SurfaceOptions>();
  CLI::App* sub = app.add_subcommand(
      "surface", "Build OpenVDB level sets (and meshes) from the particle frames already in an output folder");
  sub->footer(kFooter);
  add_options(sub, o);
  sub->add_flag("--mesh", o->mesh, "Also write triangle meshes to DIR/mesh/ (formats from output.mesh)");
  commands.push_back({sub, [o] { return run_surface(*o); }});

  auto m = std::make_shared<SurfaceOptions>();
  m->vdb = false;
  m->mesh = true;
  CLI::App* mesh = app.add_subcommand("mesh", "Build triangle meshes (PLY, VTP + PVD, OBJ) of the surface per frame");
  mesh->footer(kFooter);
  add_options(mesh, m);
  commands.push_back({mesh, [m] { return run_surface(*m); }});
}

}  // namespace pbf::app
