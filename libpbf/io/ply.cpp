/// @file ply.cpp
/// @brief Particles and whitewater as binary little-endian PLY: one vertex per particle, in id
/// order. For tools without a VTU reader (Blender, Houdini's File SOP reads it too); VTK's
/// vtkPLYReader reads the positions.
///
/// Layouts (packed, no faces):
///   particles (32 bytes):  x y z vx vy vz density: float32;  id: uint32
///   whitewater (33 bytes): x y z vx vy vz: float32;  type: uint8 (0 spray, 1 foam, 2 bubble);
///                          age: float32 (s);  id: uint32
/// Header comments carry what the format has no place for: "pbf particles" or "pbf whitewater",
/// "frame F", "time T" (seconds, shortest round-trip text), and the units or the type codes.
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

/// One of the two files: its vertex record in file order, the comment naming it, the comment on
/// its values, and for refusals what it is called and its properties in words. A whitewater file
/// must say its kind: its first properties are a particle PLY's too.
struct Layout {
  std::vector<Property> vertex;
  std::size_t record_bytes;
  const char* kind;    ///< "comment pbf <kind>"
  const char* values;  ///< the last header comment
  const char* called;  ///< "expected pbf's <called> properties"
  const char* words;
  bool must_say_kind;
};

const Layout kParticles{{{"float", "x"}, {"float", "y"}, {"float", "z"}, {"float", "vx"}, {"float", "vy"},
                         {"float", "vz"}, {"float", "density"}, {"uint", "id"}},
                        8 * 4,
                        "particles",
                        "units m m/s kg/m^3",
                        "vertex",
                        "x y z vx vy vz density: float, id: uint",
                        false};
const Layout kWhitewater{{{"float", "x"}, {"float", "y"}, {"float", "z"}, {"float", "vx"}, {"float", "vy"},
                          {"float", "vz"}, {"uchar", "type"}, {"float", "age"}, {"uint", "id"}},
                         6 * 4 + 1 + 4 + 4,
                         "whitewater",
                         "type 0 spray, 1 foam, 2 bubble; age in s",
                         "whitewater",
                         "x y z vx vy vz: float, type: uchar, age: float, id: uint",
                         true};

/// Shortest text that reads back as the same double.
std::string shortest(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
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

/// The header and the packed records, written atomically.
void write_file(const Layout& layout, int frame, double time, std::size_t count, const std::vector<char>& body,
                const fs::path& path) {
  std::string header = "ply\nformat binary_little_endian 1.0\n";
  header += std::string("comment pbf ") + layout.kind + "\n";
  header += "comment frame " + std::to_string(frame) + "\n";
  header += "comment time " + shortest(time) + "\n";
  header += std::string("comment ") + layout.values + "\n";
  header += "element vertex " + std::to_string(count) + "\n";
  for (const Property& p : layout.vertex) header += std::string("property ") + p.type + " " + p.name + "\n";
  header += "end_header\n";
  write_atomically(path, [&](const fs::path& temp) {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(body.data(), static_cast<std::streamsize>(body.size()));
    out.close();
    if (!out) throw IoError(path.string() + ": cannot write PLY (" + std::strerror(errno) + ")");
  });
}

struct Records {
  std::vector<char> bytes;  ///< count x layout.record_bytes
  std::size_t count = 0;
  double time = 0;  ///< from "comment time"
};

/// Reads a file of `layout`: its header checked line by line, then exactly its records.
Records read_file(const Layout& layout, const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_unreadable(path, std::strerror(errno));
  Records records;
  std::string line;
  std::getline(in, line);
  if (line != "ply") throw_unreadable(path, "not a PLY file");
  bool have_count = false, named = false;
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
      if (key == "time") words >> records.time;
      named = named || line == std::string("comment pbf ") + layout.kind;
    } else if (word == "element") {
      std::string name;
      words >> name >> records.count;
      if (name != "vertex" || have_count || !words) throw_unreadable(path, "expected one element vertex, got \"" + line + "\"");
      have_count = true;
    } else if (word == "property") {
      std::string type, name;
      words >> type >> name;
      if (property >= layout.vertex.size() || type != layout.vertex[property].type ||
          name != layout.vertex[property].name)
        throw_unreadable(path, std::string("expected pbf's ") + layout.called + " properties (" + layout.words +
                                   "), got \"" + line + "\"");
      ++property;
    } else {
      throw_unreadable(path, "unexpected header line \"" + line + "\"");
    }
  }
  if (!have_count || property != layout.vertex.size())
    throw_unreadable(path, std::string("header lacks pbf's ") + layout.called + " element");
  if (layout.must_say_kind && !named) throw_unreadable(path, std::string("no \"comment pbf ") + layout.kind + "\": not pbf's " + layout.kind);
  records.bytes.resize(records.count * layout.record_bytes);
  in.read(records.bytes.data(), static_cast<std::streamsize>(records.bytes.size()));
  if (static_cast<std::size_t>(in.gcount()) != records.bytes.size())
    throw_unreadable(path, "truncated: " + std::to_string(records.count) + " vertices announced, " +
                               std::to_string(in.gcount() / layout.record_bytes) + " present");
  return records;
}

}  // namespace

void write_ply(const ParticleFrame& frame, const fs::path& path) {
  const std::size_t n = frame.size();
  if (frame.positions.size() != 3 * n || frame.velocities.size() != 3 * n || frame.densities.size() != n)
    throw std::invalid_argument(path.string() + ": cannot write PLY (the frame's arrays disagree in size)");
  std::vector<char> body(n * kParticles.record_bytes);
  for (std::size_t i = 0; i < n; ++i) {
    char* r = body.data() + i * kParticles.record_bytes;
    std::memcpy(r, &frame.positions[3 * i], 12);
    std::memcpy(r + 12, &frame.velocities[3 * i], 12);
    std::memcpy(r + 24, &frame.densities[i], 4);
    std::memcpy(r + 28, &frame.ids[i], 4);
  }
  write_file(kParticles, frame.frame, frame.time, n, body, path);
}

ParticleFrame read_ply(const fs::path& path) {
  const Records records = read_file(kParticles, path);
  const std::size_t count = records.count;
  ParticleFrame frame;
  frame.frame = frame_number_from_name(path);
  frame.time = records.time;
  frame.positions.resize(3 * count);
  frame.velocities.resize(3 * count);
  frame.densities.resize(count);
  frame.ids.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const char* r = records.bytes.data() + i * kParticles.record_bytes;
    std::memcpy(&frame.positions[3 * i], r, 12);
    std::memcpy(&frame.velocities[3 * i], r + 12, 12);
    std::memcpy(&frame.densities[i], r + 24, 4);
    std::memcpy(&frame.ids[i], r + 28, 4);
  }
  return frame;
}

void write_whitewater_ply(const WhitewaterFrame& frame, const fs::path& path) {
  const std::size_t n = frame.size();
  if (frame.positions.size() != 3 * n || frame.velocities.size() != 3 * n || frame.types.size() != n ||
      frame.ages.size() != n)
    throw std::invalid_argument(path.string() + ": cannot write PLY (the whitewater frame's arrays disagree in size)");
  std::vector<char> body(n * kWhitewater.record_bytes);
  for (std::size_t i = 0; i < n; ++i) {
    char* r = body.data() + i * kWhitewater.record_bytes;
    std::memcpy(r, &frame.positions[3 * i], 12);
    std::memcpy(r + 12, &frame.velocities[3 * i], 12);
    std::memcpy(r + 24, &frame.types[i], 1);
    std::memcpy(r + 25, &frame.ages[i], 4);
    std::memcpy(r + 29, &frame.ids[i], 4);
  }
  write_file(kWhitewater, frame.frame, frame.time, n, body, path);
}

WhitewaterFrame read_whitewater_ply(const fs::path& path) {
  const Records records = read_file(kWhitewater, path);
  const std::size_t count = records.count;
  WhitewaterFrame frame;
  frame.frame = frame_number_from_name(path);
  frame.time = records.time;
  frame.positions.resize(3 * count);
  frame.velocities.resize(3 * count);
  frame.types.resize(count);
  frame.ages.resize(count);
  frame.ids.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const char* r = records.bytes.data() + i * kWhitewater.record_bytes;
    std::memcpy(&frame.positions[3 * i], r, 12);
    std::memcpy(&frame.velocities[3 * i], r + 12, 12);
    std::memcpy(&frame.types[i], r + 24, 1);
    std::memcpy(&frame.ages[i], r + 25, 4);
    std::memcpy(&frame.ids[i], r + 29, 4);
  }
  return frame;
}

}  // namespace pbf
