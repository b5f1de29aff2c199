#pragma once
/// @file output_folder.hpp
/// @brief Ownership of an output folder: the lock a run holds for its whole length, the record
/// of every file pbf wrote there (so pbf deletes or overwrites only its own files and never mixes
/// two versions of a scene), and the clean-up of temporaries that killed jobs left.
///
/// Bookkeeping lives in DIR/.pbf/:
///   lock             `pbf run` holds an exclusive advisory lock (fcntl) on it while it runs;
///                    it names the holder (pid, host, start time)
///   run.txt          the files `pbf run` wrote, one `file <scene hash> <path>` line each, and one
///                    `done <scene hash> <A> <B>` line per finished frame range; appended, and
///                    rewritten compacted at the start of each run (under the lock)
///   files/<tag>.txt  the same `file` lines for `pbf surface` / `pbf preview`, one file per
///                    process so that jobs on many hosts never append to the same file
/// Paths are relative to DIR, with '/'.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pbf/errors.hpp"

namespace pbf {

namespace fs = std::filesystem;

/// "<host tag>.<pid>.<random>": unique per process across hosts and containers (the host tag
/// hashes the host name and the boot id; the random part tells apart two containers whose
/// processes are both PID 1 on one host). The same for the life of the process.
const std::string& process_tag();
/// The host-tag part of process_tag(): equal for processes of this host and boot.
const std::string& host_tag();

/// Exclusive advisory lock on DIR/.pbf/lock for the life of the object (released by the
/// kernel when the process dies, SIGKILL included). fcntl locks work on local file systems and
/// on NFS with a lock manager.
class FolderLock {
 public:
  /// Creates DIR/.pbf/ and takes the lock. Throws FolderBusy when another process holds it.
  /// When the file system cannot lock at all (ENOLCK, EOPNOTSUPP, ...) the run goes on without a
  /// lock and unsupported() says why.
  explicit FolderLock(const fs::path& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  /// Empty when locked; otherwise the reason the folder could not be locked.
  const std::string& unsupported() const { return unsupported_; }

 private:
  int fd_ = -1;
  std::string unsupported_;
};

/// Another `pbf run` is writing into the folder. Exit status 2: nothing was written.
class FolderBusy : public InputError {
 public:
  using InputError::InputError;
};

/// What pbf wrote in an output folder (see the file comment).
class Manifest {
 public:
  /// Reads DIR/.pbf/run.txt and DIR/.pbf/files/*.txt; an incomplete last line (a job killed
  /// while appending) is ignored. A missing folder gives an empty manifest.
  static Manifest load(const fs::path& dir);

  /// The scene hash the newest record of `path` carries, or nothing when pbf never wrote it.
  std::optional<std::uint64_t> hash_of(const std::string& path) const;
  bool wrote(const std::string& path) const { return hash_of(path).has_value(); }
  const std::map<std::string, std::uint64_t>& files() const { return files_; }
  /// Runs of the scene with this hash finished every frame first..last (inclusive), in one range
  /// or in several that join up.
  bool done(std::uint64_t hash, int first, int last) const;

  /// Appends `file` lines to DIR/.pbf/run.txt (sync'd) before the files are written, so that a
  /// file under a final name is always listed (paths listed with this hash already are not
  /// appended again). Only the lock holder calls these.
  void record_run_files(const std::vector<std::string>& paths, std::uint64_t hash);
  void record_done(std::uint64_t hash, int first, int last);
  /// Rewrites run.txt atomically with one line per existing file and the `done` lines of `hash`.
  void compact(std::uint64_t hash);
  /// Forgets `path` (after the caller removed it); takes effect in run.txt at the next compact().
  void forget(const std::string& path) { files_.erase(path); }

  /// Appends a `file` line to this process's DIR/.pbf/files/<tool>-<process tag>.txt
  /// (post-processing: many processes at once, each with its own file).
  static void record_tool_file(const fs::path& dir, const std::string& tool, const std::string& path,
                               std::uint64_t hash);

 private:
  fs::path dir_;
  std::map<std::string, std::uint64_t> files_;
  std::vector<std::pair<std::uint64_t, std::pair<int, int>>> done_;
};

/// `path` relative to `dir`, with '/', as the manifest lists it.
std::string manifest_path(const fs::path& dir, const fs::path& path);

/// Removes hidden temporaries `.<final>.tmp.<...>` left in `folder` by killed pbf jobs, for the
/// final names `is_ours` accepts. `exclusive`: the caller holds the folder's lock and only lock
/// holders write in `folder`, so every such temporary is stale; otherwise only those of this host
/// whose process is gone. Returns how many were removed.
std::size_t remove_stale_temporaries(const fs::path& folder, bool exclusive,
                                     const std::function<bool(const std::string& final_name)>& is_ours);

}  // namespace pbf
