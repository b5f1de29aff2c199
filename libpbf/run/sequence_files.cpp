// The files `pbf run` writes besides checkpoints: each frame's, scene.yaml, colliders.csv, and the PVD and stats.csv.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "pbf/io.hpp"
#include "pbf/preview.hpp"
#include "pbf/surface.hpp"
#include "run_internal.hpp"

namespace pbf::run_detail {

namespace {

/// Where each moving collider is at every frame, for importers (Blender keys its objects from it):
/// the world position of its pivot (its centre at rest) and its rotation in degrees, about x,
/// then y, then z. Empty when nothing moves.
std::string collider_motion_table(const Scene& scene) {
  std::string table;
  char row[256];
  for (int f = 0; f <= scene.output.frames; ++f) {
    const double t = f / scene.output.fps;
    for (std::size_t c = 0; c < scene.colliders.size(); ++c) {
      if (!scene.colliders[c].animation) continue;
      const RigidPose pose = collider_pose_at(scene.colliders[c], t);
      const Vec3 r = collider_rotation_at(scene.colliders[c], t);
      std::snprintf(row, sizeof row, "%d,%.17g,%zu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", f, t, c, pose.origin[0],
                    pose.origin[1], pose.origin[2], r[0], r[1], r[2]);
      table += row;
    }
  }
  return table.empty() ? table : "frame,time,collider,x,y,z,rotate_x,rotate_y,rotate_z\n" + table;
}

void write_frame_outputs(const Scene& scene, const ParticleFrame& frame, const fs::path& dir) {
  const int f = frame.frame;
  if (scene.output.particles && scene.output.particle_formats.vtu)
    write_vtu(frame, dir / "particles" / frame_file_name(scene.name, f, "vtu"));
  if (scene.output.particles && scene.output.particle_formats.ply)
    write_ply(frame, dir / "particles" / frame_file_name(scene.name, f, "ply"));
  if (sequence_enabled(scene, "whitewater", "vtu"))
    write_whitewater_vtu(frame.whitewater, dir / "whitewater" / frame_file_name(scene.name, f, "vtu"));
  if (sequence_enabled(scene, "whitewater", "ply"))
    write_whitewater_ply(frame.whitewater, dir / "whitewater" / frame_file_name(scene.name, f, "ply"));
  // One level set serves the VDB and the meshes.
  write_surface_outputs(scene, frame, dir, scene.output.surface.enabled, scene.output.mesh.enabled);
  if (scene.output.preview.enabled) write_preview(scene, frame, dir / "preview" / frame_file_name(scene.name, f, "png"));
}

}  // namespace

bool sequence_enabled(const Scene& scene, const std::string& folder, const std::string& ext) {
  if (folder == "particles" && ext == "vtu") return scene.output.particles && scene.output.particle_formats.vtu;
  if (folder == "particles" && ext == "ply") return scene.output.particles && scene.output.particle_formats.ply;
  if (folder == "surface") return scene.output.surface.enabled;
  if (folder == "mesh") {
    const MeshOutput& m = scene.output.mesh;
    const MeshOutput::Format format = ext == "ply" ? MeshOutput::Format::Ply
                                      : ext == "vtp" ? MeshOutput::Format::Vtp : MeshOutput::Format::Obj;
    return m.enabled && std::find(m.formats.begin(), m.formats.end(), format) != m.formats.end();
  }
  if (folder == "preview") return scene.output.preview.enabled;
  // Whitewater: PLY always (Blender, Houdini), VTU beside it where the particles are VTU (ParaView).
  if (folder == "whitewater")
    return scene.whitewater.enabled && (ext == "ply" || (scene.output.particles && scene.output.particle_formats.vtu));
  return folder == "checkpoints";
}

void write_folder_files(const Scene& scene, const OutputPaths& paths, Manifest& manifest, std::uint64_t hash) {
  std::vector<std::string> folder_files{"scene.yaml", "stats.csv"};
  if (scene.output.particles && scene.output.particle_formats.vtu) folder_files.push_back("particles/" + scene.name + ".pvd");
  if (sequence_enabled(scene, "mesh", "vtp")) folder_files.push_back("mesh/" + scene.name + ".pvd");  // rewritten each frame
  if (sequence_enabled(scene, "whitewater", "vtu")) folder_files.push_back("whitewater/" + scene.name + ".pvd");
  const std::string motion = collider_motion_table(scene);
  if (!motion.empty()) folder_files.push_back("colliders.csv");
  manifest.record_run_files(folder_files, hash);
  write_text_atomically(paths.dir / "scene.yaml", to_yaml(scene));
  if (!motion.empty()) write_text_atomically(paths.dir / "colliders.csv", motion);
}

void write_frame(const Scene& scene, const ParticleFrame& frame, const OutputPaths& paths, Manifest& manifest,
                 std::uint64_t hash) {
  std::vector<std::string> frame_files;
  for (const auto& [folder, ext] : kSequences)
    if (std::string(folder) != "checkpoints" && sequence_enabled(scene, folder, ext))
      frame_files.push_back(std::string(folder) + "/" + frame_file_name(scene.name, frame.frame, ext));
  manifest.record_run_files(frame_files, hash);
  write_frame_outputs(scene, frame, paths.dir);
}

SequenceFiles::SequenceFiles(const Scene& scene, const OutputPaths& paths, StatsTable stats, const Manifest& manifest)
    : scene_(scene), paths_(paths), stats_(std::move(stats)) {
  if (!scene_.output.particles) return;
  for (int f : list_frames(paths_.dir / "particles", scene_.name, "vtu"))
    if (manifest.wrote("particles/" + frame_file_name(scene_.name, f, "vtu"))) pvd_frames_.push_back(f);
}

void SequenceFiles::rewrite() {
  if (scene_.output.particles && scene_.output.particle_formats.vtu) write_pvd(paths_.dir / "particles", scene_.name, scene_.output.fps, pvd_frames_);
  if (sequence_enabled(scene_, "whitewater", "vtu"))
    write_pvd(paths_.dir / "whitewater", scene_.name, scene_.output.fps, pvd_frames_);
  stats_.write(stats_path());
  since_rewrite_ = 0;
}

void SequenceFiles::add(const FrameStats& row, bool last) {
  if (scene_.output.particles) {
    const auto at = std::lower_bound(pvd_frames_.begin(), pvd_frames_.end(), row.frame);
    if (at == pvd_frames_.end() || *at != row.frame) pvd_frames_.insert(at, row.frame);
  }
  stats_.upsert(row);
  ++since_rewrite_;
  if (last || since_rewrite_ * 16 >= stats_.rows().size()) rewrite();
  else StatsTable::append(stats_path(), row);
}

}  // namespace pbf::run_detail
