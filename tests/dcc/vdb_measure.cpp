// pbf-vdb-measure [--write-ply DIR] FILE...: for each .vdb, the zero crossing of its `surface`
// grid meshed by OpenVDB's own volumeToMesh (what Blender's Volume to Mesh runs too): one line
//   FILE VOLUME MINX MINY MINZ MAXX MAXY MAXZ
// (m^3 and m, scene coordinates), the reference the Blender test compares Blender's mesh with.
// With --write-ply, also DIR/<file name>.ply: that mesh, triangles facing outward, binary PLY
// (the layout of a mesh sequence for the importer's mesh path).
#include <openvdb/io/File.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

void write_ply(const std::string& path, const std::vector<openvdb::Vec3s>& points,
               const std::vector<openvdb::Vec3I>& triangles) {
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << points.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << triangles.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  out.write(reinterpret_cast<const char*>(points.data()), static_cast<std::streamsize>(points.size() * 12));
  for (const auto& t : triangles) {
    const char three = 3;
    const int index[3] = {static_cast<int>(t[0]), static_cast<int>(t[1]), static_cast<int>(t[2])};
    out.write(&three, 1);
    out.write(reinterpret_cast<const char*>(index), 12);
  }
}

}  // namespace

int main(int argc, char** argv) {
  openvdb::initialize();
  std::string ply_dir;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--write-ply") == 0 && i + 1 < argc) {
      ply_dir = argv[++i];
      continue;
    }
    openvdb::io::File file(argv[i]);
    file.open();
    const auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("surface"));
    file.close();
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
    std::vector<openvdb::Vec4I> quads;
    openvdb::tools::volumeToMesh(*grid, points, triangles, quads, 0.0, 0.0);
    // Signed volume by the divergence theorem; OpenVDB orients faces so that it is positive
    // for a level set (negative inside).
    double volume = 0;
    auto add = [&](const openvdb::Vec3s& a, const openvdb::Vec3s& b, const openvdb::Vec3s& c) {
      volume += openvdb::Vec3d(a).dot(openvdb::Vec3d(b).cross(openvdb::Vec3d(c))) / 6.0;
    };
    for (const auto& t : triangles) add(points[t[0]], points[t[1]], points[t[2]]);
    for (const auto& q : quads) {
      add(points[q[0]], points[q[1]], points[q[2]]);
      add(points[q[0]], points[q[2]], points[q[3]]);
    }
    if (!ply_dir.empty()) {
      std::vector<openvdb::Vec3I> all = triangles;
      for (const auto& q : quads) {
        all.emplace_back(q[0], q[1], q[2]);
        all.emplace_back(q[0], q[2], q[3]);
      }
      if (volume < 0)
        for (auto& t : all) std::swap(t[1], t[2]);
      const std::string name = std::filesystem::path(argv[i]).stem().string() + ".ply";
      write_ply((std::filesystem::path(ply_dir) / name).string(), points, all);
    }
    openvdb::Vec3s lo(1e30f), hi(-1e30f);
    for (const auto& p : points) lo = openvdb::math::minComponent(lo, p), hi = openvdb::math::maxComponent(hi, p);
    std::printf("%s %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", argv[i], std::abs(volume), lo[0], lo[1], lo[2], hi[0],
                hi[1], hi[2]);
  }
  return 0;
}
