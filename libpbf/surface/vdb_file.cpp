/// @file vdb_file.cpp
/// @brief Grids -> .vdb file, written atomically and byte-for-byte reproducibly.
///
/// openvdb::io::File stamps every file it writes with a random UUID (readers use it to tell
/// whether a file changed since they cached it). That alone would make two identical frames
/// differ, so after writing, the UUID is replaced by one derived from the rest of the file's
/// bytes: still unique per content, as the readers need, and now reproducible.
#include <openvdb/io/File.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include "pbf/io.hpp"
#include "pbf/surface.hpp"

namespace pbf {
namespace {

// The header io::File writes (OpenVDB file format 224): int64 magic, uint32 file version,
// uint32 library major and minor, one byte "has grid offsets", then the UUID as 36 ASCII chars.
constexpr std::streamoff kUuidOffset = 8 + 4 + 4 + 4 + 1;
constexpr std::size_t kUuidLength = 36;

bool looks_like_uuid(const std::string& text) {
  if (text.size() != kUuidLength) return false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool dash_place = i == 8 || i == 13 || i == 18 || i == 23;
    const char c = text[i];
    const bool hex = (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
    if (dash_place ? c != '-' : !hex) return false;
  }
  return true;
}

/// Two 64-bit FNV-1a hashes (different offset bases) of the file without its UUID.
std::array<std::uint64_t, 2> hash_without_uuid(std::ifstream& in) {
  std::array<std::uint64_t, 2> h{0xcbf29ce484222325ull, 0x84222325cbf29ce4ull};
  constexpr std::uint64_t kPrime = 0x100000001b3ull;
  std::array<char, 1 << 16> chunk;
  std::streamoff at = 0;
  in.seekg(0);
  while (in) {
    in.read(chunk.data(), chunk.size());
    const std::streamsize got = in.gcount();
    for (std::streamsize i = 0; i < got; ++i, ++at) {
      if (at >= kUuidOffset && at < kUuidOffset + static_cast<std::streamoff>(kUuidLength)) continue;
      const auto byte = static_cast<unsigned char>(chunk[i]);
      h[0] = (h[0] ^ byte) * kPrime;
      h[1] = (h[1] ^ byte) * kPrime;
    }
  }
  return h;
}

/// RFC 9562 layout, version 8 ("custom"), variant 10.
std::string format_uuid(std::array<std::uint64_t, 2> h) {
  h[0] = (h[0] & ~(0xfull << 12)) | (0x8ull << 12);
  h[1] = (h[1] & ~(0x3ull << 62)) | (0x2ull << 62);
  char text[kUuidLength + 1];
  std::snprintf(text, sizeof text, "%08x-%04x-%04x-%04x-%012llx", static_cast<unsigned>(h[0] >> 32),
                static_cast<unsigned>((h[0] >> 16) & 0xffff), static_cast<unsigned>(h[0] & 0xffff),
                static_cast<unsigned>(h[1] >> 48), static_cast<unsigned long long>(h[1] & 0xffffffffffffull));
  return text;
}

void stamp_content_uuid(const fs::path& path) {
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  std::string uuid(kUuidLength, '\0');
  if (file) file.seekg(kUuidOffset).read(uuid.data(), static_cast<std::streamsize>(kUuidLength));
  if (!file || !looks_like_uuid(uuid)) throw IoError(path.string() + ": unexpected VDB header, cannot stamp its UUID");

  std::ifstream reader(path, std::ios::binary);
  const std::string stamped = format_uuid(hash_without_uuid(reader));
  file.seekp(kUuidOffset).write(stamped.data(), static_cast<std::streamsize>(stamped.size()));
  file.flush();
  if (!file) throw IoError(path.string() + ": cannot write its UUID");
}

}  // namespace

void write_vdb(const SurfaceGrids& grids, const SurfaceParams& params, const fs::path& path) {
  openvdb::initialize();
  openvdb::GridPtrVec list;  // `surface` first: tools that take a file's first grid take the level set
  for (openvdb::GridBase::Ptr grid : {openvdb::GridBase::Ptr(grids.surface), openvdb::GridBase::Ptr(grids.density),
                                      openvdb::GridBase::Ptr(grids.velocity)}) {
    if (!grid) continue;
    grid->setSaveFloatAsHalf(params.half_float);
    list.push_back(grid);
  }

  write_atomically(path, [&](const fs::path& temp) {
    try {
      openvdb::io::File file(temp.string());
      const std::uint32_t codec = openvdb::io::Archive::hasBloscCompression() ? openvdb::io::COMPRESS_BLOSC
                                                                              : openvdb::io::COMPRESS_ZIP;
      file.setCompression(openvdb::io::COMPRESS_ACTIVE_MASK | codec);
      file.write(list, grids.metadata);
      file.close();
    } catch (const openvdb::Exception& e) {
      throw IoError(temp.string() + ": cannot write VDB (" + e.what() + ")");
    }
    stamp_content_uuid(temp);
  });
}

}  // namespace pbf
