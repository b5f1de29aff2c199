#pragma once
/// @file scene.hpp
/// @brief The resolved scene: every key of SCENE-FORMAT v1 with its default filled in.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pbf/errors.hpp"
#include "pbf/shapes.hpp"

namespace pbf {

struct SolidShape;  // pbf/geometry.hpp: the placed triangles and their signed-distance grid

/// A shape given by a file: `mesh: {file, ...}` (OBJ, PLY, STL) or `vdb: {file, grid, ...}`.
struct ShapeFile {
  std::string file;  ///< absolute path (the scene gives it relative to its own folder)
  std::string grid;  ///< vdb only: the level-set grid's name (empty: the file's first level set)
  Placement placement;
  std::shared_ptr<const SolidShape> shape;  ///< loaded with the scene
};

/// One initial fluid volume, filled on the global particle lattice.
struct FluidVolume {
  enum class Shape { Box, Sphere, Mesh, Vdb } shape = Shape::Box;
  Box box;
  Sphere sphere;
  ShapeFile file;  ///< Mesh, Vdb: filled where its signed distance is negative
  Vec3 velocity{0, 0, 0};
};

/// A collider's rigid motion. `keys`: offsets from where the scene places it, interpolated
/// linearly or smoothly (Catmull-Rom) and held before the first and after the last key. The
/// seed's motions move it by `translate` and `rotate` times a profile of time: sine
/// (1 - cos(2 pi t / period)) / 2, ramp min(t / period, 1), compress a triangle wave. Rotations
/// turn about the collider's centre at rest (its bounding box's centre).
struct ColliderAnimation {
  enum class Type { Keys, Sine, Ramp, Compress } type = Type::Keys;
  enum class Interpolation { Linear, Smooth } interpolation = Interpolation::Linear;
  struct Key {
    double time = 0;
    Vec3 translate{0, 0, 0};
    Vec3 rotate{0, 0, 0};  ///< degrees about x, then y, then z
  };
  std::vector<Key> keys;
  Vec3 translate{0, 0, 0};  ///< seed motions: offset at the profile's full value
  Vec3 rotate{0, 0, 0};     ///< seed motions: degrees at the profile's full value
  double period = 2.0;
};

/// A solid inside the domain, static or moving rigidly.
struct Collider {
  enum class Shape { Box, Sphere, Mesh, Vdb } shape = Shape::Box;
  Box box;
  Sphere sphere;
  ShapeFile file;          ///< Mesh, Vdb
  double friction = 0;     ///< share of the tangential velocity lost per 1/60 s of contact, 0 to 1
  bool no_slip = true;     ///< XSPH drags the fluid along with the solid (false: free slip)
  double adhesion = 0;     ///< how the fluid wets it with surface tension on: (1 + cos contact angle) / 2, 0 to 1
  std::optional<ColliderAnimation> animation;
};

/// A collider's placement at one time: world = rotation (rest - pivot) + origin; the velocity of
/// the solid at world x is velocity + spin x (x - origin).
struct RigidPose {
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< row-major
  Vec3 pivot{0, 0, 0};
  Vec3 origin{0, 0, 0};
  Vec3 velocity{0, 0, 0};
  Vec3 spin{0, 0, 0};  ///< rad/s
};

/// The rotation matrix (row-major) of `degrees`: about x, then y, then z (R = Rz Ry Rx).
std::array<double, 9> rotation_matrix(const Vec3& degrees);
/// The centre of a collider at rest (the pivot its rotations turn about).
Vec3 collider_centre(const Collider& c);
/// Where collider `c` is at time t, and how fast it moves.
RigidPose collider_pose_at(const Collider& c, double t);
/// The rotation of collider `c` at time t as the animation gives it: degrees about x, then y, then z.
Vec3 collider_rotation_at(const Collider& c, double t);
/// Signed distance (m, negative inside) from world position x to collider c where it is at time t;
/// mesh and level-set colliders by their distance grid (`far` beyond it).
double collider_signed_distance(const Collider& c, double t, const Vec3& world, double far = 1.0);
/// world -> rest frame, and back.
Vec3 to_rest_frame(const RigidPose& pose, const Vec3& world);
Vec3 to_world_frame(const RigidPose& pose, const Vec3& rest);

/// A source of fluid (docs/scene-format.md, Emitters and sinks): batches of particles on the lattice, injected
/// with `velocity` from `start` to `end`, each batch once the previous one has moved clear.
struct Emitter {
  enum class Shape { Box, Sphere, Disc } shape = Shape::Disc;
  Box box;
  Sphere sphere;              ///< sphere; a disc's centre and radius
  Vec3 normal{0, 1, 0};       ///< disc: unit normal, the side the fluid leaves by
  Vec3 velocity{0, 0, 0};     ///< m/s; a disc's default: speed x normal
  double start = 0;           ///< s
  double end = std::numeric_limits<double>::infinity();  ///< s; infinity: until the run ends
};

/// A volume that removes every particle entering it.
struct Sink {
  enum class Shape { Box, Sphere } shape = Shape::Box;
  Box box;
  Sphere sphere;
};

/// The optional moving wall of the domain box (seed presentation's demo).
struct WallAnimation {
  enum class Type { Sine, Ramp, Compress } type = Type::Sine;
  enum class Wall { MinX, MaxX, MinZ, MaxZ, BothX, BothZ } wall = Wall::MaxX;
  double amplitude = 0.2;  ///< metres of wall travel, inward
  double period = 2.0;     ///< seconds
};

struct SurfaceOutput {
  /// Which field the level set is drawn from (docs/surface.md): the SPH density, the
  /// spray-preserving field (each particle weighted by 1 / its own density) or Yu & Turk's
  /// anisotropic kernels.
  enum class Method { Density, Spray, Anisotropic };
  bool enabled = false;
  Method method = Method::Spray;
  double resolution = 2;    ///< voxels per particle spacing
  double voxel_size = 0;    ///< resolved: particle_spacing / resolution when not given
  double kernel_scale = 0;  ///< splat kernel radius in particle spacings; resolved: the solver's
  double iso = 0;           ///< resolved: the method's default (surface_default_iso)
  int smoothing = 0;
  bool density_grid = false;
  bool velocity_grid = false;
  bool half_float = false;
};

/// The iso each method uses unless output.surface.iso says otherwise: where a resting pool's
/// surface and a lone particle's volume come out right (measured in docs/surface.md).
inline double surface_default_iso(SurfaceOutput::Method m) {
  switch (m) {
    case SurfaceOutput::Method::Density: return 0.5;
    case SurfaceOutput::Method::Spray: return 0.5;
    case SurfaceOutput::Method::Anisotropic: return 0.5;
  }
  return 0.5;
}

/// Triangle meshes of the surface per frame (output.mesh), from the same level set.
struct MeshOutput {
  enum class Format { Ply, Vtp, Obj };
  bool enabled = false;
  std::vector<Format> formats{Format::Ply, Format::Vtp};
  double adaptivity = 0;  ///< tools::volumeToMesh adaptivity, 0 (uniform) to 1
};

struct Camera {
  Vec3 position{0, 0, 0};
  Vec3 look_at{0, 0, 0};
  double fov = 45;  ///< vertical field of view, degrees
};

struct PreviewOutput {
  bool enabled = false;
  int width = 640;
  int height = 360;
  std::optional<Camera> camera;  ///< framed automatically when absent
};

/// `output.particles.format`: vtu, ply or both.
struct ParticleFormats {
  bool vtu = true;   ///< <name>.<FFFF>.vtu + <name>.pvd (ParaView, Houdini)
  bool ply = false;  ///< <name>.<FFFF>.ply (Blender, Houdini)
};

struct OutputSettings {
  double fps = 30;
  int frames = 90;          ///< frames 0..frames are written; frame f is time f/fps
  bool particles = true;    ///< particle files per frame, in the formats below
  ParticleFormats particle_formats;
  SurfaceOutput surface;
  MeshOutput mesh;
  PreviewOutput preview;
  int checkpoint_every = 0;  ///< 0 = only at the end
  int checkpoint_keep = 3;   ///< newest checkpoints kept, older ones pruned
};

struct ArtificialPressure {
  double k = 0.1;
  double n = 4;
  double dq = 0.2;  ///< fraction of kernel_radius
};

struct SolverSettings {
  int substeps = 0;      ///< 0 (auto): chosen per frame from cfl
  int iterations = 0;    ///< 0 (auto): iterate until max_density_error
  double cfl = 0.4;      ///< max speed x dt / particle_spacing
  int max_substeps = 0;  ///< 0 (auto): from the spacing, fps and the fastest speed the scene can reach (substep_limit)
  double max_density_error = 0.007;  ///< mean compression the adaptive solve drives below
  int min_iterations = 1;
  int max_iterations = 100;
  double chebyshev = 0.95;  ///< spectral-radius estimate of the auto solve's Chebyshev acceleration; 0: off
  Vec3 gravity{0, -9.81, 0};
  double particle_spacing = 0.02;
  double kernel_radius = 0;  ///< resolved: 2 x particle_spacing when not given
  double rest_density = 1000;
  double relaxation = 0;     ///< resolved: the solver's choice (see solver/parameters) when not given
  ArtificialPressure artificial_pressure;
  double vorticity = 0.0;
  double viscosity = 0.01;
  double surface_tension = 0;  ///< sigma, N/m (water 0.0728); 0: off
  /// Particle capacity allocated on the device; 0 (auto): the initial fluid plus everything the
  /// emitters inject by the last frame.
  std::uint32_t max_particles = 0;
};

/// Diffuse whitewater particles (Ihmsen et al. 2012; kernels/whitewater.cl): spray, foam and
/// bubbles the fluid emits where it traps air, breaks at a crest or moves fast. They ride on the
/// fluid and never act on it.
struct WhitewaterSettings {
  /// A potential's ramp (0 at `min`, 1 at `max`) and the diffuse particles a fluid particle emits
  /// per second at 1.
  struct Potential {
    double min = 0, max = 1, rate = 0;
  };
  bool enabled = false;
  Potential trapped_air{5, 20, 1000};  ///< sum over neighbors of relative speed x (1 - cos) x (1 - r/h), m/s
  Potential wave_crest{1, 4, 1000};    ///< sum over neighbors behind the surface of (1 - n_i.n_j)(1 - r/h)
  double min_speed = 1, max_speed = 4;  ///< m/s: the kinetic potential's ramp, which scales both
  double lifetime = 2;    ///< s, of foam (each 0.5 to 1.5 x)
  double drag = 1;        ///< of air on spray, 1/s
  double buoyancy = 2;    ///< bubbles rise at buoyancy x g
  double bubble_drag = 0.5;  ///< share of the fluid's relative velocity a bubble takes on each step
  /// Diffuse particles at most; 0 (auto): twice the fluid's capacity.
  std::uint32_t max_particles = 0;
};

struct Domain {
  Box box;
  double adhesion = 0;  ///< of its walls, as Collider::adhesion
  std::optional<WallAnimation> animation;
};

struct Scene {
  std::string source;  ///< file the scene came from (for messages)
  /// Where each key path ("solver.particle_spacing", "fluid[0].box") was given in the file, for
  /// refusals made after loading (memory estimates). Empty for a scene built in code.
  std::map<std::string, FileLoc> locations;
  std::string name = "scene";
  OutputSettings output;
  SolverSettings solver;
  Domain domain;
  std::vector<FluidVolume> fluid;
  std::vector<Collider> colliders;
  /// Problems the loader noticed but did not refuse (a mesh that is not closed), one line each.
  std::vector<std::string> warnings;
  std::vector<Emitter> emitters;
  std::vector<Sink> sinks;
  WhitewaterSettings whitewater;

  /// Where to report a problem with `key_path`: its value's position when the file gives it,
  /// else the position of the nearest enclosing section the file gives, else the file alone.
  FileLoc where(const std::string& key_path) const;
};

/// Limits of the scene format (docs/scene-format.md): what the loader refuses beyond them.
namespace scene_limits {
/// Scene file size: room for an exported scene with baked animation (a collider keyed on every
/// frame of a long shot, 100,000+ keys), read in seconds.
constexpr std::size_t kMaxFileBytes = std::size_t(32) << 20;
constexpr std::size_t kMaxScalarLength = 256;     ///< characters of any one value or key
/// Nodes that aliases may add to the document when expanded (each alias adds all its anchor
/// holds): what bounds a scene whose aliases refer to aliases ("billion laughs"), apart from
/// the file's own size.
constexpr std::uint64_t kMaxAliasNodes = 1000000;
constexpr std::size_t kMaxNameLength = 128;       ///< `name`: leaves room for frame, extension, temporaries
constexpr std::size_t kMaxFluidVolumes = 256;     ///< entries of `fluid`
constexpr std::size_t kMaxEmitters = 64;         ///< entries of `emitters`
constexpr std::size_t kMaxSinks = 32;            ///< entries of `sinks` (PBF_MAX_SINKS)
constexpr double kMaxCoordinate = 1e6;            ///< |x| of every position, metres
/// Particle spacing is at least this many float32 steps (ulp) at the domain's largest |coordinate|,
/// so that the device's float32 positions resolve it.
constexpr double kMinSpacingInUlps = 1e3;
}  // namespace scene_limits

/// Parse and validate a scene file. Throws SceneError (file:line:col, key path, expected/got).
/// Does not touch any device: see solver/ for the memory estimate against a device.
Scene load_scene(const std::string& path);

/// Same, from YAML text; `display_name` is used in messages in place of a file name.
Scene load_scene_from_string(const std::string& yaml_text, const std::string& display_name);

/// The scene as YAML with every default filled in; load_scene of it gives the same Scene.
std::string to_yaml(const Scene& scene);

/// The key paths ("solver.viscosity", "fluid[1]") whose values differ between two scenes, by
/// their to_yaml texts: a key in one only, a value of another kind or text, a list of another
/// length. Sorted by key within each map.
std::vector<std::string> differing_keys(const Scene& a, const Scene& b);

}  // namespace pbf

namespace pbf {

/// The domain box at simulated time t, with the animated wall (if any) moved inward:
///  sine:     travel = amplitude * (1 - cos(2 pi t / period)) / 2   (smooth in and out)
///  ramp:     travel = amplitude * min(t / period, 1)                (in, then holds)
///  compress: travel = amplitude * triangle(t / period)               (in over half a period, out over the other)
/// both_x / both_z move both walls of the axis by the travel each.
Box domain_box_at(const Scene& scene, double t);

/// Number of lattice points the fluid volumes fill (minus those inside colliders), as the
/// solver's particle initialisation would create them.
std::size_t count_particles(const Scene& scene);

}  // namespace pbf
