#pragma once
// What the parts of `pbf run` share: the folder's paths, where notes go, and the steps run_scene() calls.
//
// The parts, in the order a run meets them:
//   frame_checks.cpp     what is refused before and during the run (outputs, --frames, divergence)
//   run_notes.cpp        notes and warnings about the scene and the solve
//   folder_ownership.cpp taking over the output folder: refusals, clean start, stale temporaries
//   resume.cpp           where a --resume run starts; finding, writing and pruning checkpoints
//   sequence_files.cpp   the files a run writes: frames, scene.yaml, colliders.csv, PVD, stats.csv
//   frame_stats.cpp      the stats.csv row of a frame
//   runner.cpp           run_scene(): the frame loop
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pbf/checkpoint.hpp"
#include "pbf/cl.hpp"
#include "pbf/output_folder.hpp"
#include "pbf/run.hpp"
#include "pbf/solver.hpp"

namespace pbf::run_detail {

/// Where notes and warnings go; empty: nowhere.
using Note = std::function<void(const std::string&)>;

inline void say(const Note& to, const std::string& message) {
  if (to) to(message);
}

/// The output folder DIR and DIR/checkpoints.
struct OutputPaths {
  fs::path dir, checkpoints;
  fs::path checkpoint(const Scene& scene, int frame) const {
    return checkpoints / frame_file_name(scene.name, frame, "pbfck");
  }
};

// frame_checks.cpp

/// A scene asking for an output this build cannot make is refused before anything is written.
void check_outputs_available(const Scene& scene);
/// The frames to write: `frames`, or all of the scene's; throws InputError outside 0..output.frames.
FrameSpan checked_frame_span(const Scene& scene, const std::optional<FrameSpan>& frames);
/// Throws DivergenceError for a frame the solver cannot be trusted to have reached; `substeps`:
/// the steps per frame that reached it (their dt bounds the speed).
void check_frame_is_sane(const ParticleFrame& frame, const Scene& scene, int substeps);

// run_notes.cpp

/// Notes (or warns, when the fluid is deeper than it holds) that a fixed iteration count solves
/// with masses scaled by height.
void note_mass_scaling(const Scene& scene, Solver& solver, const Note& note, const Note& warn);
/// Notes, the first time a frame's CFL substeps were capped by the substep limit (`noted` then
/// set), what the rule asked for and the CFL number the steps ran at, with what to change.
void note_substep_cap(const Scene& scene, const FrameStats& row, bool& noted, const Note& note);
/// Notes when the solver's neighbor lists grew since `noted` (then updated) while reaching `frame`.
void note_neighbor_growth(const Solver& solver, int frame, std::uint32_t& noted, const Note& note);
/// Across MPI ranks: the slabs (frame -1: at the start), and where they moved after `frame`.
void note_partition(const Solver& solver, int frame, std::uint32_t& noted, const Note& note);

// folder_ownership.cpp

/// The scene given to `pbf run` is never overwritten by the resolved one.
void refuse_to_overwrite_the_input(const Scene& scene, const OutputPaths& paths);
/// Creates DIR (and its parents); throws IoError.
void create_output_folder(const fs::path& dir);
/// Checks what is in the folder against this run (throws InputError when a file is in the way or,
/// for ranges and resumes, when files of another version of the scene are there), then removes
/// stale temporaries, starts a `fresh` (full, not resumed) run clean, and returns the compacted
/// manifest. `lock` is the run's lock on the folder.
Manifest take_over_folder(const Scene& scene, const OutputPaths& paths, const FolderLock& lock, FrameSpan span,
                          bool fresh, std::uint64_t hash, const Note& note, const Note& warn);

// resume.cpp

/// The device, driver and kernel build this run computes with; a checkpoint records them.
DeviceRecord device_record(const ClContext& cl);

/// Where a `--resume` run starts.
struct ResumePlan {
  FrameSpan span;                        ///< the frames the run writes
  bool already_done = false;             ///< they are simulated and written: nothing to do
  std::optional<Checkpoint> checkpoint;  ///< the state to start from; none: frame 0
};
/// Plans a `--resume` of `asked` (`range`: given by --frames; otherwise the whole scene, resumed
/// from the last frame stats.csv lists). Notes when there is nothing to do and warns when no
/// checkpoint serves.
ResumePlan plan_resume(const Scene& scene, const OutputPaths& paths, const Manifest& manifest,
                       const StatsTable& stats, FrameSpan asked, bool range, std::uint64_t hash, std::size_t capacity,
                       const Note& note, const Note& warn);
/// Loads the checkpoint into the solver and returns its frame. A checkpoint another device or
/// build wrote is refused (InputError) unless `allow_device_change`, then warned about.
int resume_from(const Scene& scene, const OutputPaths& paths, const Checkpoint& c, const DeviceRecord& here,
                bool allow_device_change, Solver& solver, const Note& note, const Note& warn);

/// Writes the run's checkpoints: each listed in the manifest before it is written, then those
/// before it pruned to the newest output.checkpoint_keep.
class CheckpointWriter {
 public:
  CheckpointWriter(const Scene& scene, const OutputPaths& paths, Manifest& manifest, std::uint64_t hash,
                   DeviceRecord here, Note warn)
      : scene_(scene), paths_(paths), manifest_(manifest), hash_(hash), here_(std::move(here)), warn_(std::move(warn)) {}
  /// Writes the frame's checkpoint and prunes older ones; where a folder stands at its name (a
  /// bad checkpoint, which a resume passes over), warns and writes none, so the run goes on.
  void write(int frame, SolverState state);

 private:
  const Scene& scene_;
  const OutputPaths& paths_;
  Manifest& manifest_;
  std::uint64_t hash_;
  DeviceRecord here_;
  Note warn_;
};

// sequence_files.cpp

/// The frame sequences `pbf run` writes: folder under DIR, extension. A new output format is a
/// line here and one in sequence_enabled().
inline constexpr std::pair<const char*, const char*> kSequences[] = {
    {"particles", "vtu"}, {"particles", "ply"}, {"surface", "vdb"}, {"mesh", "ply"}, {"mesh", "vtp"},
    {"mesh", "obj"},      {"preview", "png"}, {"whitewater", "vtu"}, {"whitewater", "ply"},
    {"checkpoints", "pbfck"}};

bool sequence_enabled(const Scene& scene, const std::string& folder, const std::string& ext);
/// Writes scene.yaml (the resolved scene) and colliders.csv (when a collider moves), listing them
/// and the files SequenceFiles writes in the manifest first.
void write_folder_files(const Scene& scene, const OutputPaths& paths, Manifest& manifest, std::uint64_t hash);
/// Writes the frame's files of every enabled sequence but checkpoints, listed in the manifest first.
void write_frame(const Scene& scene, const ParticleFrame& frame, const OutputPaths& paths, Manifest& manifest,
                 std::uint64_t hash);

/// The sequence's PVD and stats.csv: appended per frame, rewritten whole (atomically) when the
/// frames since the last rewrite reach 1/16 of the total, and at the end, so the cost per frame
/// stays constant however long the run.
class SequenceFiles {
 public:
  /// The PVD lists the frames pbf wrote (a user's file named like a frame is not one of them).
  SequenceFiles(const Scene& scene, const OutputPaths& paths, StatsTable stats, const Manifest& manifest);
  void rewrite();
  /// After frame `row.frame` was written; `last`: the last frame of this run.
  void add(const FrameStats& row, bool last);

 private:
  fs::path stats_path() const { return paths_.dir / "stats.csv"; }
  const Scene& scene_;
  const OutputPaths& paths_;
  StatsTable stats_;
  std::vector<int> pvd_frames_;
  std::size_t since_rewrite_ = 0;
};

// frame_stats.cpp

/// The stats.csv row of `frame`, which the solver reached as `solve` says (seconds left to the caller).
FrameStats frame_stats_row(const Scene& scene, const Solver& solver, const ParticleFrame& frame,
                           const FrameSolveStats& solve);

}  // namespace pbf::run_detail
