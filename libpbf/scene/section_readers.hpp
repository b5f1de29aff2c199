#pragma once
/// @file section_readers.hpp
/// @brief The readers of the scene file's sections, which load_scene calls in dependency order
/// (domain, solver, output, then the volumes), and the shape reading the volume sections share.
///
/// Each reader checks its section against the keys it may hold, listed beside it. Private to
/// libpbf/scene/.
#include <optional>
#include <string>
#include <vector>

#include "pbf/scene.hpp"
#include "yaml_fields.hpp"

namespace pbf::scene_yaml {

// ------------------------------------------------------------------------------ read_settings.cpp

/// `domain: {min, max, animation}`.
Domain read_domain(const Field& f);
/// The `solver` section of `scene` (the top-level map); its ranges depend on the domain.
SolverSettings read_solver(const MapReader& scene, const Box& domain);
/// The `whitewater` section of `scene` (defaults where absent).
WhitewaterSettings read_whitewater(const MapReader& scene);
/// The `output` section of `scene`; voxel sizes and kernel scales depend on the solver and domain.
OutputSettings read_output(const MapReader& scene, const SolverSettings& solver, const Box& domain);

// ------------------------------------------------------------------------------ read_shapes.cpp

/// `fluid:`, the initial volumes; each inside the domain.
std::vector<FluidVolume> read_fluid(const Field& f, const Box& domain, const SolverSettings& solver,
                                    std::vector<std::string>& warnings);

// ------------------------------------------------------------------------------ read_colliders.cpp

/// `colliders:`, each static one touching the domain, each moving one with its animation.
std::vector<Collider> read_colliders(const Field& f, const Box& domain, const SolverSettings& solver,
                                     std::vector<std::string>& warnings);

// ------------------------------------------------------------------------------ read_sources.cpp

/// `emitters:`, each inside the domain.
std::vector<Emitter> read_emitters(const Field& f, const Box& domain);
/// `sinks:`, each touching the domain.
std::vector<Sink> read_sinks(const Field& f, const Box& domain);

// ------------------------------------------------------------------------------ shapes (read_shapes.cpp)

/// `min` and `max` of a box, with every coordinate of max greater than min's.
Box read_min_max(const MapReader& m);

/// A `box:` or `sphere:` entry (or `mesh:`, `vdb:`), as fluid volumes, colliders, emitters and
/// sinks have them.
struct Shape {
  bool is_sphere = false;
  Box box;
  Sphere sphere;
  std::optional<ShapeFile> file;  ///< a mesh or level set
  bool level_set = false;
  Box bounds;   ///< the box, or the sphere's or the file shape's bounding box
  Field field;  ///< the shape's value: errors about the volume point here
};

/// What a file shape needs from the rest of the scene: the lattice spacing for its distance grid,
/// the kernel radius for its band, and the region it may be cut to.
struct ShapeContext {
  const SolverSettings* solver = nullptr;
  const Box* clip = nullptr;     ///< cut the distance grid to this box (grown by the band)
  double domain_extent = 0;      ///< shapes up to 10 x this across are accepted
  std::vector<std::string>* warnings = nullptr;
};

/// One of box, sphere and (with a context) mesh or vdb.
Shape read_shape(const MapReader& m, const ShapeContext* files = nullptr);

/// "a sphere reaching [..]..[..]", for "got ..." about a volume's place.
std::string describe_volume(const Shape& s);
/// Whether `outer` holds `inner`, within a nanometre (bounds that went through decimal text).
bool inside(const Box& inner, const Box& outer);
/// Whether the shape (a sphere exactly, others by their bounds) reaches into the domain.
bool overlaps(const Shape& s, const Box& domain);

/// m/s per component: beyond any liquid's speed of sound many times over, well inside float32.
Range velocity_range();

}  // namespace pbf::scene_yaml
