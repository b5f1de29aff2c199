// Checkpoint file (.pbfck), little-endian:
//   "PBFCKPT\0"  u32 version  u32 particle count n  u64 scene hash  i32 frame  u32 reserved  u64 steps
//   3 x (u32 length, bytes): device name, driver, build (see DeviceRecord)
//   u32 next id  u32 emitter count m  u64 batches emitted[m]
//   u32 whitewater count w  u32 whitewater next id  u32 whitewater dropped        (version 4)
//   f32 positions[4n]  f32 velocities[4n]  f32 densities[n]  u32 ids[n]
//   f32 whitewater positions[4w] (x y z age)  f32 whitewater velocities[4w] (vx vy vz type)
//   u32 whitewater ids[w]                                                          (version 4)
//   u64 FNV-1a of every byte before it
//
// The checksum finds corruption; it proves nothing about the content. So reading checks the
// header against the file's size (and the scene's particle count) before allocating, then the
// state itself (validate_state), and turns every failure into a CheckpointError, so that the
// runner can fall back to an older checkpoint.
#include "pbf/checkpoint.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <new>
#include <string_view>
#include <system_error>

#include "pbf/hash.hpp"
#include "pbf/io.hpp"

namespace pbf {

namespace {

constexpr char kMagic[8] = {'P', 'B', 'F', 'C', 'K', 'P', 'T', '\0'};
constexpr std::uint32_t kVersion = 4;  // 3: next id and emitter progress (emitters and sinks); 4: whitewater
constexpr std::uint32_t kOldestVersion = 3;  // read as without whitewater
constexpr std::size_t kFixedHeader = 8 + 4 + 4 + 8 + 4 + 4 + 8;
constexpr std::uint32_t kMaxText = 4096;  ///< bound on each DeviceRecord string
constexpr std::size_t kBytesPerParticle = 4 * 4 + 4 * 4 + 4 + 4;
constexpr std::size_t kBytesPerWhitewater = 4 * 4 + 4 * 4 + 4;
constexpr std::uint32_t kMaxEmitters = scene_limits::kMaxEmitters;

class Writer {
 public:
  template <class T>
  void put(const T& value) { append(&value, sizeof(T)); }
  template <class T>
  void put_array(const std::vector<T>& values) { append(values.data(), sizeof(T) * values.size()); }
  void put_text(const std::string& text) {
    const std::string bounded = text.substr(0, kMaxText);
    put(static_cast<std::uint32_t>(bounded.size()));
    append(bounded.data(), bounded.size());
  }
  const std::string& bytes() const { return bytes_; }

 private:
  void append(const void* p, std::size_t n) { bytes_.append(static_cast<const char*>(p), n); }
  std::string bytes_;
};

class Reader {
 public:
  Reader(const std::string& bytes, const std::string& path) : bytes_(bytes), path_(path) {}
  template <class T>
  T get() {
    T value;
    take(&value, sizeof(T));
    return value;
  }
  template <class T>
  void get_array(std::vector<T>& values, std::size_t n) {
    if ((bytes_.size() - offset_) / sizeof(T) < n) throw CheckpointError(path_ + ": checkpoint is truncated");
    values.resize(n);
    take(values.data(), sizeof(T) * n);
  }
  std::string get_text() {
    const auto n = get<std::uint32_t>();
    if (n > kMaxText || bytes_.size() - offset_ < n) throw CheckpointError(path_ + ": checkpoint header is corrupt");
    std::string text(bytes_.data() + offset_, n);
    offset_ += n;
    return text;
  }
  std::size_t offset() const { return offset_; }

 private:
  void take(void* p, std::size_t n) {
    if (bytes_.size() - offset_ < n) throw CheckpointError(path_ + ": checkpoint is truncated");
    if (n == 0) return;  // an empty array's data() may be null, which memcpy must not get
    std::memcpy(p, bytes_.data() + offset_, n);
    offset_ += n;
  }
  const std::string& bytes_;
  std::string path_;
  std::size_t offset_ = 0;
};

/// Reads exactly `size` bytes from the start of the file.
std::string read_bytes(const std::filesystem::path& path, std::size_t size) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path.string() + ": cannot open checkpoint");
  std::string bytes(size, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::size_t>(in.gcount()) != size) throw CheckpointError(path.string() + ": checkpoint is truncated");
  return bytes;
}

Checkpoint parse_checkpoint(const std::filesystem::path& path, std::optional<std::size_t> capacity) {
  const std::string name = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);  // follows symlinks: /dev/zero is no checkpoint
  if (ec || !std::filesystem::exists(status)) throw CheckpointError(name + ": cannot open checkpoint (not found)");
  if (!std::filesystem::is_regular_file(status)) throw CheckpointError(name + ": not a regular file");
  const std::uintmax_t file_size = std::filesystem::file_size(path, ec);
  if (ec) throw CheckpointError(name + ": cannot read checkpoint size (" + ec.message() + ")");
  if (file_size < kFixedHeader + 3 * 4 + sizeof(std::uint64_t)) throw CheckpointError(name + ": not a pbf checkpoint");

  // The header first: it must say how large the file is before the file is read.
  const std::size_t longest_head = kFixedHeader + 3 * (4 + kMaxText) + 8 + 8 * kMaxEmitters + 12;
  const std::string head =
      read_bytes(path, longest_head < file_size ? longest_head : static_cast<std::size_t>(file_size));
  if (std::memcmp(head.data(), kMagic, sizeof kMagic) != 0) throw CheckpointError(name + ": not a pbf checkpoint");
  Reader h(head, name);
  h.get<std::array<char, 8>>();
  const auto version = h.get<std::uint32_t>();
  if (version < kOldestVersion || version > kVersion)
    throw CheckpointError(name + ": checkpoint version " + std::to_string(version) + ", this pbf reads versions " +
                          std::to_string(kOldestVersion) + " to " + std::to_string(kVersion));
  const std::uint64_t n = h.get<std::uint32_t>();
  if (capacity && n > *capacity)
    throw CheckpointError(name + ": checkpoint holds " + std::to_string(n) + " particles, the scene holds at most " +
                          std::to_string(*capacity) + " (solver.max_particles)");
  h.get<std::uint64_t>();
  h.get<std::int32_t>();
  h.get<std::uint32_t>();
  h.get<std::uint64_t>();
  for (int i = 0; i < 3; ++i) h.get_text();
  h.get<std::uint32_t>();
  const std::uint64_t emitters = h.get<std::uint32_t>();
  if (emitters > kMaxEmitters) throw CheckpointError(name + ": checkpoint header is corrupt (emitter count)");
  std::vector<std::uint64_t> emitted;
  h.get_array(emitted, emitters);
  std::uint64_t white = 0;
  if (version >= 4) {
    white = h.get<std::uint32_t>();
    h.get<std::uint32_t>();  // whitewater next id
    h.get<std::uint32_t>();  // dropped
  }
  const std::uint64_t expected =
      h.offset() + n * kBytesPerParticle + white * kBytesPerWhitewater + sizeof(std::uint64_t);
  if (expected != file_size)
    throw CheckpointError(name + ": checkpoint is " + std::to_string(file_size) + " bytes, its header (" +
                          std::to_string(n) + " particles) says " + std::to_string(expected));

  const std::string bytes = read_bytes(path, static_cast<std::size_t>(file_size));
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - sizeof stored, sizeof stored);
  if (fnv1a64(std::string_view(bytes.data(), bytes.size() - sizeof stored)) != stored)
    throw CheckpointError(name + ": checkpoint is corrupt (checksum mismatch)");

  Reader r(bytes, name);
  r.get<std::array<char, 8>>();
  r.get<std::uint32_t>();
  r.get<std::uint32_t>();
  Checkpoint c;
  c.scene_hash = r.get<std::uint64_t>();
  c.frame = r.get<std::int32_t>();
  r.get<std::uint32_t>();
  c.state.steps = r.get<std::uint64_t>();
  c.made_by.device = r.get_text();
  c.made_by.driver = r.get_text();
  c.made_by.build = r.get_text();
  c.state.next_id = r.get<std::uint32_t>();
  r.get_array(c.state.emitted, r.get<std::uint32_t>());
  if (version >= 4) {
    r.get<std::uint32_t>();  // white, read with the header
    c.state.white_next_id = r.get<std::uint32_t>();
    c.state.white_dropped = r.get<std::uint32_t>();
  }
  r.get_array(c.state.positions, 4 * n);
  r.get_array(c.state.velocities, 4 * n);
  r.get_array(c.state.densities, n);
  r.get_array(c.state.ids, n);
  r.get_array(c.state.white_positions, 4 * white);
  r.get_array(c.state.white_velocities, 4 * white);
  r.get_array(c.state.white_ids, white);
  if (r.offset() + sizeof stored != bytes.size()) throw CheckpointError(name + ": checkpoint has trailing bytes");
  if (c.frame < 0) throw CheckpointError(name + ": checkpoint holds negative frame " + std::to_string(c.frame));
  validate_state(c.state, n, name);
  return c;
}

}  // namespace

Scene physics_of(const Scene& scene) {
  Scene physics = scene;
  physics.source.clear();
  physics.output = OutputSettings{};
  physics.output.fps = scene.output.fps;
  physics.solver.max_particles = 0;  // the capacity changes no result: a chunk may raise it
  return physics;
}

std::uint64_t scene_hash(const Scene& scene) {
  return fnv1a64(to_yaml(physics_of(scene)));
}

void validate_state(const SolverState& s, std::size_t n, const std::string& where) {
  const auto check_size = [&](std::size_t size, std::size_t per_particle, const char* what) {
    if (size != per_particle * n)
      throw CheckpointError(where + ": " + what + " holds " + std::to_string(size) + " values, expected " +
                            std::to_string(per_particle * n) + " for " + std::to_string(n) + " particles");
  };
  const auto check_finite = [&](const std::vector<float>& values, const char* what) {
    for (std::size_t i = 0; i < values.size(); ++i)
      if (!std::isfinite(values[i]))
        throw CheckpointError(where + ": " + what + " of slot " + std::to_string(i / (values.size() / n)) +
                              " is not finite");
  };
  check_size(s.positions.size(), 4, "positions");
  check_size(s.velocities.size(), 4, "velocities");
  check_size(s.densities.size(), 1, "densities");
  check_size(s.ids.size(), 1, "ids");
  check_finite(s.positions, "position");
  check_finite(s.velocities, "velocity");
  check_finite(s.densities, "density");
  if (n > s.next_id)
    throw CheckpointError(where + ": " + std::to_string(n) + " particles, but ids only up to " +
                          std::to_string(s.next_id) + " were given out");
  std::vector<bool> seen(s.next_id, false);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t id = s.ids[i];
    if (id >= s.next_id)
      throw CheckpointError(where + ": particle id " + std::to_string(id) + " in slot " + std::to_string(i) +
                            " is out of range (ids below " + std::to_string(s.next_id) + " were given out)");
    if (seen[id]) throw CheckpointError(where + ": particle id " + std::to_string(id) + " appears twice");
    seen[id] = true;
  }
  const std::size_t w = s.white_ids.size();
  if (s.white_positions.size() != 4 * w || s.white_velocities.size() != 4 * w)
    throw CheckpointError(where + ": whitewater arrays disagree in size");
  for (const std::vector<float>* values : {&s.white_positions, &s.white_velocities})
    for (float v : *values)
      if (!std::isfinite(v)) throw CheckpointError(where + ": a whitewater value is not finite");
  for (std::size_t i = 0; i < w; ++i) {
    if (s.white_ids[i] >= s.white_next_id)
      throw CheckpointError(where + ": whitewater id " + std::to_string(s.white_ids[i]) + " is out of range");
    const float type = s.white_velocities[4 * i + 3];
    if (type != 0 && type != 1 && type != 2)
      throw CheckpointError(where + ": whitewater particle " + std::to_string(i) + " has no type");
  }
}

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& c) {
  const std::size_t n = c.state.ids.size();
  Writer w;
  w.put(kMagic);
  w.put(kVersion);
  w.put(static_cast<std::uint32_t>(n));
  w.put(c.scene_hash);
  w.put(static_cast<std::int32_t>(c.frame));
  w.put(std::uint32_t{0});
  w.put(c.state.steps);
  w.put_text(c.made_by.device);
  w.put_text(c.made_by.driver);
  w.put_text(c.made_by.build);
  w.put(c.state.next_id);
  w.put(static_cast<std::uint32_t>(c.state.emitted.size()));
  w.put_array(c.state.emitted);
  w.put(static_cast<std::uint32_t>(c.state.white_ids.size()));
  w.put(c.state.white_next_id);
  w.put(c.state.white_dropped);
  w.put_array(c.state.positions);
  w.put_array(c.state.velocities);
  w.put_array(c.state.densities);
  w.put_array(c.state.ids);
  w.put_array(c.state.white_positions);
  w.put_array(c.state.white_velocities);
  w.put_array(c.state.white_ids);
  const std::uint64_t checksum = fnv1a64(w.bytes());
  w.put(checksum);
  write_text_atomically(path, w.bytes());  // failures name `path` and the reason
}

Checkpoint read_checkpoint(const std::filesystem::path& path, std::optional<std::size_t> capacity) {
  try {
    return parse_checkpoint(path, capacity);
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw CheckpointError(path.string() + ": checkpoint too large to read (out of memory)");
  } catch (const std::exception& e) {
    throw CheckpointError(path.string() + ": cannot read checkpoint (" + e.what() + ")");
  }
}

}  // namespace pbf
