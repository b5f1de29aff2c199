/// @file pvd.cpp
/// @brief The ParaView time series `<name>.pvd`: a VTK XML "Collection" naming each frame's
/// VTU with its simulated time, so ParaView opens the whole run as one animated data set.
#include <charconv>
#include <cmath>
#include <string>

#include "pbf/io.hpp"

namespace pbf {
namespace {

/// Shortest text that reads back as exactly this double (locale-independent).
std::string exact_number(double value) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, value);
  return std::string(text, result.ptr);
}

/// Escapes the characters that may not appear inside a double-quoted XML attribute.
std::string xml_attribute(const std::string& raw) {
  std::string out;
  for (const char c : raw) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string data_set_line(const std::string& name, int frame, double fps, const std::string& ext) {
  return "    <DataSet timestep=\"" + exact_number(frame / fps) + "\" group=\"\" part=\"0\" file=\"" +
         xml_attribute(frame_file_name(name, frame, ext)) + "\"/>\n";
}

}  // namespace
void write_pvd_of(const fs::path& dir, const std::string& name, double fps, const std::vector<int>& frames,
                  const std::string& ext);

void write_pvd(const fs::path& dir, const std::string& name, double fps) {
  write_pvd(dir, name, fps, list_frames(dir, name, "vtu"));
}

void write_pvd(const fs::path& dir, const std::string& name, double fps, const std::string& ext) {
  write_pvd_of(dir, name, fps, list_frames(dir, name, ext), ext);
}

void write_pvd(const fs::path& dir, const std::string& name, double fps, const std::vector<int>& frames) {
  write_pvd_of(dir, name, fps, frames, "vtu");
}

void write_pvd_of(const fs::path& dir, const std::string& name, double fps, const std::vector<int>& frames,
                  const std::string& ext) {
  const fs::path pvd = dir / (name + ".pvd");
  if (!(fps > 0) || !std::isfinite(fps)) {
    throw IoError(pvd.string() + ": frame rate must be positive, got " + exact_number(fps));
  }
  std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const int frame : frames) xml += data_set_line(name, frame, fps, ext);
  xml +=
      "  </Collection>\n"
      "</VTKFile>\n";
  write_text_atomically(pvd, xml);
}

}  // namespace pbf
