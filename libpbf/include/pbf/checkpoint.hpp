#pragma once
/// @file checkpoint.hpp
/// @brief Complete solver state on disk, so a farm can split, pre-empt and resume a run and get
/// output bitwise identical to the uninterrupted one.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pbf/errors.hpp"
#include "pbf/scene.hpp"

namespace pbf {

/// Everything the solver carries from one step to the next, arrays in the device's memory order.
struct SolverState {
  std::uint64_t steps = 0;           ///< steps taken; simulated time = steps x dt
  std::vector<float> positions;      ///< x, y, z, w per particle
  std::vector<float> velocities;     ///< x, y, z, w
  std::vector<float> densities;      ///< of the last step (written with the frame)
  std::vector<std::uint32_t> ids;
  std::uint32_t next_id = 0;            ///< the id the next emitted particle gets; every id is below it
  std::vector<std::uint64_t> emitted;   ///< batches each emitter has injected
  /// Whitewater's diffuse particles (empty without): x, y, z, age; vx, vy, vz, type; ids.
  std::vector<float> white_positions, white_velocities;
  std::vector<std::uint32_t> white_ids;
  std::uint32_t white_next_id = 0;
  std::uint32_t white_dropped = 0;
};

/// What made a checkpoint, beyond the scene: results are bitwise reproducible only on the same
/// device, driver and kernel build.
struct DeviceRecord {
  std::string device;  ///< CL_DEVICE_NAME
  std::string driver;  ///< CL_DRIVER_VERSION (and the platform's name and version)
  std::string build;   ///< kernel build options and a hash of the kernel sources
  bool operator==(const DeviceRecord& o) const { return device == o.device && driver == o.driver && build == o.build; }
  bool operator!=(const DeviceRecord& o) const { return !(*this == o); }
};

struct Checkpoint {
  int frame = 0;
  std::uint64_t scene_hash = 0;
  DeviceRecord made_by;
  SolverState state;
};

/// A checkpoint that is corrupt, truncated, of another version, or of another scene, or not a
/// regular file at all.
class CheckpointError : public IoError {
 public:
  using IoError::IoError;
};

/// The scene's physics: everything that changes a result, with the outputs (but fps), the
/// source path and the particle capacity cleared.
Scene physics_of(const Scene& scene);

/// Hash of the scene's physics (physics_of: solver, domain, fluid, colliders, fps, name,
/// emitters, sinks); output settings such as frames or surfaces, and solver.max_particles, may
/// change between chunks.
std::uint64_t scene_hash(const Scene& scene);

/// Versioned, checksummed, written atomically.
void write_checkpoint(const std::filesystem::path& path, const Checkpoint& checkpoint);
/// Throws CheckpointError naming the file and what is wrong with it. Every header field is
/// checked against the file's size (and against `capacity`, the most particles the scene's
/// solver holds, when given) before anything is allocated, and the state is checked with
/// validate_state().
Checkpoint read_checkpoint(const std::filesystem::path& path, std::optional<std::size_t> capacity = {});

/// Throws CheckpointError (prefixed by `where`) unless every array of the state holds the
/// values of `particles` particles, the ids are distinct and below next_id and every float
/// is finite. Generic over the state's arrays, so that fields added to SolverState are checked
/// by adding them here.
void validate_state(const SolverState& state, std::size_t particles, const std::string& where);

}  // namespace pbf
