/// @file stats_csv.cpp
/// @brief stats.csv: one row per frame. A run rewrites it atomically (ordered by frame) at its
/// start, now and then, and at its end, and appends one row per frame in between, so a frame
/// costs the same at frame 5,000 as at frame 1. Loading an existing table lets a resumed job
/// keep the rows of earlier chunks.
///
/// Numbers are written with 9 significant digits by std::to_chars and read by std::from_chars:
/// independent of the C locale, and a table that is loaded and written again is unchanged.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "pbf/io.hpp"

namespace pbf {
namespace {

constexpr int kDigits = 9;

/// The columns in file order: a name and the row's field. `seconds` (wall clock) stays last, so
/// tools comparing runs can drop it.
struct Column {
  const char* name;
  double FrameStats::*real = nullptr;
  int FrameStats::*integer = nullptr;
  std::size_t FrameStats::*count = nullptr;
};
const Column kColumns[] = {
    {"frame", nullptr, &FrameStats::frame},
    {"time", &FrameStats::time},
    {"particles", nullptr, nullptr, &FrameStats::particles},
    {"density_error", &FrameStats::density_error},
    {"max_speed", &FrameStats::max_speed},
    {"kinetic_energy", &FrameStats::kinetic_energy},
    {"potential_energy", &FrameStats::potential_energy},
    {"substeps", nullptr, &FrameStats::substeps},
    {"iterations_mean", &FrameStats::iterations_mean},
    {"iterations_max", nullptr, &FrameStats::iterations_max},
    {"solve_error", &FrameStats::solve_error},
    {"seconds", &FrameStats::seconds},
};
constexpr std::size_t kColumnCount = sizeof kColumns / sizeof kColumns[0];

std::string header() {
  std::string text;
  for (const Column& c : kColumns) (text += c.name) += ',';
  text.back() = '\n';
  return text;
}

/// Appends value and a comma.
void append_field(std::string& line, double value) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, value, std::chars_format::general, kDigits);
  line.append(text, result.ptr) += ',';
}

template <class Integer>
void append_field(std::string& line, Integer value) {
  char text[24];
  const auto result = std::to_chars(text, text + sizeof text, value);
  line.append(text, result.ptr) += ',';
}

std::string csv_line(const FrameStats& row) {
  std::string line;
  for (const Column& c : kColumns) {
    if (c.real) append_field(line, row.*c.real);
    else if (c.integer) append_field(line, row.*c.integer);
    else append_field(line, row.*c.count);
  }
  line.back() = '\n';
  return line;
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> fields(1);
  for (const char c : line) {
    if (c == ',') fields.emplace_back();
    else fields.back() += c;
  }
  return fields;
}

/// Parses the whole field as a T; false on anything else (empty, trailing text, out of range).
template <class T>
bool parse_field(const std::string& field, T& value) {
  const char* end = field.data() + field.size();
  const auto result = std::from_chars(field.data(), end, value);
  return result.ec == std::errc() && result.ptr == end;
}

bool parse_row(const std::string& line, FrameStats& row) {
  const std::vector<std::string> f = split_commas(line);
  if (f.size() != kColumnCount) return false;
  for (std::size_t k = 0; k < kColumnCount; ++k) {
    const Column& c = kColumns[k];
    const bool ok = c.real ? parse_field(f[k], row.*c.real)
                           : c.integer ? parse_field(f[k], row.*c.integer) : parse_field(f[k], row.*c.count);
    if (!ok) return false;
  }
  return true;
}

[[noreturn]] void throw_malformed(const fs::path& path, int line_number, const std::string& what) {
  throw IoError(path.string() + ":" + std::to_string(line_number) + ": " + what);
}

}  // namespace

StatsTable StatsTable::load(const fs::path& path) {
  StatsTable table;
  std::error_code ec;
  if (!fs::exists(path, ec)) return table;
  // A FIFO would block the open and /dev/zero never end: only a regular file is read.
  if (!fs::is_regular_file(path, ec)) throw IoError(path.string() + ": cannot read stats table (not a regular file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string() + ": cannot open stats table");

  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError(path.string() + ": cannot read stats table");
  std::istringstream lines(text);
  const bool complete = text.empty() || text.back() == '\n';
  std::string line;
  int line_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    const bool last_and_cut = !complete && lines.peek() == std::char_traits<char>::eof();
    if (!line.empty() && line.back() == '\r') line.pop_back();  // edited on Windows
    if (line_number == 1) {
      const std::string expected = header().substr(0, header().size() - 1);
      if (line != expected) throw_malformed(path, 1, "expected the header \"" + expected + "\"");
      continue;
    }
    if (line.empty()) continue;
    FrameStats row;
    if (!parse_row(line, row)) {
      if (last_and_cut) break;  // a row whose append was cut short
      throw_malformed(path, line_number, "expected " + std::to_string(kColumnCount) + " numbers: \"" + line + "\"");
    }
    table.upsert(row);
  }
  return table;
}

void StatsTable::upsert(const FrameStats& row) {
  const auto at = std::lower_bound(rows_.begin(), rows_.end(), row.frame,
                                   [](const FrameStats& r, int frame) { return r.frame < frame; });
  if (at != rows_.end() && at->frame == row.frame) *at = row;
  else rows_.insert(at, row);
}

void StatsTable::erase_after(int frame) {
  const auto later = std::upper_bound(rows_.begin(), rows_.end(), frame,
                                      [](int f, const FrameStats& r) { return f < r.frame; });
  rows_.erase(later, rows_.end());
}

void StatsTable::write(const fs::path& path) const {
  std::string text = header();
  for (const FrameStats& row : rows_) text += csv_line(row);
  write_text_atomically(path, text);
}

}  // namespace pbf

namespace pbf {

void StatsTable::append(const fs::path& path, const FrameStats& row) {
  const std::string line = csv_line(row);
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) throw IoError(path.string() + ": cannot open to append a row (" + std::strerror(errno) + ")");
  struct stat before {};
  ::fstat(fd, &before);
  const ssize_t n = ::write(fd, line.data(), line.size());
  const int err = n < 0 ? errno : ENOSPC;
  if (n != static_cast<ssize_t>(line.size())) {
    if (::ftruncate(fd, before.st_size) != 0) {
    }
    ::close(fd);
    throw IoError(path.string() + ": cannot append a row (" + std::strerror(err) + ")");
  }
  const int rc = ::fsync(fd);
  const int sync_err = errno;
  ::close(fd);
  if (rc != 0) throw IoError(path.string() + ": cannot sync to disk (" + std::strerror(sync_err) + ")");
}

}  // namespace pbf
