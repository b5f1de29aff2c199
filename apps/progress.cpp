#include "progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <iostream>

namespace pbf::app {

namespace {

std::string clock_text(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char text[32];
  std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  return text;
}

}  // namespace

Progress::Progress(bool quiet, bool json) : quiet_(quiet), json_(json), terminal_(!json && isatty(STDERR_FILENO) != 0) {}

void Progress::frame(const FrameReport& r) {
  if (quiet_) return;
  const int done = r.frame - r.first_frame + 1;
  const int total = r.last_frame - r.first_frame + 1;
  const double eta = done > 0 ? r.elapsed / done * (total - done) : 0;
  char line[512];
  if (json_) {
    std::snprintf(line, sizeof line,
                  "{\"frame\": %d, \"last_frame\": %d, \"time\": %.6f, \"steps_per_second\": %.3f, "
                  "\"seconds\": %.4f, \"elapsed\": %.3f, \"eta\": %.3f, \"particles\": %zu, "
                  "\"density_error\": %.5f, \"max_speed\": %.5f, \"kinetic_energy\": %.6g, "
                  "\"substeps\": %d, \"substeps_wanted\": %d, \"iterations_mean\": %.3f, \"iterations_max\": %d, "
                  "\"solve_error\": %.5f}\n",
                  r.frame, r.last_frame, r.sim_time, r.steps_per_second, r.seconds, r.elapsed, eta,
                  r.stats.particles, r.stats.density_error, r.stats.max_speed, r.stats.kinetic_energy,
                  r.stats.substeps, r.stats.substeps_wanted, r.stats.iterations_mean, r.stats.iterations_max,
                  r.stats.solve_error);
  } else if (terminal_) {
    const int width = 30;
    const int filled = total > 0 ? width * done / total : width;
    std::string bar(filled, '#');
    bar.resize(width, '.');
    std::snprintf(line, sizeof line, "\r[%s] frame %d/%d  t=%.3fs  %.1f steps/s  %d x %.1f it  ETA %s ", bar.c_str(),
                  r.frame, r.last_frame, r.sim_time, r.steps_per_second, r.stats.substeps, r.stats.iterations_mean,
                  clock_text(eta).c_str());
    bar_open_ = true;
  } else {
    std::snprintf(line, sizeof line,
                  "frame %d/%d t=%.4f s  %zu particles  %.1f steps/s  %.3f s  %d substeps x %.1f iterations (max %d)  "
                  "density error %.2f%%  max speed %.3f m/s\n",
                  r.frame, r.last_frame, r.sim_time, r.stats.particles, r.steps_per_second, r.seconds, r.stats.substeps,
                  r.stats.iterations_mean, r.stats.iterations_max, r.stats.density_error, r.stats.max_speed);
  }
  std::cerr << line << std::flush;
}

void Progress::note(const std::string& message) {
  if (!quiet_) print(message, "note");
}

void Progress::warning(const std::string& message) { print(message, "warning"); }

void Progress::print(const std::string& message, const char* kind) {
  if (bar_open_) std::cerr << "\n";
  bar_open_ = false;
  if (json_) {
    std::string escaped;
    for (char c : message) escaped += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
    std::cerr << "{\"" << kind << "\": \"" << escaped << "\"}\n";
  } else {
    std::cerr << "pbf: " << (std::string(kind) == "warning" ? "warning: " : "") << message << "\n";
  }
}

void Progress::finish() {
  if (bar_open_) std::cerr << "\n";
  bar_open_ = false;
}

}  // namespace pbf::app
