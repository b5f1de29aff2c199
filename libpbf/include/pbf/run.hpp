#pragma once
/// @file run.hpp
/// @brief The frame loop of `pbf run`: simulate, read back at output frames, write every output,
/// checkpoint, and resume from checkpoints.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "pbf/io.hpp"
#include "pbf/scene.hpp"
#include "pbf/solver.hpp"

namespace pbf {

struct FrameReport {
  int frame = 0;
  int first_frame = 0;          ///< first frame this run writes
  int last_frame = 0;           ///< last frame this run writes
  double sim_time = 0;
  double seconds = 0;           ///< wall-clock seconds of this frame (stepping + writing)
  double steps_per_second = 0;  ///< solver steps per wall-clock second since the run started stepping
  double elapsed = 0;           ///< since the run started
  FrameStats stats;
};

/// Frames first..last, inclusive.
struct FrameSpan {
  int first = 0;
  int last = 0;
};

struct RunOptions {
  std::filesystem::path output_dir;  ///< default: out/<name>
  std::string device;                ///< "P:D" or empty for the default device
  std::optional<FrameSpan> frames;   ///< simulate up to last, write first..last (default: the scene's)
  bool resume = false;               ///< start from the newest valid checkpoint at or before the first frame
  bool profile = false;              ///< collect per-kernel device times
  /// Resume from a checkpoint another device, driver or kernel build wrote (warns that the run is
  /// no longer bitwise reproducible) instead of refusing it.
  bool allow_device_change = false;
  const std::atomic<bool>* stop = nullptr;  ///< when set (SIGTERM), finish the frame, checkpoint, throw Interrupted
  std::function<void(const FrameReport&)> on_frame;  ///< progress callback
  std::function<void(const std::string&)> on_note;     ///< notes (resume point, skipped work)
  std::function<void(const std::string&)> on_warning;  ///< warnings (refused checkpoints, ...); on_note when unset
};

struct RunSummary {
  std::size_t particles = 0;
  int first_frame = 0;
  int last_frame = 0;
  int frames_written = 0;
  int resumed_from = -1;  ///< checkpoint frame the run started from, -1 for frame 0
  bool already_done = false;  ///< the range was finished before: nothing was simulated
  std::uint64_t steps = 0;    ///< steps this run took
  int frames_capped = 0;      ///< frames written whose CFL substeps the substep limit capped
  double seconds = 0;
  std::string device;
  std::filesystem::path output_dir;
  PartitionStats partition;  ///< across MPI ranks: the slabs and the exchanges' cost
};

/// The run stopped on request after writing a checkpoint; exit status 1.
class Interrupted : public std::runtime_error {
 public:
  Interrupted(const std::string& what, int checkpoint_frame)
      : std::runtime_error(what), checkpoint_frame_(checkpoint_frame) {}
  /// The first frame of the range that resumes the run (`--resume --frames F:B`): the checkpoint's
  /// frame, or the range's first frame when the run stopped while catching up to it.
  int checkpoint_frame() const { return checkpoint_frame_; }

 private:
  int checkpoint_frame_;
};

/// Mean compression in percent of rest density, max speed, kinetic energy of a frame.
/// Statistics of one frame's particles; potential energy of `gravity` relative to `origin`.
FrameStats compute_stats(const ParticleFrame& frame, double rest_density, double particle_mass, const Vec3& gravity,
                         const Vec3& origin);

/// Runs the scene and writes its outputs. Holds the output folder's lock (FolderLock) for its
/// whole length. Throws InputError (bad range, scene does not fit the device, folder busy, a file
/// in the way that pbf did not write, frames of another version of the scene in the folder, a
/// checkpoint of another device), DeviceError, DivergenceError (frames already written are
/// kept), IoError, Interrupted.
RunSummary run_scene(const Scene& scene, const RunOptions& options);

/// The part of run_scene that MPI ranks other than 0 play: the same solver on their own device,
/// taking part in each step, frame read and checkpoint that rank 0's run_scene asks for, until
/// rank 0's run ends. Rank 0 alone writes files and reports progress.
void serve_scene(const Scene& scene, const RunOptions& options);

}  // namespace pbf
