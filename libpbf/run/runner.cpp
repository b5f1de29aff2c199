#include "pbf/run.hpp"

#include <chrono>
#include <cmath>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "pbf/checkpoint.hpp"
#include "pbf/cl.hpp"
#include "pbf/hash.hpp"
#include "pbf/key_location.hpp"
#include "pbf/memory.hpp"
#include "pbf/output_folder.hpp"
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
  if (scene.output.mesh.enabled && !surface_available())
    throw SceneError(FileLoc{scene.source}, "output.mesh.enabled",
                     "expected false: this pbf was built without OpenVDB (rebuild with libopenvdb-dev installed)");
  if (scene.output.preview.enabled && !preview_available())
    throw SceneError(FileLoc{scene.source}, "output.preview.enabled",
                     "expected false: this pbf was built without OSMesa (rebuild with libosmesa6-dev installed)");
}

void write_frame_outputs(const Scene& scene, const ParticleFrame& frame, const fs::path& dir) {
  const int f = frame.frame;
  if (scene.output.particles && scene.output.particle_formats.vtu)
    write_vtu(frame, dir / "particles" / frame_file_name(scene.name, f, "vtu"));
  if (scene.output.particles && scene.output.particle_formats.ply)
    write_ply(frame, dir / "particles" / frame_file_name(scene.name, f, "ply"));
  // One level set serves the VDB and the meshes.
  write_surface_outputs(scene, frame, dir, scene.output.surface.enabled, scene.output.mesh.enabled);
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

/// The frame sequences `pbf run` writes: folder under DIR, extension. A new output format is a
/// line here and one in sequence_enabled().
constexpr std::pair<const char*, const char*> kSequences[] = {
    {"particles", "vtu"}, {"particles", "ply"}, {"surface", "vdb"}, {"mesh", "ply"}, {"mesh", "vtp"},
    {"mesh", "obj"},      {"preview", "png"}, {"checkpoints", "pbfck"}};

bool sequence_enabled(const Scene& scene, const std::string& folder, const std::string& ext) {
  if (folder == "particles" && ext == "vtu") return scene.output.particles && scene.output.particle_formats.vtu;
  if (folder == "particles" && ext == "ply") return scene.output.particles && scene.output.particle_formats.ply;
  if (folder == "surface") return scene.output.surface.enabled;
  if (folder == "mesh") {
    const MeshOutput& m = scene.output.mesh;
    const MeshOutput::Format format = ext == "ply" ? MeshOutput::Format::Ply
                                      : ext == "vtp" ? MeshOutput::Format::Vtp : MeshOutput::Format::Obj;
    return m.enabled && std::find(m.formats.begin(), m.formats.end(), format) != m.formats.end();
  }
  if (folder == "preview") return scene.output.preview.enabled;
  return folder == "checkpoints";
}

using Note = std::function<void(const std::string&)>;

void say(const Note& to, const std::string& message) {
  if (to) to(message);
}

std::string hex64(std::uint64_t value) {
  char text[24];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
  return text;
}

/// The device, driver and kernel build this run computes with; a checkpoint records them.
DeviceRecord device_record(const ClContext& cl) {
  DeviceRecord r;
  r.device = cl.info().name;
  r.driver = cl.info().platform + " " + cl.info().platform_version + ", driver " + cl.info().driver;
  r.build = std::string(kernel_build_options()) + ", kernel sources " +
            hex64(fnv1a64(assemble_program_source(embedded_kernels())));
  return r;
}

// A fixed count at a step too large for it holds the fluid by mass scaling, which changes the
// flow: the user should hear it once, with what to do for the paper's flow. Deeper than about
// kLayersPerIteration layers of fluid per iteration it still erupts (measured at dt = 1/60 s:
// 40 layers with 4 iterations and 80 with 12 rested, 50 with 4, 60 with 6 and 80 with 8 erupted).
constexpr double kLayersPerIteration = 8;

void note_mass_scaling(const Scene& scene, Solver& solver, const Note& note, const Note& warn) {
  const SolverSettings& settings = scene.solver;
  if (settings.iterations <= 0) return;
  // With CFL substeps the largest step is the frame's (one substep).
  const double dt = 1.0 / (scene.output.fps * std::max(settings.substeps, 1));
  if (stack_mass_scale(scene, dt) <= 0) return;
  const std::array<double, 3> up = up_direction(scene);
  const std::vector<float> x = solver.read_frame(0).positions;
  std::vector<double> heights;
  for (std::size_t i = 0; i < x.size(); i += 3) heights.push_back(up[0] * x[i] + up[1] * x[i + 1] + up[2] * x[i + 2]);
  const auto [low, high] = std::minmax_element(heights.begin(), heights.end());
  const int layers = heights.empty() ? 0 : static_cast<int>(std::lround((*high - *low) / settings.particle_spacing)) + 1;
  char what[200];
  std::snprintf(what, sizeof what, " iterations at dt = 1/%.0f s cannot carry this domain's depth (load %.2f, above the %.2f they hold)",
                1 / dt, stack_load(scene, dt), kStackLoadHeld);
  const std::string head = "solver.iterations: " + std::to_string(settings.iterations) + what;
  const std::string instead = "; for water, use solver.iterations: auto or more substeps";
  if (layers > kLayersPerIteration * settings.iterations)
    say(warn, head + ", and the fluid is " + std::to_string(layers) + " layers deep, more than the about " +
                  std::to_string(static_cast<int>(kLayersPerIteration * settings.iterations)) +
                  " they hold even with masses scaled by height: expect it to erupt" + instead);
  else
    say(note, head + ": the solve scales masses with height, stable but slower than water" + instead);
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

/// Where each moving collider is at every frame, for importers (Blender keys its objects from it):
/// the world position of its pivot (its centre at rest) and its rotation in degrees, about x,
/// then y, then z. Empty when nothing moves.
std::string collider_motion_table(const Scene& scene) {
  std::string table;
  char row[256];
  for (int f = 0; f <= scene.output.frames; ++f) {
    const double t = f / scene.output.fps;
    for (std::size_t c = 0; c < scene.colliders.size(); ++c) {
      if (!scene.colliders[c].animation) continue;
      const RigidPose pose = collider_pose_at(scene.colliders[c], t);
      const Vec3 r = collider_rotation_at(scene.colliders[c], t);
      std::snprintf(row, sizeof row, "%d,%.17g,%zu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", f, t, c, pose.origin[0],
                    pose.origin[1], pose.origin[2], r[0], r[1], r[2]);
      table += row;
    }
  }
  return table.empty() ? table : "frame,time,collider,x,y,z,rotate_x,rotate_y,rotate_z\n" + table;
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

bool exists_at_all(const fs::path& path) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(path, ec));
}

/// The scene given to `pbf run` is never overwritten by the resolved one.
void refuse_to_overwrite_the_input(const Scene& scene, const OutputPaths& paths) {
  std::error_code ec;
  if (!scene.source.empty() && fs::equivalent(scene.source, paths.dir / "scene.yaml", ec))
    throw InputError((paths.dir / "scene.yaml").string() + ": is the scene being run, and pbf writes the resolved scene "
                     "there; choose another output folder (-o)");
}

/// Removes hidden temporaries of killed jobs: in the folders only a lock holder writes, all of
/// them; in surface/ and preview/, which `pbf surface` and `pbf preview` write without the lock,
/// those of this host whose process is gone.
void remove_stale_temporaries_of(const OutputPaths& paths, const Note& note) {
  const auto with_extension = [](std::vector<std::string> exts) {
    return [exts](const std::string& final_name) {
      const std::string ext = fs::path(final_name).extension().string();
      return std::find(exts.begin(), exts.end(), ext) != exts.end();
    };
  };
  std::size_t removed = remove_stale_temporaries(paths.dir, true, with_extension({".yaml", ".csv"}));
  removed += remove_stale_temporaries(paths.dir / ".pbf", true, with_extension({".txt"}));
  removed += remove_stale_temporaries(paths.dir / "particles", true, with_extension({".vtu", ".pvd"}));
  removed += remove_stale_temporaries(paths.checkpoints, true, with_extension({".pbfck"}));
  removed += remove_stale_temporaries(paths.dir / "surface", false, with_extension({".vdb"}));
  removed += remove_stale_temporaries(paths.dir / "preview", false, with_extension({".png"}));
  if (removed) say(note, "removed " + std::to_string(removed) + " temporary files left by killed jobs in " + paths.dir.string());
}

void differing_keys(const YAML::Node& a, const YAML::Node& b, const std::string& path, std::vector<std::string>& keys) {
  if (a.IsMap() && b.IsMap()) {
    std::set<std::string> names;
    for (const auto& entry : a) names.insert(entry.first.as<std::string>());
    for (const auto& entry : b) names.insert(entry.first.as<std::string>());
    for (const std::string& name : names) {
      const std::string key = path.empty() ? name : path + "." + name;
      const YAML::Node x = a[name], y = b[name];
      if (!x.IsDefined() || !y.IsDefined()) keys.push_back(key);
      else differing_keys(x, y, key, keys);
    }
  } else if (a.IsSequence() && b.IsSequence() && a.size() == b.size()) {
    for (std::size_t i = 0; i < a.size(); ++i) differing_keys(a[i], b[i], path + "[" + std::to_string(i) + "]", keys);
  } else if (YAML::Dump(a) != YAML::Dump(b)) {
    keys.push_back(path);
  }
}

/// " (keys that differ from DIR/scene.yaml: a, b)", or "" when DIR/scene.yaml cannot say.
std::string keys_that_differ(const Scene& scene, const OutputPaths& paths) {
  try {
    const Scene before = resolve_solver_defaults(load_scene((paths.dir / "scene.yaml").string()));
    std::vector<std::string> keys;
    differing_keys(YAML::Load(to_yaml(physics_of(before))), YAML::Load(to_yaml(physics_of(scene))), "", keys);
    if (keys.empty()) return "";
    std::string list;
    for (std::size_t i = 0; i < keys.size() && i < 8; ++i) list += (i ? ", " : "") + keys[i];
    if (keys.size() > 8) list += ", ...";
    return " (keys that differ from " + (paths.dir / "scene.yaml").string() + ": " + list + ")";
  } catch (const std::exception&) {
    return "";
  }
}

/// Files pbf wrote for another version of the scene (another hash), still in the folder.
std::vector<std::string> files_of_other_versions(const Manifest& manifest, std::uint64_t hash, const OutputPaths& paths) {
  std::vector<std::string> other;
  for (const auto& [path, h] : manifest.files())
    if (h != hash && exists_at_all(paths.dir / path)) other.push_back(path);
  return other;
}

/// A fresh full run owns the folder: it removes what pbf wrote there for another version of the
/// scene, and frames past its last one left by an earlier, longer run, so that every sequence
/// and the PVD hold this run only. Files pbf did not write stay.
void start_clean(const Scene& scene, const OutputPaths& paths, Manifest& manifest, std::uint64_t hash, int last,
                 const Note& note, const Note& warn) {
  const std::vector<std::string> other = files_of_other_versions(manifest, hash, paths);
  const std::string keys = other.empty() ? "" : keys_that_differ(scene, paths);
  std::size_t removed_other = 0, removed_later = 0;
  const std::map<std::string, std::uint64_t> files = manifest.files();
  for (const auto& [path, h] : files) {
    if (path == "scene.yaml" || path == "stats.csv") continue;  // rewritten below
    bool later = false;
    const fs::path rel(path);
    for (const auto& [folder, ext] : kSequences)
      if (rel.parent_path() == folder && frame_of_file_name(rel.filename().string(), scene.name, ext) > last) later = true;
    if (h == hash && !later) continue;
    std::error_code ec;
    if (fs::remove(paths.dir / path, ec)) ++(h == hash ? removed_later : removed_other);
    manifest.forget(path);
  }
  if (removed_other)
    say(warn, "starting clean: removed " + std::to_string(removed_other) + " files of another version of the scene" +
                  keys + " from " + paths.dir.string());
  if (removed_later)
    say(note, "removed " + std::to_string(removed_later) + " files of frames after " + std::to_string(last) +
                  " left by an earlier run in " + paths.dir.string());
}

/// Ranges and resumes add to what is in the folder, so it must hold only this scene's frames.
void refuse_other_versions(const Scene& scene, const OutputPaths& paths, const Manifest& manifest, std::uint64_t hash) {
  const std::vector<std::string> other = files_of_other_versions(manifest, hash, paths);
  if (other.empty()) return;
  throw InputError(paths.dir.string() + ": holds " + std::to_string(other.size()) +
                   " files of another version of the scene (" + other.front() + ", ...)" +
                   keys_that_differ(scene, paths) +
                   "; --frames and --resume add to a folder's sequences, which must be of one scene: run the whole "
                   "scene without --frames and --resume to start the folder clean, or choose another output folder");
}

/// Every file this run may write that is already there must be one pbf wrote.
void refuse_files_in_the_way(const Scene& scene, const OutputPaths& paths, const Manifest& manifest, FrameSpan span) {
  const auto check = [&](const fs::path& path) {
    std::error_code ec;
    const fs::file_status status = fs::symlink_status(path, ec);
    if (!fs::exists(status)) return;
    if (!manifest.wrote(manifest_path(paths.dir, path)))
      throw InputError(path.string() + ": is in the way and pbf did not write it (it is not listed in " +
                       (paths.dir / ".pbf/run.txt").string() + "); move it away or choose another output folder");
    if (!fs::is_regular_file(status))
      throw InputError(path.string() + ": is in the way: pbf wrote a file there and it is now a folder or a link; "
                       "move it away or choose another output folder");
  };
  check(paths.dir / "scene.yaml");
  check(paths.dir / "stats.csv");
  if (scene.output.particles && scene.output.particle_formats.vtu) check(paths.dir / "particles" / (scene.name + ".pvd"));
  for (const auto& [folder, ext] : kSequences) {
    if (!sequence_enabled(scene, folder, ext)) continue;
    std::error_code ec;
    for (fs::directory_iterator it(paths.dir / folder, ec), end; !ec && it != end; it.increment(ec)) {
      const int f = frame_of_file_name(it->path().filename().string(), scene.name, ext);
      if (f >= span.first && f <= span.last) check(it->path());
    }
  }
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

/// The sequence's PVD and stats.csv: appended per frame, rewritten whole (atomically) when the
/// frames since the last rewrite reach 1/16 of the total, and at the end, so the cost per frame
/// stays constant however long the run.
class SequenceFiles {
 public:
  /// The PVD lists the frames pbf wrote (a user's file named like a frame is not one of them).
  SequenceFiles(const Scene& scene, const OutputPaths& paths, StatsTable stats, const Manifest& manifest)
      : scene_(scene), paths_(paths), stats_(std::move(stats)) {
    if (!scene_.output.particles) return;
    for (int f : list_frames(paths_.dir / "particles", scene_.name, "vtu"))
      if (manifest.wrote("particles/" + frame_file_name(scene_.name, f, "vtu"))) pvd_frames_.push_back(f);
  }
  const StatsTable& stats() const { return stats_; }

  void rewrite() {
    if (scene_.output.particles && scene_.output.particle_formats.vtu) write_pvd(paths_.dir / "particles", scene_.name, scene_.output.fps, pvd_frames_);
    stats_.write(stats_path());
    since_rewrite_ = 0;
  }
  /// After frame `row.frame` was written; `last`: the last frame of this run.
  void add(const FrameStats& row, bool last) {
    if (scene_.output.particles) {
      const auto at = std::lower_bound(pvd_frames_.begin(), pvd_frames_.end(), row.frame);
      if (at == pvd_frames_.end() || *at != row.frame) pvd_frames_.insert(at, row.frame);
    }
    stats_.upsert(row);
    ++since_rewrite_;
    if (last || since_rewrite_ * 16 >= stats_.rows().size()) rewrite();
    else StatsTable::append(stats_path(), row);
  }

 private:
  fs::path stats_path() const { return paths_.dir / "stats.csv"; }
  const Scene& scene_;
  const OutputPaths& paths_;
  StatsTable stats_;
  std::vector<int> pvd_frames_;
  std::size_t since_rewrite_ = 0;
};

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
  check_enabled_outputs_fit_memory(scene, static_cast<double>(solver.capacity()));  // surfaces, previews, at the most particles
  const Note note = options.on_note;
  const Note warn = options.on_warning ? options.on_warning : options.on_note;
  note_mass_scaling(scene, solver, note, warn);

  RunSummary summary;
  summary.particles = solver.num_particles();
  summary.device = cl.info().name;
  summary.output_dir = options.output_dir.empty() ? fs::path("out") / scene.name : options.output_dir;
  const OutputPaths paths{summary.output_dir, summary.output_dir / "checkpoints"};
  const fs::path stats_path = paths.dir / "stats.csv";
  const std::uint64_t hash = scene_hash(scene);
  const DeviceRecord here = device_record(cl);

  // The folder is this run's for as long as it runs; what is in it is checked before anything is
  // written to it.
  refuse_to_overwrite_the_input(scene, paths);
  std::error_code mkdir_error;
  fs::create_directories(paths.dir, mkdir_error);
  if (mkdir_error) throw IoError(paths.dir.string() + ": cannot create folder (" + mkdir_error.message() + ")");
  const FolderLock lock(paths.dir);
  if (!lock.unsupported().empty()) say(warn, lock.unsupported());
  Manifest manifest = Manifest::load(paths.dir);
  const bool fresh = !options.resume && !options.frames;
  refuse_files_in_the_way(scene, paths, manifest, span);
  if (!fresh) refuse_other_versions(scene, paths, manifest, hash);
  // Refusals are over: from here on the run changes the folder.
  remove_stale_temporaries_of(paths, note);
  if (fresh) start_clean(scene, paths, manifest, hash, span.last, note, warn);
  manifest.compact(hash);

  // A fresh full run owns stats.csv; ranges and resumes add their rows to what is there.
  StatsTable stats = fresh ? StatsTable{} : StatsTable::load(stats_path);

  int current = 0;
  if (options.resume) {
    const int target = options.frames ? span.first : last_frame_written(stats);
    const FrameSpan asked = options.frames ? span : FrameSpan{0, scene.output.frames};
    // Finished before: a run of this scene recorded the range as done and its outputs are there
    // (checkpoints of finished chunks may have been pruned since).
    const bool recorded_done = manifest.done(hash, asked.first, asked.last) && outputs_present(scene, paths, asked);
    std::optional<Checkpoint> c;
    if (!recorded_done) c = newest_valid_checkpoint(scene, paths, target, hash, solver.capacity(), warn);
    if (c && !options.frames) span.first = c->frame;
    const bool finished =
        recorded_done ||
        (c && outputs_present(scene, paths, span) &&
         (c->frame == span.last || valid_checkpoint_at(scene, paths, span.last, hash, solver.capacity(), nullptr)));
    if (finished) {
      if (recorded_done) span = asked;
      say(note, "frames " + std::to_string(span.first) + ".." + std::to_string(span.last) +
                    " are already simulated and written: nothing to do");
      summary.already_done = true;
      summary.first_frame = span.first;
      summary.last_frame = span.last;
      return summary;
    }
    if (c) {
      if (c->made_by != here) {
        const std::string what = paths.checkpoint(scene, c->frame).string() + ": written by another device or build (" +
                                 device_difference(c->made_by, here) + ")";
        if (!options.allow_device_change)
          throw InputError(what + "; resuming would not be bitwise identical to an uninterrupted run: run on a node "
                                  "like the one that wrote it, or pass --allow-device-change");
        say(warn, what + "; resuming anyway (--allow-device-change): frames from " + std::to_string(c->frame) +
                      " on are no longer bitwise reproducible");
      }
      solver.load_state(c->state, c->frame);
      current = c->frame;
      summary.resumed_from = c->frame;
      say(note, "resuming from the checkpoint at frame " + std::to_string(c->frame));
    } else if (target > 0) {
      say(warn, "no valid checkpoint at or before frame " + std::to_string(target) + ": starting from frame 0");
    }
  }
  summary.first_frame = span.first;
  summary.last_frame = span.last;

  const auto write_checkpoint_of = [&](int f, SolverState state) {
    const fs::path path = paths.checkpoint(scene, f);
    manifest.record_run_files({manifest_path(paths.dir, path)}, hash);
    write_checkpoint(path, Checkpoint{f, hash, here, std::move(state)});
    prune_checkpoints(scene, paths, f, manifest);
  };

  std::vector<std::string> folder_files{"scene.yaml", "stats.csv"};
  if (scene.output.particles && scene.output.particle_formats.vtu) folder_files.push_back("particles/" + scene.name + ".pvd");
  const std::string motion = collider_motion_table(scene);
  if (!motion.empty()) folder_files.push_back("colliders.csv");
  manifest.record_run_files(folder_files, hash);
  write_text_atomically(paths.dir / "scene.yaml", to_yaml(scene));
  if (!motion.empty()) write_text_atomically(paths.dir / "colliders.csv", motion);
  SequenceFiles sequence(scene, paths, std::move(stats), manifest);
  sequence.rewrite();

  const auto stepping = Clock::now();
  const std::uint64_t steps_at_start = solver.steps_taken();
  // Frames before the range are simulated, not written; a stop request is honoured between them.
  for (; current < span.first; ++current) {
    if (options.stop && options.stop->load()) {
      if (current != summary.resumed_from) write_checkpoint_of(current, solver.save_state());
      throw Interrupted("interrupted while simulating up to frame " + std::to_string(span.first) +
                            " (no frame written), checkpoint at frame " + std::to_string(current),
                        span.first);
    }
    solver.advance_frame();
    try {
      cl.queue().finish();  // so that a stop request waits for one frame, not for the whole catch-up
    } catch (const cl::Error& e) {
      throw_device_error(e, "simulating up to the first frame");
    }
  }
  ParticleFrame frame = solver.read_frame(current);
  const double tolerance = 1e-3 * scene.solver.particle_spacing;
  std::uint32_t capacity_noted = solver.neighbor_capacity();
  FrameSolveStats solve = current > 0 ? solver.last_frame_stats() : FrameSolveStats{};  // how `frame` was reached
  auto frame_started = Clock::now();
  try {
    for (int f = span.first; f <= span.last; ++f) {
      check_frame_is_sane(frame, scene.domain.box, tolerance,
                          1.0 / (scene.output.fps * std::max(1, solve.substeps)));
      const bool stopping = options.stop && options.stop->load();
      const int every = scene.output.checkpoint_every;
      const bool checkpoint_due = stopping || f == span.last || (every > 0 && f > 0 && f % every == 0);
      // The state of frame f must be saved before the next frame's steps are enqueued.
      std::optional<SolverState> state;
      if (checkpoint_due) state = solver.save_state();
      // Enqueue the next frame's steps first, so the device works while the host writes this one.
      const bool more = f < span.last && !stopping;
      if (more) solver.advance_frame();

      std::vector<std::string> frame_files;
      for (const auto& [folder, ext] : kSequences)
        if (std::string(folder) != "checkpoints" && sequence_enabled(scene, folder, ext))
          frame_files.push_back(std::string(folder) + "/" + frame_file_name(scene.name, f, ext));
      manifest.record_run_files(frame_files, hash);
      write_frame_outputs(scene, frame, paths.dir);
      FrameStats row = compute_stats(frame, scene.solver.rest_density, solver.constants().particle_mass, scene.solver.gravity,
                                     scene.domain.box.min);
      row.substeps = solve.substeps;
      row.iterations_mean = solve.mean_iterations();
      row.iterations_max = solve.max_iterations;
      row.solve_error = 100 * solve.max_density_error;
      if (state) write_checkpoint_of(f, std::move(*state));
      const double sim_time = frame.time;
      if (more) {
        frame = solver.read_frame(f + 1);
        solve = solver.last_frame_stats();
      }
      if (solver.neighbor_capacity() > capacity_noted) {
        capacity_noted = solver.neighbor_capacity();
        say(note, "frame " + std::to_string(f + 1) + ": neighbor lists grew to " + std::to_string(capacity_noted) +
                      " slots per particle (the frame was redone; nothing was truncated)");
      }
      row.seconds = seconds_since(frame_started);
      sequence.add(row, !more);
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
  } catch (const DivergenceError&) {
    sequence.rewrite();  // the PVD and stats.csv list every frame written before it diverged
    throw;
  }
  manifest.record_done(hash, span.first, span.last);
  summary.steps = solver.steps_taken() - steps_at_start;
  summary.particles = solver.num_particles();  // at the last frame: emitters and sinks change it
  summary.seconds = seconds_since(started);
  return summary;
}

}  // namespace pbf
