#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstring>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "pbf/ranks.hpp"
#include "pbf/run.hpp"
#include "pbf/scene.hpp"
#include "progress.hpp"

namespace pbf::app {

namespace {

struct RunArgs {
  std::string scene;
  std::string output;
  std::string device;
  std::string frames;
  std::string log_format = "text";
  bool resume = false;
  bool quiet = false;
  bool allow_device_change = false;
};

std::atomic<bool> stop_requested{false};

/// The argument as a POSIX shell reads it back: bare when it holds only safe characters, else in
/// single quotes (a ' inside becomes '\''), so the printed resume command can be pasted as is.
std::string shell_quoted(const std::string& arg) {
  const bool safe = !arg.empty() && std::all_of(arg.begin(), arg.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || (c != 0 && std::strchr("_./:=@%+,-", c) != nullptr);
  });
  if (safe) return arg;
  std::string out = "'";
  for (char c : arg) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// SIGTERM / SIGINT / SIGHUP: finish the frame in flight, checkpoint, exit 1. A second signal kills
// at once.
extern "C" void request_stop(int signal) {
  stop_requested.store(true);
  std::signal(signal, SIG_DFL);
}

// --device's entry for this process: across MPI ranks, a list "0:0,0:1" gives the ranks on a
// node one entry each, by local rank (round robin).
std::string device_of_this_rank(const std::string& devices) {
  std::vector<std::string> entries;
  std::size_t from = 0;
  for (;;) {
    const std::size_t comma = devices.find(',', from);
    entries.push_back(devices.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  return entries[static_cast<std::size_t>(Ranks::world().local_rank()) % entries.size()];
}

int run(const RunArgs& args) {
  const Scene scene = load_scene(args.scene);
  Ranks& ranks = Ranks::world();
  check_ranks_fit(resolve_solver_defaults(scene), ranks.size());
  const bool root = ranks.root();
  Progress progress(args.quiet || !root, args.log_format == "json");
  RunOptions options;
  options.output_dir = args.output;
  options.device = device_of_this_rank(args.device);
  options.resume = args.resume;
  options.allow_device_change = args.allow_device_change;
  if (!args.frames.empty()) {
    options.frames = parse_frame_range(args.frames);
  }
  options.stop = &stop_requested;
  options.on_frame = [&](const FrameReport& r) { progress.frame(r); };
  options.on_note = [&](const std::string& m) { progress.note(m); };
  options.on_warning = [&](const std::string& m) { progress.warning(m); };
  if (root)
    for (const std::string& w : scene.warnings) progress.warning(w);
  std::signal(SIGTERM, request_stop);
  std::signal(SIGINT, request_stop);
  std::signal(SIGHUP, request_stop);
  ranks.share_stop_flag(&stop_requested);
  if (!root) {
    serve_scene(scene, options);
    return 0;
  }

  RunSummary summary;
  try {
    summary = run_scene(scene, options);
  } catch (const Interrupted& e) {
    progress.finish();
    const std::string output = args.output.empty() ? "" : " -o " + shell_quoted(args.output);
    // Across ranks: any number of ranks resumes it (the checkpoint is the particles).
    const std::string launcher = ranks.parallel() ? "mpirun -np " + std::to_string(ranks.size()) + " " : "";
    std::fprintf(stderr, "pbf: %s\npbf: resume with: %spbf run %s%s --resume --frames %d:%d\n", e.what(),
                 launcher.c_str(), shell_quoted(args.scene).c_str(), output.c_str(), e.checkpoint_frame(),
                 options.frames ? options.frames->last : scene.output.frames);
    return 1;
  } catch (...) {
    progress.finish();
    throw;
  }
  progress.finish();
  if (!args.quiet && !summary.already_done) {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const double steps_per_second = summary.seconds > 0 ? summary.steps / summary.seconds : 0.0;
    const PartitionStats& ranks_used = summary.partition;
    const double exchange_share = summary.seconds > 0 ? ranks_used.exchange_seconds / summary.seconds : 0.0;
    const double mib_per_step =
        summary.steps > 0 ? static_cast<double>(ranks_used.bytes_sent) / summary.steps / (1 << 20) : 0.0;
    if (args.log_format == "json")
      std::fprintf(stderr,
                   "{\"summary\": {\"first_frame\": %d, \"last_frame\": %d, \"frames_written\": %d, "
                   "\"particles\": %zu, \"seconds\": %.3f, \"steps\": %llu, \"steps_per_second\": %.3f, "
                   "\"frames_capped\": %d, \"peak_memory_mib\": %.0f, \"ranks\": %d, \"rebalances\": %u, "
                   "\"exchange_seconds\": %.3f, \"mib_sent_per_step\": %.4f}}\n",
                   summary.first_frame, summary.last_frame, summary.frames_written, summary.particles, summary.seconds,
                   static_cast<unsigned long long>(summary.steps), steps_per_second, summary.frames_capped,
                   usage.ru_maxrss / 1024.0, ranks_used.ranks, ranks_used.rebalances, ranks_used.exchange_seconds,
                   mib_per_step);
    else {
      const std::string capped = summary.frames_capped > 0 ? ", " + std::to_string(summary.frames_capped) +
                                                                  " frames capped at the substep limit"
                                                            : "";
      std::fprintf(stderr,
                   "pbf: frames %d..%d (%d written) of %zu particles in %.2f s (%.1f steps/s on %s, peak memory %.0f MiB%s) "
                   "-> %s\n",
                   summary.first_frame, summary.last_frame, summary.frames_written, summary.particles, summary.seconds,
                   steps_per_second, summary.device.c_str(), usage.ru_maxrss / 1024.0, capped.c_str(),
                   summary.output_dir.string().c_str());
      if (ranks_used.ranks > 1)
        std::fprintf(stderr,
                     "pbf: %d MPI ranks: rank 0 spent %.0f%% of the run exchanging particles (%.2f MiB sent a step), "
                     "the slabs moved %u times, the busiest rank held %.2fx the mean at the end\n",
                     ranks_used.ranks, 100 * exchange_share, mib_per_step, ranks_used.rebalances, ranks_used.imbalance);
    }
  }
  return 0;
}

}  // namespace

void add_run_command(CLI::App& app, Commands& commands) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* sub = app.add_subcommand("run", "Simulate a scene and write every output it enables");
  sub->footer(
      "Writes DIR/scene.yaml (resolved), DIR/particles/<name>.<FFFF>.vtu + <name>.pvd (ParaView) and/or .ply\n"
      "(Blender, Houdini) as output.particles.format says,\n"
      "DIR/stats.csv, DIR/checkpoints/, and surface/ and preview/ frames when the scene enables them.\n"
      "Farm use: --frames A:B simulates up to B and writes A..B; with --resume it starts from the newest valid\n"
      "checkpoint at or before A. SIGTERM/SIGINT/SIGHUP finish the frame in flight, write a checkpoint and\n"
      "exit 1. A run locks DIR; it never overwrites or deletes a file pbf did not write there (DIR/.pbf/ lists them).\n"
      "Across machines: mpirun -np N pbf run ... (srun --mpi=pmix in Slurm) runs one simulation on N MPI ranks and\n"
      "writes the same files as one process; --device 0:0,0:1 gives a node's ranks one device each (docs/farm.md).\n"
      "Exit status: 0 done, 2 invalid scene or arguments, DIR busy (another run holds its lock), a file in the way,\n"
      "frames of another version of the scene in DIR with --frames/--resume, or a checkpoint of another device\n"
      "(nothing written); 1 device error, divergence, I/O error or interrupted.\n"
      "Examples: pbf run scenes/dam_break.yaml\n"
      "          pbf run scenes/dam_break.yaml -o /farm/db --frames 0:30 && pbf run ... --frames 30:60 --resume");
  sub->add_option("scene", args->scene, "Scene file (YAML; every key: docs/scene-format.md)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("-o,--output", args->output, "Output folder (default: out/<scene name>)");
  sub->add_option("--frames", args->frames, "Frame range A:B to write (default: 0:output.frames)");
  sub->add_flag("--resume", args->resume, "Start from the newest valid checkpoint at or before the range's start");
  sub->add_option("--device", args->device,
                  "OpenCL device id as `pbf devices` lists it, e.g. 0:0; across MPI ranks a list, one per rank "
                  "on a node");
  sub->add_option("--log-format", args->log_format, "Progress format on stderr: text, or json (one object per frame)")
      ->check(CLI::IsMember({"text", "json"}));
  sub->add_flag("--allow-device-change", args->allow_device_change,
                "Resume from a checkpoint another device, driver or kernel build wrote (the result is no longer "
                "bitwise reproducible); refused otherwise");
  sub->add_flag("-q,--quiet", args->quiet, "No progress output (warnings are still printed)");
  commands.push_back({sub, [args] { return run(*args); }});
}

}  // namespace pbf::app
