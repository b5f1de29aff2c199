#pragma once
/// @file io.hpp
/// @brief Output files: atomic writes, frame naming, VTU particles, the PVD series, stats.csv.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pbf/errors.hpp"
#include "pbf/frame.hpp"

namespace pbf {

namespace fs = std::filesystem;

/// Calls write(temp) with a temporary path beside final_path, then renames temp onto final_path,
/// so a killed process never leaves a truncated file under the final name. On an exception the
/// temporary file is removed and the exception propagates. Creates the parent folder.
void write_atomically(const fs::path& final_path, const std::function<void(const fs::path& temp)>& write);
void write_text_atomically(const fs::path& final_path, const std::string& text);

/// "<name>.<FFFF>.<ext>": frame zero-padded to 4 digits (more when needed), the pattern
/// Houdini, Blender and ParaView recognise as a sequence. ext without the dot.
std::string frame_file_name(const std::string& name, int frame, const std::string& ext);
/// Frames present in dir as <name>.<digits>.<ext>, sorted ascending. Empty when dir is missing.
std::vector<int> list_frames(const fs::path& dir, const std::string& name, const std::string& ext);

/// Binary, zlib-compressed appended VTU: points, vertex cells, point data velocity (3), density,
/// id; field data TimeValue. Written atomically. Throws IoError.
void write_vtu(const ParticleFrame& frame, const fs::path& path);
/// Reads a VTU written by write_vtu (or any VTU with those point arrays) with VTK's reader.
/// frame.frame is parsed from the file name when it follows the sequence pattern; time from
/// TimeValue. Throws IoError naming the file on any problem.
ParticleFrame read_vtu(const fs::path& path);

/// Binary little-endian PLY, one vertex per particle in the frame's (id) order: float x y z,
/// vx vy vz (m/s), density (kg/m^3), uint id; header comments "frame F", "time T". Written
/// atomically. Throws IoError.
void write_ply(const ParticleFrame& frame, const fs::path& path);
/// Reads a PLY written by write_ply (that vertex layout only). frame.frame is parsed from the
/// file name when it follows the sequence pattern; time from the header. Throws IoError naming
/// the file on any problem.
ParticleFrame read_ply(const fs::path& path);

/// (Re)writes dir/<name>.pvd listing every <name>.<FFFF>.vtu in dir with timestep = frame / fps.
void write_pvd(const fs::path& dir, const std::string& name, double fps);

/// One row of stats.csv.
struct FrameStats {
  int frame = 0;
  double time = 0;
  std::size_t particles = 0;
  double density_error = 0;   ///< mean compression, percent of rest density
  double max_speed = 0;       ///< m/s
  double kinetic_energy = 0;  ///< J
  double potential_energy = 0;  ///< J, of gravity, relative to the domain's min corner
  int substeps = 0;             ///< solver steps that led to this frame (0 for frame 0)
  double iterations_mean = 0;   ///< density iterations per step
  int iterations_max = 0;
  double solve_error = 0;       ///< largest mean compression a step's solve ended with, percent (adaptive solve)
  double seconds = 0;         ///< wall-clock seconds spent on this frame
};

/// stats.csv: one row per frame, ordered by frame; rows of other frames survive a resume.
class StatsTable {
 public:
  static StatsTable load(const fs::path& path);  ///< empty table when the file is missing
  void upsert(const FrameStats& row);            ///< replaces the row of the same frame
  void erase_after(int frame);                   ///< drops rows of later frames
  const std::vector<FrameStats>& rows() const { return rows_; }
  void write(const fs::path& path) const;        ///< atomically

 private:
  std::vector<FrameStats> rows_;
};

}  // namespace pbf
