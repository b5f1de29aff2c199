// Checkpoint file (.pbfck), little-endian:
//   "PBFCKPT\0"  u32 version  u32 particle count  u64 scene hash  i32 frame  u32 reserved  u64 steps
//   f32 positions[4n]  f32 velocities[4n]  f32 densities[n]  u32 ids[n]
//   u64 FNV-1a of every byte before it
#include "pbf/checkpoint.hpp"

#include <cstring>
#include <fstream>

#include "pbf/io.hpp"

namespace pbf {

namespace {

constexpr char kMagic[8] = {'P', 'B', 'F', 'C', 'K', 'P', 'T', '\0'};
constexpr std::uint32_t kVersion = 1;

std::uint64_t fnv1a(const char* data, std::size_t size, std::uint64_t hash = 14695981039346656037ull) {
  for (std::size_t i = 0; i < size; ++i) {
    hash ^= static_cast<unsigned char>(data[i]);
    hash *= 1099511628211ull;
  }
  return hash;
}

class Writer {
 public:
  template <class T>
  void put(const T& value) { append(&value, sizeof(T)); }
  template <class T>
  void put_array(const std::vector<T>& values) { append(values.data(), sizeof(T) * values.size()); }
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
    values.resize(n);
    take(values.data(), sizeof(T) * n);
  }
  std::size_t offset() const { return offset_; }

 private:
  void take(void* p, std::size_t n) {
    if (bytes_.size() - offset_ < n) throw CheckpointError(path_ + ": checkpoint is truncated");
    std::memcpy(p, bytes_.data() + offset_, n);
    offset_ += n;
  }
  const std::string& bytes_;
  std::string path_;
  std::size_t offset_ = 0;
};

}  // namespace

std::uint64_t scene_hash(const Scene& scene) {
  Scene physics = scene;
  physics.source.clear();
  physics.output = OutputSettings{};
  physics.output.fps = scene.output.fps;
  const std::string text = to_yaml(physics);
  return fnv1a(text.data(), text.size());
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
  w.put_array(c.state.positions);
  w.put_array(c.state.velocities);
  w.put_array(c.state.densities);
  w.put_array(c.state.ids);
  const std::uint64_t checksum = fnv1a(w.bytes().data(), w.bytes().size());
  w.put(checksum);
  write_text_atomically(path, w.bytes());  // failures name `path` and the reason
}

Checkpoint read_checkpoint(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(name + ": cannot open checkpoint");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < sizeof kMagic + sizeof(std::uint64_t) || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw CheckpointError(name + ": not a pbf checkpoint");
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - sizeof stored, sizeof stored);
  if (fnv1a(bytes.data(), bytes.size() - sizeof stored) != stored)
    throw CheckpointError(name + ": checkpoint is corrupt (checksum mismatch)");

  Reader r(bytes, name);
  r.get<std::array<char, 8>>();
  const auto version = r.get<std::uint32_t>();
  if (version != kVersion)
    throw CheckpointError(name + ": checkpoint version " + std::to_string(version) + ", this pbf reads version " +
                          std::to_string(kVersion));
  const std::size_t n = r.get<std::uint32_t>();
  Checkpoint c;
  c.scene_hash = r.get<std::uint64_t>();
  c.frame = r.get<std::int32_t>();
  r.get<std::uint32_t>();
  c.state.steps = r.get<std::uint64_t>();
  r.get_array(c.state.positions, 4 * n);
  r.get_array(c.state.velocities, 4 * n);
  r.get_array(c.state.densities, n);
  r.get_array(c.state.ids, n);
  if (r.offset() + sizeof stored != bytes.size()) throw CheckpointError(name + ": checkpoint has trailing bytes");
  return c;
}

}  // namespace pbf
