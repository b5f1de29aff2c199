/// @file ply.cpp
/// @brief Particles as binary little-endian PLY: one vertex per particle, in id order, with
/// position, velocity, density and id. For tools without a VTU reader (Blender, Houdini's
/// File SOP reads it too); VTK's vtkPLYReader reads the positions.
///
/// Layout (32 bytes per vertex, no faces):
///   x y z vx vy vz density: float32;  id: uint32
/// Header comments carry what the format has no place for: "pbf <version>", "frame F",
/// "time T" (seconds, shortest round-trip text), "units m m/s kg/m^3".
#include <array>
#include <charconv>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "pbf/io.hpp"

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "write_ply/read_ply copy floats as they are in memory: a little-endian host is assumed"
#endif

namespace pbf {
namespace {

struct Property {
  const char* type;
  const char* name;
};

// The vertex record, in file order.
constexpr std::array<Property, 8> kVertex = {{{"float", "x"},
                                              {"float", "y"},
                                              {"float", "z"},
                                              {"float", "vx"},
                                              {"float", "vy"},
                                              {"float", "vz"},
                                              {"float", "density"},
                                              {"uint", "id"}}};
constexpr std::size_t kRecordBytes = 8 * 4;

/// Shortest text that reads back as the same double.
std::string shortest(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

std::string header_of(const ParticleFrame& frame) {
  std::string h = "ply\nformat binary_little_endian 1.0\n";
  h += "comment pbf particles\n";
  h += "comment frame " + std::to_string(frame.frame) + "\n";
  h += "comment time " + shortest(frame.time) + "\n";
  h += "comment units m m/s kg/m^3\n";
  h += "element vertex " + std::to_string(frame.size()) + "\n";
  for (const Property& p : kVertex) h += std::string("property ") + p.type + " " + p.name + "\n";
  return h + "end_header\n";
}

[[noreturn]] void throw_unreadable(const fs::path& path, const std::string& why) {
  throw IoError(path.string() + ": cannot read PLY (" + why + ")");
}

/// "dam_break.0007.ply" -> 7; 0 when the name does not end in .<digits>.ply.
int frame_number_from_name(const fs::path& path) {
  const std::string number = path.stem().extension().string();
  if (number.size() < 2 || number.size() > 10) return 0;
  for (std::size_t i = 1; i < number.size(); ++i)
    if (number[i] < '0' || number[i] > '9') return 0;
  return std::stoi(number.substr(1));
}

}  // namespace

void write_ply(const ParticleFrame& frame, const fs::path& path) {
  const std::size_t n = frame.size();
  if (frame.positions.size() != 3 * n || frame.velocities.size() != 3 * n || frame.densities.size() != n)
    throw std::invalid_argument(path.string() + ": cannot write PLY (the frame's arrays disagree in size)");
  std::vector<char> body(n * kRecordBytes);
  for (std::size_t i = 0; i < n; ++i) {
    char* r = body.data() + i * kRecordBytes;
    std::memcpy(r, &frame.positions[3 * i], 12);
    std::memcpy(r + 12, &frame.velocities[3 * i], 12);
    std::memcpy(r + 24, &frame.densities[i], 4);
    std::memcpy(r + 28, &frame.ids[i], 4);
  }
  const std::string header = header_of(frame);
  write_atomically(path, [&](const fs::path& temp) {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(body.data(), static_cast<std::streamsize>(body.size()));
    out.close();
    if (!out) throw IoError(path.string() + ": cannot write PLY (" + std::strerror(errno) + ")");
  });
}

// Whitewater: x y z vx vy vz float, type uchar (0 spray, 1 foam, 2 bubble), age float, id uint;
// 33 bytes a vertex, packed.
constexpr std::size_t kWhitewaterRecordBytes = 6 * 4 + 1 + 4 + 4;

void write_whitewater_ply(const WhitewaterFrame& frame, const fs::path& path) {
  const std::size_t n = frame.size();
  if (frame.positions.size() != 3 * n || frame.velocities.size() != 3 * n || frame.types.size() != n ||
      frame.ages.size() != n)
    throw std::invalid_argument(path.string() + ": cannot write PLY (the whitewater frame's arrays disagree in size)");
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment pbf whitewater\n";
  header += "comment frame " + std::to_string(frame.frame) + "\n";
  header += "comment time " + shortest(frame.time) + "\n";
  header += "comment type 0 spray, 1 foam, 2 bubble; age in s\n";
  header += "element vertex " + std::to_string(n) + "\n";
  for (const char* p : {"x", "y", "z", "vx", "vy", "vz"}) header += std::string("property float ") + p + "\n";
  header += "property uchar type\nproperty float age\nproperty uint id\nend_header\n";
  std::vector<char> body(n * kWhitewaterRecordBytes);
  for (std::size_t i = 0; i < n; ++i) {
    char* r = body.data() + i * kWhitewaterRecordBytes;
    std::memcpy(r, &frame.positions[3 * i], 12);
    std::memcpy(r + 12, &frame.velocities[3 * i], 12);
    std::memcpy(r + 24, &frame.types[i], 1);
    std::memcpy(r + 25, &frame.ages[i], 4);
    std::memcpy(r + 29, &frame.ids[i], 4);
  }
  write_atomically(path, [&](const fs::path& temp) {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(body.data(), static_cast<std::streamsize>(body.size()));
    out.close();
    if (!out) throw IoError(path.string() + ": cannot write PLY (" + std::strerror(errno) + ")");
  });
}

WhitewaterFrame read_whitewater_ply(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_unreadable(path, std::strerror(errno));
  WhitewaterFrame frame;
  frame.frame = frame_number_from_name(path);
  const std::string expected_properties =
      "property float x\nproperty float y\nproperty float z\nproperty float vx\nproperty float vy\n"
      "property float vz\nproperty uchar type\nproperty float age\nproperty uint id\n";
  std::string line, properties;
  std::size_t count = 0;
  bool have_count = false, is_whitewater = false;
  std::getline(in, line);
  if (line != "ply") throw_unreadable(path, "not a PLY file");
  for (;;) {
    if (!std::getline(in, line) || in.eof()) throw_unreadable(path, "truncated header: no end_header");
    if (line == "end_header") break;
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "format") {
      if (line != "format binary_little_endian 1.0")
        throw_unreadable(path, "expected format binary_little_endian 1.0, got \"" + line + "\"");
    } else if (word == "comment") {
      std::string key;
      words >> key;
      if (key == "time") words >> frame.time;
      if (line == "comment pbf whitewater") is_whitewater = true;
    } else if (word == "element") {
      std::string name;
      words >> name >> count;
      if (name != "vertex" || have_count || !words) throw_unreadable(path, "expected one element vertex, got \"" + line + "\"");
      have_count = true;
    } else if (word == "property") {
      properties += line + "\n";
    } else {
      throw_unreadable(path, "unexpected header line \"" + line + "\"");
    }
  }
  if (!is_whitewater || !have_count || properties != expected_properties)
    throw_unreadable(path, "not pbf's whitewater layout (comment pbf whitewater; x y z vx vy vz float, type uchar, "
                           "age float, id uint)");
  std::vector<char> body(count * kWhitewaterRecordBytes);
  in.read(body.data(), static_cast<std::streamsize>(body.size()));
  if (static_cast<std::size_t>(in.gcount()) != body.size())
    throw_unreadable(path, "truncated: " + std::to_string(count) + " vertices announced, " +
                               std::to_string(in.gcount() / kWhitewaterRecordBytes) + " present");
  frame.positions.resize(3 * count);
  frame.velocities.resize(3 * count);
  frame.types.resize(count);
  frame.ages.resize(count);
  frame.ids.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const char* r = body.data() + i * kWhitewaterRecordBytes;
    std::memcpy(&frame.positions[3 * i], r, 12);
    std::memcpy(&frame.velocities[3 * i], r + 12, 12);
    std::memcpy(&frame.types[i], r + 24, 1);
    std::memcpy(&frame.ages[i], r + 25, 4);
    std::memcpy(&frame.ids[i], r + 29, 4);
  }
  return frame;
}

ParticleFrame read_ply(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_unreadable(path, std::strerror(errno));
  ParticleFrame frame;
  frame.frame = frame_number_from_name(path);
  std::string line;
  std::getline(in, line);
  if (line != "ply") throw_unreadable(path, "not a PLY file");
  std::size_t count = 0;
  bool have_count = false;
  std::size_t property = 0;
  for (;;) {
    // A line cut off by the end of the file (no newline) is a truncated header too.
    if (!std::getline(in, line) || in.eof()) throw_unreadable(path, "truncated header: no end_header");
    if (line == "end_header") break;
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "format") {
      if (line != "format binary_little_endian 1.0")
        throw_unreadable(path, "expected format binary_little_endian 1.0, got \"" + line + "\"");
    } else if (word == "comment") {
      std::string key;
      words >> key;
      if (key == "time") words >> frame.time;
    } else if (word == "element") {
      std::string name;
      words >> name >> count;
      if (name != "vertex" || have_count || !words) throw_unreadable(path, "expected one element vertex, got \"" + line + "\"");
      have_count = true;
    } else if (word == "property") {
      std::string type, name;
      words >> type >> name;
      if (property >= kVertex.size() || type != kVertex[property].type || name != kVertex[property].name)
        throw_unreadable(path, "expected pbf's vertex properties (x y z vx vy vz density: float, id: uint), got \"" +
                                   line + "\"");
      ++property;
    } else {
      throw_unreadable(path, "unexpected header line \"" + line + "\"");
    }
  }
  if (!have_count || property != kVertex.size()) throw_unreadable(path, "header lacks pbf's vertex element");
  std::vector<char> body(count * kRecordBytes);
  in.read(body.data(), static_cast<std::streamsize>(body.size()));
  if (static_cast<std::size_t>(in.gcount()) != body.size())
    throw_unreadable(path, "truncated: " + std::to_string(count) + " vertices announced, " +
                               std::to_string(in.gcount() / kRecordBytes) + " present");
  frame.positions.resize(3 * count);
  frame.velocities.resize(3 * count);
  frame.densities.resize(count);
  frame.ids.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const char* r = body.data() + i * kRecordBytes;
    std::memcpy(&frame.positions[3 * i], r, 12);
    std::memcpy(&frame.velocities[3 * i], r + 12, 12);
    std::memcpy(&frame.densities[i], r + 24, 4);
    std::memcpy(&frame.ids[i], r + 28, 4);
  }
  return frame;
}

}  // namespace pbf
