/// @file frame_files.cpp
/// @brief Frame sequence names `<name>.<FFFF>.<ext>` and finding which frames a folder holds.
#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <system_error>

#include "pbf/io.hpp"

namespace pbf {
/// -1 also for temporaries and "x.7.vtu" where the sequence has "x.0007.vtu".
int frame_of_file_name(const std::string& file_name, const std::string& name, const std::string& ext) {
  const std::string prefix = name + ".";
  const std::string suffix = "." + ext;
  if (file_name.size() <= prefix.size() + suffix.size()) return -1;
  if (file_name.compare(0, prefix.size(), prefix) != 0) return -1;
  if (file_name.compare(file_name.size() - suffix.size(), suffix.size(), suffix) != 0) return -1;

  const std::string digits = file_name.substr(prefix.size(), file_name.size() - prefix.size() - suffix.size());
  if (digits.size() > 9) return -1;  // beyond int; no simulation gets there
  if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) return -1;
  const int frame = std::stoi(digits);
  return frame_file_name(name, frame, ext) == file_name ? frame : -1;
}

std::string frame_file_name(const std::string& name, int frame, const std::string& ext) {
  if (frame < 0) throw std::invalid_argument("frame_file_name: negative frame " + std::to_string(frame));
  char number[16];
  std::snprintf(number, sizeof number, "%04d", frame);
  return name + "." + number + "." + ext;
}

std::vector<int> list_frames(const fs::path& dir, const std::string& name, const std::string& ext) {
  std::vector<int> frames;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code type_ec;
    if (!it->is_regular_file(type_ec)) continue;
    const int frame = frame_of_file_name(it->path().filename().string(), name, ext);
    if (frame >= 0) frames.push_back(frame);
  }
  if (ec && ec != std::errc::no_such_file_or_directory) {
    throw IoError(dir.string() + ": cannot list folder (" + ec.message() + ")");
  }
  std::sort(frames.begin(), frames.end());
  return frames;
}

}  // namespace pbf
