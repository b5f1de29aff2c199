/// @file atomic_file.cpp
/// @brief Write-to-temporary-then-rename, so a killed farm job never leaves a truncated file
/// under a final name. The temporary is `.<final name>.tmp.<host tag>.<pid>.<random>` in the same
/// folder: hidden, on the same file system (rename is atomic there), never matching a frame
/// pattern, and unique across hosts and containers sharing the folder (process_tag()).
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <system_error>

#include "pbf/io.hpp"
#include "pbf/output_folder.hpp"

namespace pbf {
namespace {

[[noreturn]] void throw_errno(const fs::path& path, const std::string& what, int err) {
  throw IoError(path.string() + ": " + what + " (" + std::strerror(err) + ")");
}

fs::path folder_of(const fs::path& file) {
  return file.has_parent_path() ? file.parent_path() : fs::path(".");
}

fs::path temp_path_for(const fs::path& final_path) {
  const std::string hidden = "." + final_path.filename().string() + ".tmp." + process_tag();
  return folder_of(final_path) / hidden;
}

void create_folder(const fs::path& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw_errno(folder, "cannot create folder", ec.value());
}

/// fsync on a descriptor opened read-only: enough on Linux to flush the file's data and
/// metadata, and the only way to open a folder. Folders on file systems that cannot sync them
/// answer EINVAL, which is not a failure of ours.
/// Failures are reported under `shown`: the final name, which the user knows, not the temporary.
void sync_to_disk(const fs::path& path, bool is_folder, const fs::path& shown) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (is_folder ? O_DIRECTORY : 0));
  if (fd < 0) throw_errno(shown, is_folder ? "cannot open folder to sync" : "cannot open to sync", errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0 && !(is_folder && err == EINVAL)) throw_errno(shown, "cannot sync to disk", err);
}

void remove_quietly(const fs::path& path) {
  std::error_code ignored;
  fs::remove(path, ignored);
}

}  // namespace

void write_atomically(const fs::path& final_path, const std::function<void(const fs::path& temp)>& write) {
  const fs::path folder = folder_of(final_path);
  create_folder(folder);
  const fs::path temp = temp_path_for(final_path);
  try {
    write(temp);
    sync_to_disk(temp, false, final_path);
    if (std::rename(temp.c_str(), final_path.c_str()) != 0) {
      throw_errno(final_path, "cannot rename " + temp.filename().string() + " onto it", errno);
    }
  } catch (...) {
    remove_quietly(temp);
    throw;
  }
  sync_to_disk(folder, true, folder);  // makes the rename itself durable
}

void write_text_atomically(const fs::path& final_path, const std::string& text) {
  write_atomically(final_path, [&](const fs::path& temp) {
    // Errors name the final file: the temporary is gone by the time the user reads the message.
    std::FILE* file = std::fopen(temp.c_str(), "wb");
    if (!file) throw_errno(final_path, "cannot create", errno);
    const bool written = std::fwrite(text.data(), 1, text.size(), file) == text.size();
    const int write_err = errno;
    const bool closed = std::fclose(file) == 0;
    if (!written) throw_errno(final_path, "cannot write", write_err);
    if (!closed) throw_errno(final_path, "cannot write", errno);
  });
}

}  // namespace pbf
