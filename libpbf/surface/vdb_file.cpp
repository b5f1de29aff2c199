/// @file vdb_file.cpp
/// @brief Grids -> .vdb file, written atomically and byte-for-byte reproducibly.
///
/// openvdb's archive stamps every file it writes with a random UUID (readers use it to tell
/// whether a file changed since they cached it). That alone would make two identical frames
/// differ, so after serialising, the UUID is replaced by one derived from the rest of the file's
/// bytes: still unique per content, as the readers need, and now reproducible.
#include <openvdb/io/Archive.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <string>
#include <string_view>

#include "pbf/hash.hpp"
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

/// Two 64-bit FNV-1a hashes (different offset bases) of the file's bytes without its UUID.
std::array<std::uint64_t, 2> hash_without_uuid(const std::string& bytes) {
  const std::string_view all(bytes);
  const std::string_view before = all.substr(0, static_cast<std::size_t>(kUuidOffset));
  const std::string_view after = all.substr(std::min(all.size(), static_cast<std::size_t>(kUuidOffset) + kUuidLength));
  std::array<std::uint64_t, 2> h{kFnv1a64Basis, 0x84222325cbf29ce4ull};
  for (std::uint64_t& hash : h) hash = fnv1a64(after, fnv1a64(before, hash));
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

void stamp_content_uuid(std::string& bytes, const fs::path& path) {
  const std::size_t at = static_cast<std::size_t>(kUuidOffset);
  if (bytes.size() < at + kUuidLength || !looks_like_uuid(bytes.substr(at, kUuidLength)))
    throw IoError(path.string() + ": unexpected VDB header, cannot stamp its UUID");
  bytes.replace(at, kUuidLength, format_uuid(hash_without_uuid(bytes)));
}

/// What io::File::write does (a seekable archive, so readers can load grids one by one), into
/// memory: the file is then written by write_text_atomically, which checks every write. (io::File
/// does not check its stream: on a full disk it left a truncated .vdb under the final name.)
class MemoryArchive : public openvdb::io::Archive {
 public:
  std::string bytes(const openvdb::GridPtrVec& grids, const openvdb::MetaMap& metadata) const {
    std::ostringstream out(std::ios::out | std::ios::binary);
    openvdb::io::Archive::write(out, grids, /*seekable=*/true, metadata);
    if (!out) throw openvdb::IoError("cannot serialise the grids");
    return out.str();
  }
};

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

  std::string bytes;
  try {
    MemoryArchive archive;
    const std::uint32_t codec = openvdb::io::Archive::hasBloscCompression() ? openvdb::io::COMPRESS_BLOSC
                                                                            : openvdb::io::COMPRESS_ZIP;
    archive.setCompression(openvdb::io::COMPRESS_ACTIVE_MASK | codec);
    bytes = archive.bytes(list, grids.metadata);
  } catch (const openvdb::Exception& e) {
    throw IoError(path.string() + ": cannot write VDB (" + e.what() + ")");
  }
  stamp_content_uuid(bytes, path);
  write_text_atomically(path, bytes);
}

}  // namespace pbf
