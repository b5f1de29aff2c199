#pragma once
/// @file io.hpp
/// @brief Output files: atomic writes, frame naming, VTU particles, the PVD series, stats.csv.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pbf/errors.hpp"
#include "pbf/frame.hpp"

namespace pbf {

namespace fs = std::filesystem;

/// Calls write(temp) with a temporary path beside final_path, then renames temp onto final_path,
/// so a killed process never leaves a truncated file under the final name. On an exception the
/// temporary file is removed and the exception propagates. Creates the parent folder.
void write_atomically(const fs::path& final_path, const std::function<void(const fs::path& temp)>& write);
/// write_atomically of the bytes in `text` (any bytes: VTU, VDB, PNG and checkpoints are
/// serialised in memory and written through this, so every write failure reads the same:
/// "<final path>: cannot write (<strerror>)").
void write_text_atomically(const fs::path& final_path, const std::string& text);

/// "<name>.<FFFF>.<ext>": frame zero-padded to 4 digits (more when needed), the pattern
/// Houdini, Blender and ParaView recognise as a sequence. ext without the dot.
std::string frame_file_name(const std::string& name, int frame, const std::string& ext);
/// The frame number of file_name when it is exactly frame_file_name(name, frame, ext), padding
/// included; -1 for any other name.
int frame_of_file_name(const std::string& file_name, const std::string& name, const std::string& ext);
/// Frames present in dir as <name>.<digits>.<ext> regular files (symlinks followed), sorted
/// ascending. Empty when dir is missing.
std::vector<int> list_frames(const fs::path& dir, const std::string& name, const std::string& ext);

/// Routes VTK's error and warning messages away from the terminal (its output window and its
/// logger both print to stderr, in colour): pbf's readers and writers report failures in their
/// own one-line errors. Called by every VTK reader and writer here; idempotent.
void quiet_vtk_messages();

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
/// Whitewater as binary little-endian PLY (ply.cpp): per vertex x y z vx vy vz float, type uchar
/// (0 spray, 1 foam, 2 bubble), age float (s), id uint; header comments "pbf whitewater",
/// "frame F", "time T". Written atomically. Throws IoError.
void write_whitewater_ply(const WhitewaterFrame& frame, const fs::path& path);
/// Reads a PLY written by write_whitewater_ply (that layout only). Throws IoError naming the file.
WhitewaterFrame read_whitewater_ply(const fs::path& path);
/// Whitewater as VTU (vtu.cpp): points, point data velocity, type (uint8), age, id; TimeValue.
void write_whitewater_vtu(const WhitewaterFrame& frame, const fs::path& path);

/// (Re)writes dir/<name>.pvd listing every <name>.<FFFF>.vtu in dir with timestep = frame / fps.
void write_pvd(const fs::path& dir, const std::string& name, double fps);
/// (Re)writes dir/<name>.pvd, atomically, listing `frames` (ascending) without looking at dir.
void write_pvd(const fs::path& dir, const std::string& name, double fps, const std::vector<int>& frames);
/// (Re)writes dir/<name>.pvd listing every <name>.<FFFF>.<ext> in dir (ext "vtp" for surface meshes).
void write_pvd(const fs::path& dir, const std::string& name, double fps, const std::string& ext);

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
  int substeps_wanted = 0;      ///< what the CFL rule asked for; more than substeps where the limit capped them
  double iterations_mean = 0;   ///< density iterations per step
  int iterations_max = 0;
  double solve_error = 0;       ///< largest mean compression a step's solve ended with, percent (adaptive solve)
  double seconds = 0;         ///< wall-clock seconds spent on this frame
};

/// stats.csv: one row per frame, ordered by frame; rows of other frames survive a resume.
class StatsTable {
 public:
  /// Empty table when the file is missing. Rows may come in any order and repeat (appended by a
  /// later run): the last row of a frame wins. A last line without its newline and not a valid
  /// row (a job killed while appending) is ignored.
  static StatsTable load(const fs::path& path);
  void upsert(const FrameStats& row);            ///< replaces the row of the same frame
  void erase_after(int frame);                   ///< drops rows of later frames
  const std::vector<FrameStats>& rows() const& { return rows_; }
  /// Of a temporary table, by value: `for (auto& r : StatsTable::load(p).rows())` would
  /// otherwise iterate rows freed at the end of the load expression.
  std::vector<FrameStats> rows() && { return std::move(rows_); }
  void write(const fs::path& path) const;        ///< atomically, ordered by frame
  /// Appends one row to the file `write` made, by one synced write (O(1) per frame); on a short
  /// write the file is cut back, so it never holds half a row. Throws IoError.
  static void append(const fs::path& path, const FrameStats& row);

 private:
  std::vector<FrameStats> rows_;
};

}  // namespace pbf
