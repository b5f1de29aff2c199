// Where a `pbf run --resume` starts, and the checkpoints it starts from: finding, writing, pruning.
#include <algorithm>
#include <cstdio>
#include <string>
#include <system_error>
#include <vector>

#include "pbf/hash.hpp"
#include "pbf/io.hpp"
#include "run_internal.hpp"

namespace pbf::run_detail {

namespace {

std::string hex64(std::uint64_t value) {
  char text[24];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
  return text;
}

// The checkpoint of `frame` if it reads back, holds the scene's particles and belongs to this
// scene (hash); a corrupt or foreign one is reported through `warn` and passed over.
std::optional<Checkpoint> valid_checkpoint_at(const Scene& scene, const OutputPaths& paths, int frame,
                                              std::uint64_t hash, std::size_t capacity, const Note& warn) {
  const fs::path path = paths.checkpoint(scene, frame);
  try {
    Checkpoint c = read_checkpoint(path, capacity);
    if (c.scene_hash != hash) throw CheckpointError(path.string() + ": checkpoint of a different scene");
    if (c.frame != frame) throw CheckpointError(path.string() + ": checkpoint holds frame " + std::to_string(c.frame));
    return c;
  } catch (const CheckpointError& e) {
    say(warn, std::string(e.what()) + "; not resuming from it");
    return std::nullopt;
  }
}

// The newest valid checkpoint at or before `frame`, older ones standing in for bad ones. Every
// entry named like a checkpoint counts, directories and links included, so that each bad one is
// reported.
std::optional<Checkpoint> newest_valid_checkpoint(const Scene& scene, const OutputPaths& paths, int frame,
                                                  std::uint64_t hash, std::size_t particles, const Note& warn) {
  std::vector<int> frames;
  std::error_code ec;
  for (fs::directory_iterator it(paths.checkpoints, ec), end; !ec && it != end; it.increment(ec)) {
    const int f = frame_of_file_name(it->path().filename().string(), scene.name, "pbfck");
    if (f >= 0 && f <= frame) frames.push_back(f);
  }
  std::sort(frames.begin(), frames.end());
  for (auto it = frames.rbegin(); it != frames.rend(); ++it)
    if (std::optional<Checkpoint> c = valid_checkpoint_at(scene, paths, *it, hash, particles, warn)) return c;
  return std::nullopt;
}

// Keeps the newest `keep` checkpoints at or before `frame`; later ones belong to other chunks.
// Only checkpoints pbf wrote are removed.
void prune_checkpoints(const Scene& scene, const OutputPaths& paths, int frame, Manifest& manifest) {
  std::vector<int> older;
  for (int f : list_frames(paths.checkpoints, scene.name, "pbfck"))
    if (f <= frame && manifest.wrote(manifest_path(paths.dir, paths.checkpoint(scene, f)))) older.push_back(f);
  const std::size_t keep = static_cast<std::size_t>(std::max(1, scene.output.checkpoint_keep));
  for (std::size_t i = 0; i + keep < older.size(); ++i) {
    fs::remove(paths.checkpoint(scene, older[i]));
    manifest.forget(manifest_path(paths.dir, paths.checkpoint(scene, older[i])));
  }
}

// The last frame a previous run wrote, from stats.csv (written for every frame).
int last_frame_written(const StatsTable& stats) { return stats.rows().empty() ? 0 : stats.rows().back().frame; }

/// Every frame of `span` is there in each particle format the scene writes (false when it writes none).
bool outputs_present(const Scene& scene, const OutputPaths& paths, FrameSpan span) {
  if (!scene.output.particles) return false;
  std::vector<std::string> formats;
  if (scene.output.particle_formats.vtu) formats.push_back("vtu");
  if (scene.output.particle_formats.ply) formats.push_back("ply");
  for (const std::string& ext : formats) {
    const std::vector<int> have = list_frames(paths.dir / "particles", scene.name, ext);
    for (int f = span.first; f <= span.last; ++f)
      if (!std::binary_search(have.begin(), have.end(), f)) return false;
  }
  return !formats.empty();
}

/// "device X" / "driver Y" / "build Z" for the fields that differ.
std::string device_difference(const DeviceRecord& then, const DeviceRecord& now) {
  std::string text;
  const auto add = [&](const char* what, const std::string& a, const std::string& b) {
    if (a != b) text += std::string(text.empty() ? "" : "; ") + what + " '" + a + "', this run has '" + b + "'";
  };
  add("device", then.device, now.device);
  add("platform and driver", then.driver, now.driver);
  add("kernel build", then.build, now.build);
  return text;
}

}  // namespace

DeviceRecord device_record(const ClContext& cl) {
  DeviceRecord r;
  r.device = cl.info().name;
  r.driver = cl.info().platform + " " + cl.info().platform_version + ", driver " + cl.info().driver;
  r.build = std::string(kernel_build_options()) + ", kernel sources " +
            hex64(fnv1a64(assemble_program_source(embedded_kernels())));
  return r;
}

ResumePlan plan_resume(const Scene& scene, const OutputPaths& paths, const Manifest& manifest,
                       const StatsTable& stats, FrameSpan asked, bool range, std::uint64_t hash, std::size_t capacity,
                       const Note& note, const Note& warn) {
  ResumePlan plan;
  plan.span = asked;
  const int target = range ? asked.first : last_frame_written(stats);
  // Finished before: a run of this scene recorded the range as done and its outputs are there
  // (checkpoints of finished chunks may have been pruned since).
  const bool recorded_done = manifest.done(hash, asked.first, asked.last) && outputs_present(scene, paths, asked);
  if (!recorded_done) plan.checkpoint = newest_valid_checkpoint(scene, paths, target, hash, capacity, warn);
  const std::optional<Checkpoint>& c = plan.checkpoint;
  if (c && !range) plan.span.first = c->frame;
  plan.already_done =
      recorded_done ||
      (c && outputs_present(scene, paths, plan.span) &&
       (c->frame == plan.span.last || valid_checkpoint_at(scene, paths, plan.span.last, hash, capacity, nullptr)));
  if (plan.already_done) {
    plan.checkpoint.reset();
    say(note, "frames " + std::to_string(plan.span.first) + ".." + std::to_string(plan.span.last) +
                  " are already simulated and written: nothing to do");
  } else if (!c && target > 0) {
    say(warn, "no valid checkpoint at or before frame " + std::to_string(target) + ": starting from frame 0");
  }
  return plan;
}

int resume_from(const Scene& scene, const OutputPaths& paths, const Checkpoint& c, const DeviceRecord& here,
                bool allow_device_change, Solver& solver, const Note& note, const Note& warn) {
  if (c.made_by != here) {
    const std::string what = paths.checkpoint(scene, c.frame).string() + ": written by another device or build (" +
                             device_difference(c.made_by, here) + ")";
    if (!allow_device_change)
      throw InputError(what + "; resuming would not be bitwise identical to an uninterrupted run: run on a node "
                              "like the one that wrote it, or pass --allow-device-change");
    say(warn, what + "; resuming anyway (--allow-device-change): frames from " + std::to_string(c.frame) +
                  " on are no longer bitwise reproducible");
  }
  solver.load_state(c.state, c.frame);
  say(note, "resuming from the checkpoint at frame " + std::to_string(c.frame));
  return c.frame;
}

void CheckpointWriter::write(int frame, SolverState state) {
  const fs::path path = paths_.checkpoint(scene_, frame);
  std::error_code ec;
  if (fs::is_directory(fs::symlink_status(path, ec))) {
    say(warn_, path.string() + ": is a folder, not a checkpoint: no checkpoint written at frame " +
                   std::to_string(frame) + " (move the folder away to have it written)");
    return;
  }
  manifest_.record_run_files({manifest_path(paths_.dir, path)}, hash_);
  write_checkpoint(path, Checkpoint{frame, hash_, here_, std::move(state)});
  prune_checkpoints(scene_, paths_, frame, manifest_);
}

}  // namespace pbf::run_detail
