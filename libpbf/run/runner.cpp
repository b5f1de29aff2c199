// run_scene(): the frame loop of `pbf run`, whose steps live in the files run_internal.hpp lists.
#include "pbf/run.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "pbf/key_location.hpp"
#include "pbf/memory.hpp"
#include "run_internal.hpp"

namespace pbf {

namespace run_detail {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The solver, or the refusal of a scene that does not fit the device at the position of the key
// to change (the memory estimate names the key; the file says where it is).
std::unique_ptr<Solver> make_solver(const Scene& scene, ClContext& cl) {
  try {
    return std::make_unique<Solver>(scene, cl);
  } catch (const SceneError& e) {
    throw with_location(scene, e);
  }
}

// Frames before the range are simulated, not written, from the checkpoint resumed from (-1: from
// frame 0). A stop request is honoured between them: a checkpoint of the frame reached (unless it
// is the one resumed from), then Interrupted.
void simulate_up_to(int first, int resumed_from, Solver& solver, ClContext& cl, const std::atomic<bool>* stop,
                    CheckpointWriter& checkpoints) {
  for (int current = std::max(0, resumed_from); current < first; ++current) {
    if (stop && stop->load()) {
      if (current != resumed_from) checkpoints.write(current, solver.save_state());
      throw Interrupted("interrupted while simulating up to frame " + std::to_string(first) +
                            " (no frame written), checkpoint at frame " + std::to_string(current),
                        first);
    }
    solver.advance_frame();
    try {
      cl.queue().finish();  // so that a stop request waits for one frame, not for the whole catch-up
    } catch (const cl::Error& e) {
      throw_device_error(e, "simulating up to the first frame");
    }
  }
}

// Every output.checkpoint_every frames and at the range's last frame (and when the run stops).
bool checkpoint_due(const Scene& scene, int frame, int last) {
  const int every = scene.output.checkpoint_every;
  return frame == last || (every > 0 && frame > 0 && frame % every == 0);
}

// Progress after the frame of `row` was written; `steps`: the solver's steps since stepping began.
FrameReport frame_report(const FrameStats& row, FrameSpan span, Clock::time_point started, Clock::time_point stepping,
                         std::uint64_t steps) {
  FrameReport report;
  report.frame = row.frame;
  report.first_frame = span.first;
  report.last_frame = span.last;
  report.sim_time = row.time;
  report.seconds = row.seconds;
  report.elapsed = seconds_since(started);
  const double stepping_seconds = seconds_since(stepping);
  report.steps_per_second = stepping_seconds > 0 ? static_cast<double>(steps) / stepping_seconds : 0;
  report.stats = row;
  return report;
}

}  // namespace
}  // namespace run_detail

RunSummary run_scene(const Scene& input_scene, const RunOptions& options) {
  using namespace run_detail;
  const auto started = Clock::now();
  const Scene scene = resolve_solver_defaults(input_scene);
  check_outputs_available(scene);
  const FrameSpan requested = checked_frame_span(scene, options.frames);

  ClContext cl(options.device, options.profile);
  const std::unique_ptr<Solver> solver_owner = make_solver(scene, cl);  // refuses before anything is written
  Solver& solver = *solver_owner;
  check_enabled_outputs_fit_memory(scene, static_cast<double>(solver.capacity()));  // surfaces, previews, at the most particles
  const Note note = options.on_note;
  const Note warn = options.on_warning ? options.on_warning : options.on_note;
  note_mass_scaling(scene, solver, note, warn);

  RunSummary summary;
  summary.particles = solver.num_particles();
  summary.device = cl.info().name;
  summary.output_dir = options.output_dir.empty() ? fs::path("out") / scene.name : options.output_dir;
  const OutputPaths paths{summary.output_dir, summary.output_dir / "checkpoints"};
  const std::uint64_t hash = scene_hash(scene);
  const DeviceRecord here = device_record(cl);

  // The folder is this run's for as long as it runs; what is in it is checked before anything is
  // written to it.
  refuse_to_overwrite_the_input(scene, paths);
  create_output_folder(paths.dir);
  const FolderLock lock(paths.dir);
  const bool fresh = !options.resume && !options.frames;
  Manifest manifest = take_over_folder(scene, paths, lock, requested, fresh, hash, note, warn);
  // A fresh full run owns stats.csv; ranges and resumes add their rows to what is there.
  StatsTable stats = fresh ? StatsTable{} : StatsTable::load(paths.dir / "stats.csv");

  FrameSpan span = requested;
  if (options.resume) {
    const ResumePlan plan = plan_resume(scene, paths, manifest, stats, requested, options.frames.has_value(), hash,
                                        solver.capacity(), note, warn);
    span = plan.span;
    summary.already_done = plan.already_done;
    if (plan.checkpoint)
      summary.resumed_from =
          resume_from(scene, paths, *plan.checkpoint, here, options.allow_device_change, solver, note, warn);
  }
  summary.first_frame = span.first;
  summary.last_frame = span.last;
  if (summary.already_done) return summary;

  CheckpointWriter checkpoints(scene, paths, manifest, hash, here, warn);
  write_folder_files(scene, paths, manifest, hash);
  SequenceFiles sequence(scene, paths, std::move(stats), manifest);
  sequence.rewrite();

  const auto stepping = Clock::now();
  const std::uint64_t steps_at_start = solver.steps_taken();
  simulate_up_to(span.first, summary.resumed_from, solver, cl, options.stop, checkpoints);
  ParticleFrame frame = solver.read_frame(span.first);
  FrameSolveStats solve = span.first > 0 ? solver.last_frame_stats() : FrameSolveStats{};  // how `frame` was reached
  std::uint32_t neighbors_noted = solver.neighbor_capacity(), rebalances_noted = 0;
  note_partition(solver, -1, rebalances_noted, note);
  bool cap_noted = false;
  auto frame_started = Clock::now();
  try {
    for (int f = span.first; f <= span.last; ++f) {
      check_frame_is_sane(frame, scene, solve.substeps);
      const bool stopping = options.stop && options.stop->load();
      // The state of frame f must be saved before the next frame's steps are enqueued.
      std::optional<SolverState> state;
      if (stopping || checkpoint_due(scene, f, span.last)) state = solver.save_state();
      // Enqueue the next frame's steps first, so the device works while the host writes this one.
      const bool more = f < span.last && !stopping;
      if (more) solver.advance_frame();

      write_frame(scene, frame, paths, manifest, hash);
      FrameStats row = frame_stats_row(scene, solver, frame, solve);
      note_substep_cap(scene, row, cap_noted, note);
      if (row.substeps_wanted > row.substeps) ++summary.frames_capped;
      if (state) checkpoints.write(f, std::move(*state));
      if (more) {
        frame = solver.read_frame(f + 1);
        solve = solver.last_frame_stats();
      }
      note_neighbor_growth(solver, f + 1, neighbors_noted, note);
      note_partition(solver, f + 1, rebalances_noted, note);
      row.seconds = seconds_since(frame_started);
      sequence.add(row, !more);
      ++summary.frames_written;
      if (options.on_frame)
        options.on_frame(frame_report(row, span, started, stepping, solver.steps_taken() - steps_at_start));
      frame_started = Clock::now();

      if (stopping && f < span.last)
        throw Interrupted("interrupted: frames " + std::to_string(span.first) + ".." + std::to_string(f) +
                              " written, checkpoint at frame " + std::to_string(f),
                          f);
    }
  } catch (const DivergenceError&) {
    sequence.rewrite();  // the PVD and stats.csv list every frame written before it diverged
    throw;
  }
  manifest.record_done(hash, span.first, span.last);
  summary.steps = solver.steps_taken() - steps_at_start;
  summary.particles = solver.num_particles();  // at the last frame: emitters and sinks change it
  summary.seconds = seconds_since(started);
  summary.partition = solver.partition();
  return summary;
}

void serve_scene(const Scene& input_scene, const RunOptions& options) {
  using namespace run_detail;
  const Scene scene = resolve_solver_defaults(input_scene);
  ClContext cl(options.device, options.profile);
  make_solver(scene, cl)->serve();
}

}  // namespace pbf
