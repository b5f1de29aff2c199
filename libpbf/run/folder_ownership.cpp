// How `pbf run` takes over its output folder: what it refuses, what it cleans, and how a fresh run starts clean.
#include <algorithm>
#include <map>
#include <string>
#include <system_error>
#include <vector>

#include "pbf/io.hpp"
#include "run_internal.hpp"

namespace pbf::run_detail {

namespace {

bool exists_at_all(const fs::path& path) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(path, ec));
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
  removed += remove_stale_temporaries(paths.dir / "whitewater", true, with_extension({".vtu", ".ply", ".pvd"}));
  removed += remove_stale_temporaries(paths.checkpoints, true, with_extension({".pbfck"}));
  removed += remove_stale_temporaries(paths.dir / "surface", false, with_extension({".vdb"}));
  removed += remove_stale_temporaries(paths.dir / "preview", false, with_extension({".png"}));
  if (removed) say(note, "removed " + std::to_string(removed) + " temporary files left by killed jobs in " + paths.dir.string());
}

/// " (keys that differ from DIR/scene.yaml: a, b)", or "" when DIR/scene.yaml cannot say.
std::string keys_that_differ(const Scene& scene, const OutputPaths& paths) {
  try {
    const Scene before = resolve_solver_defaults(load_scene((paths.dir / "scene.yaml").string()));
    const std::vector<std::string> keys = differing_keys(physics_of(before), physics_of(scene));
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

/// Every file this run may write that is already there must be one pbf wrote. A checkpoint pbf
/// wrote that is now a folder or a link is a bad checkpoint, not a refusal: a resume passes over
/// it with a warning, and the checkpoint writer warns instead of writing over a folder.
void refuse_files_in_the_way(const Scene& scene, const OutputPaths& paths, const Manifest& manifest, FrameSpan span) {
  const auto check = [&](const fs::path& path, bool checkpoint = false) {
    std::error_code ec;
    const fs::file_status status = fs::symlink_status(path, ec);
    if (!fs::exists(status)) return;
    if (!manifest.wrote(manifest_path(paths.dir, path)))
      throw InputError(path.string() + ": is in the way and pbf did not write it (it is not listed in " +
                       (paths.dir / ".pbf/run.txt").string() + "); move it away or choose another output folder");
    if (!fs::is_regular_file(status) && !checkpoint)
      throw InputError(path.string() + ": is in the way: pbf wrote a file there and it is now a folder or a link; "
                       "move it away or choose another output folder");
  };
  check(paths.dir / "scene.yaml");
  check(paths.dir / "stats.csv");
  if (scene.output.particles && scene.output.particle_formats.vtu) check(paths.dir / "particles" / (scene.name + ".pvd"));
  if (sequence_enabled(scene, "whitewater", "vtu")) check(paths.dir / "whitewater" / (scene.name + ".pvd"));
  for (const auto& [folder, ext] : kSequences) {
    if (!sequence_enabled(scene, folder, ext)) continue;
    std::error_code ec;
    for (fs::directory_iterator it(paths.dir / folder, ec), end; !ec && it != end; it.increment(ec)) {
      const int f = frame_of_file_name(it->path().filename().string(), scene.name, ext);
      if (f >= span.first && f <= span.last) check(it->path(), std::string(folder) == "checkpoints");
    }
  }
}

}  // namespace

void refuse_to_overwrite_the_input(const Scene& scene, const OutputPaths& paths) {
  std::error_code ec;
  if (!scene.source.empty() && fs::equivalent(scene.source, paths.dir / "scene.yaml", ec))
    throw InputError((paths.dir / "scene.yaml").string() + ": is the scene being run, and pbf writes the resolved scene "
                     "there; choose another output folder (-o)");
}

void create_output_folder(const fs::path& dir) {
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw IoError(dir.string() + ": cannot create folder (" + error.message() + ")");
}

Manifest take_over_folder(const Scene& scene, const OutputPaths& paths, const FolderLock& lock, FrameSpan span,
                          bool fresh, std::uint64_t hash, const Note& note, const Note& warn) {
  if (!lock.unsupported().empty()) say(warn, lock.unsupported());
  Manifest manifest = Manifest::load(paths.dir);
  refuse_files_in_the_way(scene, paths, manifest, span);
  if (!fresh) refuse_other_versions(scene, paths, manifest, hash);
  // Refusals are over: from here on the run changes the folder.
  remove_stale_temporaries_of(paths, note);
  if (fresh) start_clean(scene, paths, manifest, hash, span.last, note, warn);
  manifest.compact(hash);
  return manifest;
}

}  // namespace pbf::run_detail
