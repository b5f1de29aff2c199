/// @file mesh.cpp
/// @brief Level set -> closed triangle mesh (OpenVDB's volumeToMesh), and its files: binary PLY,
/// VTK XML PolyData (.vtp, for ParaView's .pvd series) and Wavefront OBJ.
///
/// volumeToMesh gives quads (and triangles where adaptivity merges cells); each quad is split
/// along its shorter diagonal. Its polygons wind clockwise seen from outside a level set
/// (negative inside), so every polygon is reversed here: counter-clockwise from outside, the
/// convention of PLY, OBJ, VTK, Blender and Houdini, with normals pointing out of the fluid.
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/parallel_for.h>
#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataWriter.h>

#include <charconv>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>

#include "pbf/io.hpp"
#include "pbf/surface.hpp"

namespace pbf {
namespace {

using openvdb::Vec3s;

void split_quad(const openvdb::Vec4I& q, const std::vector<Vec3s>& p, std::vector<openvdb::Vec3I>& out) {
  // Reversed winding (see the file comment): q0 q3 q2 q1.
  const float d02 = (p[q[0]] - p[q[2]]).lengthSqr();
  const float d13 = (p[q[1]] - p[q[3]]).lengthSqr();
  if (d02 <= d13) {
    out.emplace_back(q[0], q[3], q[2]);
    out.emplace_back(q[0], q[2], q[1]);
  } else {
    out.emplace_back(q[1], q[0], q[3]);
    out.emplace_back(q[1], q[3], q[2]);
  }
}

/// Unit gradient of the level set at a world point: central differences of trilinear samples
/// half a voxel apart; the zero vector where the level set is flat there.
Vec3s level_set_normal(const openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler>& sample,
                       const openvdb::Vec3d& p, double dx) {
  openvdb::Vec3d g;
  for (int a = 0; a < 3; ++a) {
    openvdb::Vec3d e(0.0);
    e[a] = 0.5 * dx;
    g[a] = sample.wsSample(p + e) - sample.wsSample(p - e);
  }
  const double length = g.length();
  return length > 0 ? Vec3s(g / length) : Vec3s(0.f);
}

void write_ply(const SurfaceMesh& m, const fs::path& path) {
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\ncomment pbf surface mesh (metres, m/s)\n"
      << "element vertex " << m.points.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property float nx\nproperty float ny\nproperty float nz\n"
      << "property float vx\nproperty float vy\nproperty float vz\n"
      << "element face " << m.triangles.size() << "\n"
      << "property list uchar int vertex_indices\nend_header\n";
  std::vector<char> buffer;
  buffer.reserve(m.points.size() * 36);
  auto put = [&buffer](const void* data, std::size_t bytes) {  // x86-64 and aarch64: already little-endian
    const char* c = static_cast<const char*>(data);
    buffer.insert(buffer.end(), c, c + bytes);
  };
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    put(m.points[i].asPointer(), 12);
    put(m.normals[i].asPointer(), 12);
    put(m.velocities[i].asPointer(), 12);
  }
  for (const openvdb::Vec3I& t : m.triangles) {
    const char three = 3;
    const std::int32_t idx[3] = {static_cast<std::int32_t>(t[0]), static_cast<std::int32_t>(t[1]),
                                 static_cast<std::int32_t>(t[2])};
    put(&three, 1);
    put(idx, 12);
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  out.close();
  if (!out) throw IoError(path.string() + ": cannot write PLY");
}

void append_number(std::string& s, float v) {
  char text[32];
  s.append(text, std::to_chars(text, text + sizeof text, v).ptr);
}

void write_obj(const SurfaceMesh& m, const fs::path& path) {
  std::string text = "# pbf surface mesh (metres), counter-clockwise faces, outward normals\n";
  text.reserve(m.points.size() * 60 + m.triangles.size() * 30);
  for (const char* kind : {"v", "vn"}) {
    const std::vector<Vec3s>& values = kind[1] ? m.normals : m.points;
    for (const Vec3s& v : values) {
      text += kind;
      for (int a = 0; a < 3; ++a) {
        text += ' ';
        append_number(text, v[a]);
      }
      text += '\n';
    }
  }
  for (const openvdb::Vec3I& t : m.triangles) {
    text += 'f';
    for (int a = 0; a < 3; ++a) {
      const std::string i = std::to_string(t[a] + 1);  // OBJ counts from 1
      text += ' ' + i + "//" + i;
    }
    text += '\n';
  }
  std::ofstream out(path, std::ios::binary);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw IoError(path.string() + ": cannot write OBJ");
}

vtkNew<vtkFloatArray> float_array(const std::vector<Vec3s>& values, const char* name) {
  vtkNew<vtkFloatArray> array;
  array->SetName(name);
  array->SetNumberOfComponents(3);
  array->SetNumberOfTuples(static_cast<vtkIdType>(values.size()));
  if (!values.empty()) std::memcpy(array->GetPointer(0), values.data(), values.size() * sizeof(Vec3s));
  return array;
}

void write_vtp(const SurfaceMesh& m, double time, const fs::path& file, const fs::path& final_path) {
  vtkNew<vtkPoints> points;
  points->SetData(float_array(m.points, "Points"));
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfValues(static_cast<vtkIdType>(m.triangles.size() + 1));
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(3 * m.triangles.size()));
  for (std::size_t t = 0; t <= m.triangles.size(); ++t) offsets->SetValue(static_cast<vtkIdType>(t), 3 * t);
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int a = 0; a < 3; ++a) connectivity->SetValue(static_cast<vtkIdType>(3 * t + a), m.triangles[t][a]);
  vtkNew<vtkCellArray> polys;
  polys->SetData(offsets, connectivity);

  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetPolys(polys);
  data->GetPointData()->SetNormals(float_array(m.normals, "Normals"));
  data->GetPointData()->AddArray(float_array(m.velocities, "velocity"));
  vtkNew<vtkDoubleArray> time_value;
  time_value->SetName("TimeValue");
  time_value->InsertNextValue(time);
  data->GetFieldData()->AddArray(time_value);

  quiet_vtk_messages();
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(data);
  writer->SetFileName(file.c_str());
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetHeaderTypeToUInt64();
  writer->SetCompressorTypeToZLib();
  writer->SetCompressionLevel(1);
  if (!writer->Write() || writer->GetErrorCode() != vtkErrorCode::NoError)
    throw IoError(final_path.string() + ": cannot write VTP (" +
                  vtkErrorCode::GetStringFromErrorCode(writer->GetErrorCode()) + ")");
}

}  // namespace

SurfaceMesh level_set_to_mesh(const openvdb::FloatGrid& surface, const openvdb::Vec3SGrid* velocity,
                              double adaptivity) {
  SurfaceMesh mesh;
  std::vector<openvdb::Vec4I> quads;
  std::vector<openvdb::Vec3I> triangles;
  openvdb::tools::volumeToMesh(surface, mesh.points, triangles, quads, 0.0, adaptivity);
  mesh.triangles.reserve(triangles.size() + 2 * quads.size());
  for (const openvdb::Vec3I& t : triangles) mesh.triangles.emplace_back(t[0], t[2], t[1]);
  for (const openvdb::Vec4I& q : quads) split_quad(q, mesh.points, mesh.triangles);

  const std::size_t n = mesh.points.size();
  mesh.normals.resize(n);
  mesh.velocities.assign(n, Vec3s(0.f));
  const double dx = surface.voxelSize()[0];
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 2048), [&](const tbb::blocked_range<std::size_t>& r) {
    openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sample(surface);
    for (std::size_t i = r.begin(); i != r.end(); ++i) mesh.normals[i] = level_set_normal(sample, mesh.points[i], dx);
    if (!velocity) return;
    openvdb::tools::GridSampler<openvdb::Vec3SGrid, openvdb::tools::BoxSampler> sample_v(*velocity);
    for (std::size_t i = r.begin(); i != r.end(); ++i) mesh.velocities[i] = sample_v.wsSample(mesh.points[i]);
  });
  return mesh;
}

void write_mesh(const SurfaceMesh& mesh, MeshFormat format, double time, const fs::path& path) {
  write_atomically(path, [&](const fs::path& temp) {
    switch (format) {
      case MeshFormat::Ply: write_ply(mesh, temp); break;
      case MeshFormat::Vtp: write_vtp(mesh, time, temp, path); break;
      case MeshFormat::Obj: write_obj(mesh, temp); break;
    }
  });
}

}  // namespace pbf
