// pbf-vdb-measure FILE...: for each .vdb, the zero crossing of its `surface` grid meshed by
// OpenVDB's own volumeToMesh (what Blender's Volume to Mesh runs too): one line
//   FILE VOLUME MINX MINY MINZ MAXX MAXY MAXZ
// (m^3 and m, scene coordinates), the reference the Blender test compares Blender's mesh with.
#include <openvdb/io/File.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <algorithm>
#include <cstdio>
#include <vector>

int main(int argc, char** argv) {
  openvdb::initialize();
  for (int i = 1; i < argc; ++i) {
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
    openvdb::Vec3s lo(1e30f), hi(-1e30f);
    for (const auto& p : points) lo = openvdb::math::minComponent(lo, p), hi = openvdb::math::maxComponent(hi, p);
    std::printf("%s %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", argv[i], std::abs(volume), lo[0], lo[1], lo[2], hi[0],
                hi[1], hi[2]);
  }
  return 0;
}
