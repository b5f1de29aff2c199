/// @file output_folder.cpp
/// @brief The lock, the manifest of written files and stale temporaries of an output folder
/// (see pbf/output_folder.hpp for the layout of DIR/.pbf/).
#include "pbf/output_folder.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <random>
#include <sstream>
#include <system_error>

#include "pbf/hash.hpp"
#include "pbf/io.hpp"

namespace pbf {
namespace {

std::string hex(std::uint64_t value, int digits) {
  char text[24];
  std::snprintf(text, sizeof text, "%0*llx", digits, static_cast<unsigned long long>(value));
  return text;
}

std::string host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "unknown-host";
  return name;
}

std::string boot_id() {
  std::ifstream in("/proc/sys/kernel/random/boot_id");
  std::string id;
  std::getline(in, id);
  return id;
}

[[noreturn]] void throw_errno(const fs::path& path, const std::string& what, int err) {
  throw IoError(path.string() + ": " + what + " (" + std::strerror(err) + ")");
}

fs::path bookkeeping(const fs::path& dir) { return dir / ".pbf"; }
fs::path run_manifest(const fs::path& dir) { return bookkeeping(dir) / "run.txt"; }

void create_folder(const fs::path& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw_errno(folder, "cannot create folder", ec.value());
}

/// Appends text with one write(), synced; on a short write the file is cut back to where it was,
/// so that a full disk never leaves half a line.
void append_synced(const fs::path& path, const std::string& text) {
  create_folder(path.parent_path());
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw_errno(path, "cannot open to append", errno);
  struct stat before {};
  ::fstat(fd, &before);
  const ssize_t n = ::write(fd, text.data(), text.size());
  const int write_err = errno;
  if (n != static_cast<ssize_t>(text.size())) {
    if (::ftruncate(fd, before.st_size) != 0) {
    }
    ::close(fd);
    throw_errno(path, "cannot append", n < 0 ? write_err : ENOSPC);
  }
  const int rc = ::fsync(fd);
  const int sync_err = errno;
  ::close(fd);
  if (rc != 0) throw_errno(path, "cannot sync to disk", sync_err);
}

/// Lines of a manifest file; a last line without its newline was cut short by a kill: dropped.
std::vector<std::string> complete_lines(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (std::size_t end; (end = text.find('\n', start)) != std::string::npos; start = end + 1)
    lines.push_back(text.substr(start, end - start));
  return lines;
}

bool parse_hash(const std::string& text, std::uint64_t& hash) {
  if (text.size() != 16) return false;
  char* end = nullptr;
  hash = std::strtoull(text.c_str(), &end, 16);
  return end == text.c_str() + text.size();
}

std::string file_line(std::uint64_t hash, const std::string& path) { return "file " + hex(hash, 16) + " " + path + "\n"; }

}  // namespace

const std::string& host_tag() {
  static const std::string tag = hex(fnv1a64(host_name() + "\n" + boot_id()) & 0xffffffffu, 8);
  return tag;
}

const std::string& process_tag() {
  static const std::string tag = [] {
    std::random_device random;
    return host_tag() + "." + std::to_string(::getpid()) + "." + hex(random(), 8);
  }();
  return tag;
}

FolderLock::FolderLock(const fs::path& dir) {
  const fs::path folder = bookkeeping(dir);
  create_folder(folder);
  const fs::path path = folder / "lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw_errno(path, "cannot open the folder's lock file", errno);
  struct flock lock {};
  lock.l_type = F_WRLCK;
  lock.l_whence = SEEK_SET;
  if (::fcntl(fd_, F_SETLK, &lock) != 0) {
    const int err = errno;
    if (err == EAGAIN || err == EACCES) {
      char holder[512] = {};
      const ssize_t n = ::pread(fd_, holder, sizeof holder - 1, 0);
      std::string who = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : std::string("holder unknown");
      while (!who.empty() && (who.back() == '\n' || who.back() == '\r')) who.pop_back();
      ::close(fd_);
      fd_ = -1;
      throw FolderBusy(dir.string() + ": another pbf run is writing into this folder (" + who +
                       "); wait for it to end or choose another output folder");
    }
    unsupported_ = path.string() + ": cannot lock (" + std::strerror(err) +
                   "): this file system does not support locks, so nothing stops two runs writing into " +
                   dir.string() + " at once";
    return;
  }
  const std::time_t now = std::time(nullptr);
  char since[32] = {};
  std::strftime(since, sizeof since, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  const std::string who = "pid " + std::to_string(::getpid()) + " on host " + host_name() + " since " + since + "\n";
  if (::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, who.data(), who.size(), 0) < 0) {
    // The holder's name is a courtesy to whoever finds the folder busy; the lock is what counts.
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

std::string manifest_path(const fs::path& dir, const fs::path& path) {
  fs::path base = dir.lexically_normal();
  if (!base.has_filename() && base.has_parent_path()) base = base.parent_path();  // "out/x/" -> "out/x"
  return path.lexically_normal().lexically_relative(base).generic_string();
}

Manifest Manifest::load(const fs::path& dir) {
  Manifest m;
  m.dir_ = dir;
  // Post-processing records first, run.txt last: a run's record of a path is the newer one (a
  // fresh run removes, and then may write again, what post-processing wrote for another version).
  std::vector<fs::path> sources;
  std::error_code ec;
  for (fs::directory_iterator it(bookkeeping(dir) / "files", ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".txt") sources.push_back(it->path());
  std::sort(sources.begin(), sources.end());
  sources.push_back(run_manifest(dir));
  for (const fs::path& source : sources) {
    for (const std::string& line : complete_lines(source)) {
      std::istringstream in(line);
      std::string kind, hash_text;
      std::uint64_t hash = 0;
      if (!(in >> kind >> hash_text) || !parse_hash(hash_text, hash)) continue;
      if (kind == "file") {
        std::string path;
        in >> std::ws;
        std::getline(in, path);
        if (!path.empty()) m.files_[path] = hash;
      } else if (kind == "done") {
        int first = 0, last = 0;
        if (in >> first >> last) m.done_.push_back({hash, {first, last}});
      }
    }
  }
  return m;
}

std::optional<std::uint64_t> Manifest::hash_of(const std::string& path) const {
  const auto it = files_.find(path);
  if (it == files_.end()) return std::nullopt;
  return it->second;
}

bool Manifest::done(std::uint64_t hash, int first, int last) const {
  // Finished ranges of this scene, joined: chunks 0:10 and 10:20 together finish 0..20.
  std::vector<std::pair<int, int>> ranges;
  for (const auto& [h, range] : done_)
    if (h == hash) ranges.push_back(range);
  std::sort(ranges.begin(), ranges.end());
  long long covered = static_cast<long long>(first) - 1;  // frames first..covered are finished
  for (const auto& [a, b] : ranges)
    if (a <= covered + 1 && b > covered) covered = b;
  return covered >= last;
}

void Manifest::record_run_files(const std::vector<std::string>& paths, std::uint64_t hash) {
  std::string text;
  for (const std::string& p : paths) {
    if (hash_of(p) == hash) continue;  // listed already: a frame written again, scene.yaml
    text += file_line(hash, p);
    files_[p] = hash;
  }
  if (!text.empty()) append_synced(run_manifest(dir_), text);
}

void Manifest::record_done(std::uint64_t hash, int first, int last) {
  append_synced(run_manifest(dir_), "done " + hex(hash, 16) + " " + std::to_string(first) + " " +
                                        std::to_string(last) + "\n");
  done_.push_back({hash, {first, last}});
}

void Manifest::compact(std::uint64_t hash) {
  std::string text;
  for (auto it = files_.begin(); it != files_.end();) {
    std::error_code ec;
    if (fs::exists(fs::symlink_status(dir_ / it->first, ec))) {
      text += file_line(it->second, it->first);
      ++it;
    } else {
      it = files_.erase(it);
    }
  }
  std::vector<std::pair<std::uint64_t, std::pair<int, int>>> kept;
  for (const auto& d : done_)
    if (d.first == hash) {
      kept.push_back(d);
      text += "done " + hex(d.first, 16) + " " + std::to_string(d.second.first) + " " +
              std::to_string(d.second.second) + "\n";
    }
  done_ = kept;
  write_text_atomically(run_manifest(dir_), text);
}

void Manifest::record_tool_file(const fs::path& dir, const std::string& tool, const std::string& path,
                                std::uint64_t hash) {
  append_synced(bookkeeping(dir) / "files" / (tool + "-" + process_tag() + ".txt"), file_line(hash, path));
}

std::size_t remove_stale_temporaries(const fs::path& folder, bool exclusive,
                                     const std::function<bool(const std::string&)>& is_ours) {
  std::size_t removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const std::size_t at = name.rfind(".tmp.");
    if (name.empty() || name[0] != '.' || at == std::string::npos || at < 2) continue;
    if (!is_ours(name.substr(1, at - 1))) continue;
    std::error_code type_ec;
    if (!it->is_regular_file(type_ec)) continue;
    bool stale = exclusive;
    if (!stale) {
      // <host tag>.<pid>.<random>: ours when the host tag is this host's and the pid is gone.
      const std::string suffix = name.substr(at + 5);
      const std::size_t dot1 = suffix.find('.'), dot2 = suffix.rfind('.');
      if (dot1 != std::string::npos && dot2 > dot1 && suffix.substr(0, dot1) == host_tag()) {
        const long pid = std::strtol(suffix.substr(dot1 + 1, dot2 - dot1 - 1).c_str(), nullptr, 10);
        stale = pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
      }
    }
    std::error_code remove_ec;
    if (stale && fs::remove(it->path(), remove_ec)) ++removed;
  }
  return removed;
}

}  // namespace pbf
