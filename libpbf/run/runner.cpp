#include "pbf/run.hpp"

#include <chrono>
#include <cmath>

#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pbf/checkpoint.hpp"
#include "pbf/cl.hpp"
#include "pbf/key_location.hpp"
#include "pbf/preview.hpp"
#include "pbf/solver.hpp"
#include "pbf/surface.hpp"

namespace pbf {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// A step that produced NaN, moved particles out of the domain, or gave a particle a speed that
// would carry it across the whole domain in one step cannot be trusted: stop. (Positions stay in
// the box, so the speed the solver derives from them never gets there; vorticity confinement
// with too large an epsilon does, and its speeds only grow. The initial velocities are the
// scene's own, so the speed is checked only once the solver has stepped.)
void check_frame_is_sane(const ParticleFrame& frame, const Box& domain, double tolerance, double dt) {
  double diagonal2 = 0;
  for (int a = 0; a < 3; ++a) diagonal2 += (domain.max[a] - domain.min[a]) * (domain.max[a] - domain.min[a]);
  const double max_speed2 = diagonal2 / (dt * dt);
  for (std::size_t i = 0; i < frame.size(); ++i) {
    double speed2 = 0;
    for (int a = 0; a < 3; ++a) {
      const float x = frame.positions[3 * i + a];
      const float v = frame.velocities[3 * i + a];
      if (!std::isfinite(x) || !std::isfinite(v))
        throw DivergenceError("frame " + std::to_string(frame.frame) + ": the simulation diverged (particle " +
                              std::to_string(frame.ids[i]) + " has a non-finite position or velocity)");
      if (x < domain.min[a] - tolerance || x > domain.max[a] + tolerance)
        throw DivergenceError("frame " + std::to_string(frame.frame) + ": particle " + std::to_string(frame.ids[i]) +
                              " escaped the domain");
      speed2 += double(v) * v;
    }
    if (frame.time > 0 && speed2 > max_speed2)
      throw DivergenceError("frame " + std::to_string(frame.frame) + ": the simulation diverged (particle " +
                            std::to_string(frame.ids[i]) + " moves at " + std::to_string(std::sqrt(speed2)) +
                            " m/s, across the whole domain in one step)");
  }
}

// A scene asking for an output this build cannot make is refused before anything is written.
void check_outputs_available(const Scene& scene) {
  if (scene.output.surface.enabled && !surface_available())
    throw SceneError(FileLoc{scene.source}, "output.surface.enabled",
                     "expected false: this pbf was built without OpenVDB (rebuild with libopenvdb-dev installed)");
  if (scene.output.preview.enabled && !preview_available())
    throw SceneError(FileLoc{scene.source}, "output.preview.enabled",
                     "expected false: this pbf was built without OSMesa (rebuild with libosmesa6-dev installed)");
}

void write_frame_outputs(const Scene& scene, const ParticleFrame& frame, const fs::path& dir) {
  const int f = frame.frame;
  if (scene.output.particles && scene.output.particle_formats.vtu) {
    write_vtu(frame, dir / "particles" / frame_file_name(scene.name, f, "vtu"));
    write_pvd(dir / "particles", scene.name, scene.output.fps);
  }
  if (scene.output.particles && scene.output.particle_formats.ply)
    write_ply(frame, dir / "particles" / frame_file_name(scene.name, f, "ply"));
  if (scene.output.surface.enabled) write_surface(scene, frame, dir / "surface" / frame_file_name(scene.name, f, "vdb"));
  if (scene.output.preview.enabled) write_preview(scene, frame, dir / "preview" / frame_file_name(scene.name, f, "png"));
}

}  // namespace

FrameStats compute_stats(const ParticleFrame& frame, double rest_density, double particle_mass, const Vec3& gravity,
                         const Vec3& origin) {
  FrameStats s;
  s.frame = frame.frame;
  s.time = frame.time;
  s.particles = frame.size();
  double compression = 0, max_speed2 = 0, sum_speed2 = 0, depth = 0;
  for (std::size_t i = 0; i < frame.size(); ++i) {
    compression += std::max(0.0, frame.densities[i] / rest_density - 1.0);
    double speed2 = 0;
    for (int a = 0; a < 3; ++a) {
      speed2 += double(frame.velocities[3 * i + a]) * frame.velocities[3 * i + a];
      depth -= gravity[a] * (frame.positions[3 * i + a] - origin[a]);
    }
    max_speed2 = std::max(max_speed2, speed2);
    sum_speed2 += speed2;
  }
  s.density_error = frame.size() ? 100.0 * compression / frame.size() : 0;
  s.max_speed = std::sqrt(max_speed2);
  s.kinetic_energy = 0.5 * particle_mass * sum_speed2;
  s.potential_energy = particle_mass * depth;
  return s;
}

namespace {

struct OutputPaths {
  fs::path dir, checkpoints;
  fs::path checkpoint(const Scene& scene, int frame) const {
    return checkpoints / frame_file_name(scene.name, frame, "pbfck");
  }
};

using Note = std::function<void(const std::string&)>;

// The checkpoint of `frame` if it reads back and belongs to this scene (hash); a corrupt or
// foreign one is reported through `note` and passed over.
std::optional<Checkpoint> valid_checkpoint_at(const Scene& scene, const OutputPaths& paths, int frame,
                                              std::uint64_t hash, const Note& note) {
  const fs::path path = paths.checkpoint(scene, frame);
  try {
    Checkpoint c = read_checkpoint(path);
    if (c.scene_hash != hash) throw CheckpointError(path.string() + ": checkpoint of a different scene");
    if (c.frame != frame) throw CheckpointError(path.string() + ": checkpoint holds frame " + std::to_string(c.frame));
    return c;
  } catch (const CheckpointError& e) {
    if (note) note(std::string(e.what()) + "; not resuming from it");
    return std::nullopt;
  }
}

// The newest valid checkpoint at or before `frame`, older ones standing in for bad ones.
std::optional<Checkpoint> newest_valid_checkpoint(const Scene& scene, const OutputPaths& paths, int frame,
                                                  std::uint64_t hash, const Note& note) {
  const std::vector<int> frames = list_frames(paths.checkpoints, scene.name, "pbfck");
  for (auto it = frames.rbegin(); it != frames.rend(); ++it)
    if (*it <= frame)
      if (std::optional<Checkpoint> c = valid_checkpoint_at(scene, paths, *it, hash, note)) return c;
  return std::nullopt;
}

// Keeps the newest `keep` checkpoints at or before `frame`; later ones belong to other chunks.
void prune_checkpoints(const Scene& scene, const OutputPaths& paths, int frame) {
  std::vector<int> older;
  for (int f : list_frames(paths.checkpoints, scene.name, "pbfck"))
    if (f <= frame) older.push_back(f);
  const std::size_t keep = static_cast<std::size_t>(std::max(1, scene.output.checkpoint_keep));
  for (std::size_t i = 0; i + keep < older.size(); ++i) fs::remove(paths.checkpoint(scene, older[i]));
}

// A fresh full run owns its sequences: frames past its last one, left by an earlier and longer
// run of the same name, would otherwise stay in the PVD and in DCC sequences.
void remove_stale_frames(const Scene& scene, const OutputPaths& paths, int last, const RunOptions& options) {
  std::size_t removed = 0;
  const std::pair<const char*, const char*> sequences[] = {
      {"particles", "vtu"}, {"particles", "ply"}, {"surface", "vdb"}, {"preview", "png"}, {"checkpoints", "pbfck"}};
  for (const auto& [folder, ext] : sequences)
    for (int f : list_frames(paths.dir / folder, scene.name, ext))
      if (f > last) removed += fs::remove(paths.dir / folder / frame_file_name(scene.name, f, ext)) ? 1 : 0;
  if (removed && options.on_note)
    options.on_note("removed " + std::to_string(removed) + " files of frames after " + std::to_string(last) +
                    " left by an earlier run in " + paths.dir.string());
}

// The solver, or the refusal of a scene that does not fit the device at the position of the key
// to change (the memory estimate names the key; the file says where it is).
std::unique_ptr<Solver> make_solver(const Scene& scene, ClContext& cl) {
  try {
    return std::make_unique<Solver>(scene, cl);
  } catch (const SceneError& e) {
    throw with_location(scene, e);
  }
}

// The last frame a previous run wrote, from stats.csv (written for every frame).
int last_frame_written(const StatsTable& stats) { return stats.rows().empty() ? 0 : stats.rows().back().frame; }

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

}  // namespace

RunSummary run_scene(const Scene& input_scene, const RunOptions& options) {
  const auto started = Clock::now();
  const Scene scene = resolve_solver_defaults(input_scene);
  check_outputs_available(scene);
  FrameSpan span = options.frames.value_or(FrameSpan{0, scene.output.frames});
  if (span.first < 0 || span.last < span.first || span.last > scene.output.frames)
    throw InputError("--frames: expected A:B with 0 <= A <= B <= " + std::to_string(scene.output.frames) +
                     " (output.frames), got " + std::to_string(span.first) + ":" + std::to_string(span.last));

  ClContext cl(options.device, options.profile);
  const std::unique_ptr<Solver> solver_owner = make_solver(scene, cl);  // refuses before anything is written
  Solver& solver = *solver_owner;

  RunSummary summary;
  summary.particles = solver.num_particles();
  summary.device = cl.info().name;
  summary.output_dir = options.output_dir.empty() ? fs::path("out") / scene.name : options.output_dir;
  const OutputPaths paths{summary.output_dir, summary.output_dir / "checkpoints"};
  const fs::path stats_path = paths.dir / "stats.csv";
  const std::uint64_t hash = scene_hash(scene);
  // A fresh full run owns stats.csv; ranges and resumes add their rows to what is there.
  StatsTable stats = (options.resume || options.frames) ? StatsTable::load(stats_path) : StatsTable{};

  int current = 0;
  if (options.resume) {
    const int target = options.frames ? span.first : last_frame_written(stats);
    if (std::optional<Checkpoint> c = newest_valid_checkpoint(scene, paths, target, hash, options.on_note)) {
      if (!options.frames) span.first = c->frame;
      // Finished before: every output of the range is there and so is the range's last checkpoint.
      const bool finished = outputs_present(scene, paths, span) &&
                            (c->frame == span.last || valid_checkpoint_at(scene, paths, span.last, hash, nullptr));
      if (finished) {
        if (options.on_note)
          options.on_note("frames " + std::to_string(span.first) + ".." + std::to_string(span.last) +
                          " are already simulated and written (checkpoint at frame " + std::to_string(span.last) +
                          "): nothing to do");
        summary.already_done = true;
        summary.first_frame = span.first;
        summary.last_frame = span.last;
        return summary;
      }
      solver.load_state(c->state, c->frame);
      current = c->frame;
      summary.resumed_from = c->frame;
      if (options.on_note) options.on_note("resuming from the checkpoint at frame " + std::to_string(c->frame));
    } else if (target > 0 && options.on_note) {
      options.on_note("no valid checkpoint at or before frame " + std::to_string(target) + ": starting from frame 0");
    }
  }
  summary.first_frame = span.first;
  summary.last_frame = span.last;

  fs::create_directories(paths.dir);
  if (!options.resume && !options.frames) remove_stale_frames(scene, paths, span.last, options);
  write_text_atomically(paths.dir / "scene.yaml", to_yaml(scene));

  const auto stepping = Clock::now();
  const std::uint64_t steps_at_start = solver.steps_taken();
  for (; current < span.first; ++current) solver.advance_frame();  // frames before the range: not written
  ParticleFrame frame = solver.read_frame(current);
  const double tolerance = 1e-3 * scene.solver.particle_spacing;
  std::uint32_t capacity_noted = solver.neighbor_capacity();
  FrameSolveStats solve = current > 0 ? solver.last_frame_stats() : FrameSolveStats{};  // how `frame` was reached
  auto frame_started = Clock::now();
  for (int f = span.first; f <= span.last; ++f) {
    check_frame_is_sane(frame, scene.domain.box, tolerance, 1.0 / (scene.output.fps * std::max(1, solve.substeps)));
    const bool stopping = options.stop && options.stop->load();
    const int every = scene.output.checkpoint_every;
    const bool checkpoint_due = stopping || f == span.last || (every > 0 && f > 0 && f % every == 0);
    // The state of frame f must be saved before the next frame's steps are enqueued.
    std::optional<SolverState> state;
    if (checkpoint_due) state = solver.save_state();
    // Enqueue the next frame's steps first, so the device works while the host writes this one.
    const bool more = f < span.last && !stopping;
    if (more) solver.advance_frame();

    write_frame_outputs(scene, frame, paths.dir);
    FrameStats row = compute_stats(frame, scene.solver.rest_density, solver.constants().mass, scene.solver.gravity,
                                   scene.domain.box.min);
    row.substeps = solve.substeps;
    row.iterations_mean = solve.mean_iterations();
    row.iterations_max = solve.max_iterations;
    row.solve_error = 100 * solve.max_density_error;
    if (state) {
      write_checkpoint(paths.checkpoint(scene, f), Checkpoint{f, hash, std::move(*state)});
      prune_checkpoints(scene, paths, f);
    }
    const double sim_time = frame.time;
    if (more) {
      frame = solver.read_frame(f + 1);
      solve = solver.last_frame_stats();
    }
    if (solver.neighbor_capacity() > capacity_noted && options.on_note) {
      capacity_noted = solver.neighbor_capacity();
      options.on_note("frame " + std::to_string(f + 1) + ": neighbor lists grew to " + std::to_string(capacity_noted) +
                      " slots per particle (the frame was redone; nothing was truncated)");
    }
    row.seconds = seconds_since(frame_started);
    stats.upsert(row);
    stats.write(stats_path);
    ++summary.frames_written;

    FrameReport report;
    report.frame = f;
    report.first_frame = span.first;
    report.last_frame = span.last;
    report.sim_time = sim_time;
    report.seconds = row.seconds;
    report.elapsed = seconds_since(started);
    const double stepping_seconds = seconds_since(stepping);
    report.steps_per_second =
        stepping_seconds > 0 ? static_cast<double>(solver.steps_taken() - steps_at_start) / stepping_seconds : 0;
    report.stats = row;
    if (options.on_frame) options.on_frame(report);
    frame_started = Clock::now();

    if (stopping && f < span.last)
      throw Interrupted("interrupted: frames " + std::to_string(span.first) + ".." + std::to_string(f) +
                            " written, checkpoint at frame " + std::to_string(f),
                        f);
  }
  summary.steps = solver.steps_taken() - steps_at_start;
  summary.seconds = seconds_since(started);
  return summary;
}

}  // namespace pbf
