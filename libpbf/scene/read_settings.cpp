/// @file read_settings.cpp
/// @brief The `domain`, `solver` and `output` sections: the box and its moving wall, the solver's
/// settings, and what each frame writes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "scene_math.hpp"
#include "scene_text.hpp"
#include "section_readers.hpp"

namespace pbf::scene_yaml {

using scene_math::largest_extent;
using scene_text::format_number;

namespace {

// ------------------------------------------------------------------------------ domain

/// `domain.animation`: the moving wall, its travel bounded by the domain's size along its axis.
WallAnimation read_wall_animation(const Field& f, const Box& domain) {
  const MapReader m(f, {"type", "wall", "amplitude", "period"});
  WallAnimation anim;
  if (auto t = m.get("type")) anim.type = static_cast<WallAnimation::Type>(to_choice(*t, scene_text::kAnimationTypes));
  if (auto w = m.get("wall")) anim.wall = static_cast<WallAnimation::Wall>(to_choice(*w, scene_text::kWalls));

  using Wall = WallAnimation::Wall;
  const bool along_x = anim.wall == Wall::MinX || anim.wall == Wall::MaxX || anim.wall == Wall::BothX;
  const bool both = anim.wall == Wall::BothX || anim.wall == Wall::BothZ;
  const int axis = along_x ? 0 : 2;
  const double extent = domain.max[axis] - domain.min[axis];
  // A wall must not reach the opposite one; two walls moving together must not meet.
  const std::string axis_name = along_x ? "x" : "z";
  const Range amplitude =
      both ? interval(0, extent / 2, "[)", "less than half the domain extent along " + axis_name)
           : interval(0, extent, "[)", "less than the domain extent along " + axis_name);
  opt_number(m, "amplitude", anim.amplitude, amplitude);
  // A millisecond to about eleven days: beyond them the wall's phase t / period is noise or inf.
  opt_number(m, "period", anim.period, interval(1e-3, 1e6, "[]"));
  return anim;
}

// ------------------------------------------------------------------------------ solver

double smallest_extent(const Box& b) {
  return std::min({b.max[0] - b.min[0], b.max[1] - b.min[1], b.max[2] - b.min[2]});
}

double largest_coordinate(const Box& b) {
  double m = 0;
  for (int a = 0; a < 3; ++a) m = std::max({m, std::abs(b.min[a]), std::abs(b.max[a])});
  return m;
}

/// The distance between neighboring float32 values at x (the device stores positions in float32).
double float32_step(double x) {
  const float f = static_cast<float>(x);
  return static_cast<double>(std::nextafter(f, std::numeric_limits<float>::infinity())) - f;
}

/// particle_spacing: the kernels' float32 constants (poly6 ~ 1/h^9) stay finite and normal for
/// spacings in [1e-4, 1e3] m, and at least one spacing must fit the domain.
Range spacing_range(const Box& domain) {
  const double extent = smallest_extent(domain);
  return extent <= 1e3 ? interval(1e-4, extent, "[)", "less than the smallest domain extent") : interval(1e-4, 1e3, "[]");
}

/// The device holds positions in float32: a spacing of fewer than kMinSpacingInUlps float32
/// steps at the domain's largest coordinate would put particles on shared positions (a tank
/// near x = 1e6 m has 0.0625 m steps).
void check_float32_resolution(const MapReader& m, double spacing, const Box& domain) {
  const double far = largest_coordinate(domain);
  const double step = float32_step(far);
  const double least = scene_limits::kMinSpacingInUlps * step;
  if (spacing >= least) return;
  char text[160];
  std::snprintf(text, sizeof text,
                "expected a spacing of at least %.3g (%g float32 steps: positions near %g m are %.3g m apart in "
                "float32; move the domain nearer the origin), got ",
                least, scene_limits::kMinSpacingInUlps, far, step);
  m.at("particle_spacing").fail(text + format_number(spacing));
}

// ------------------------------------------------------------------------------ output

/// v rounded to two significant digits, for bounds that messages print ("4e-07", not
/// "4.0000000000000003e-07") and whose exact value does not matter.
double two_digits(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2g", v);
  return std::strtod(text, nullptr);
}

SurfaceOutput read_surface(const MapReader& output, const SolverSettings& solver, const Box& domain) {
  const MapReader m = output.map("surface", {"enabled", "method", "resolution", "voxel_size", "kernel_scale", "iso",
                                             "smoothing", "density_grid", "velocity_grid", "half_float"});
  SurfaceOutput s;
  opt_bool(m, "enabled", s.enabled);
  if (auto f = m.get("method")) s.method = static_cast<SurfaceOutput::Method>(to_choice(*f, scene_text::kSurfaceMethods));
  opt_number(m, "resolution", s.resolution, interval(0.25, 16, "[]", "voxels per particle spacing"));
  s.voxel_size = solver.particle_spacing / s.resolution;
  // The surfacer indexes voxels within +-2^22 of the origin (surface/rasterize.cpp): the domain's
  // coordinates must stay inside that, with room for the kernel's reach.
  const double coarsest = largest_extent(domain);
  const double finest = two_digits(largest_coordinate(domain) / 4e6);
  if (auto f = m.get("voxel_size")) {
    if (m.get("resolution")) m.key_of("resolution").fail("give either resolution or voxel_size, not both");
    s.voxel_size = to_number(*f, interval(finest, coarsest, "(]",
                                          "more than 1/4000000 of the largest |coordinate|, at most the largest domain extent"));
  }
  s.kernel_scale = solver.kernel_radius / solver.particle_spacing;
  opt_number(m, "kernel_scale", s.kernel_scale, interval(1, 4, "[]", "kernel radius in particle spacings"));
  s.iso = surface_default_iso(s.method);
  opt_number(m, "iso", s.iso, interval(0, 1, "()"));
  opt_integer(m, "smoothing", s.smoothing, interval(0, 100, "[]"));
  opt_bool(m, "density_grid", s.density_grid);
  opt_bool(m, "velocity_grid", s.velocity_grid);
  opt_bool(m, "half_float", s.half_float);
  return s;
}

MeshOutput read_mesh(const MapReader& output) {
  const MapReader m = output.map("mesh", {"enabled", "formats", "adaptivity"});
  MeshOutput o;
  opt_bool(m, "enabled", o.enabled);
  if (auto f = m.get("formats")) {
    if (!f->node.IsSequence() || f->node.size() == 0) f->expected("a non-empty sequence of ply, vtp, obj");
    o.formats.clear();
    for (std::size_t i = 0; i < f->node.size(); ++i) {
      const auto format = static_cast<MeshOutput::Format>(to_choice(f->item(i), scene_text::kMeshFormats));
      if (std::find(o.formats.begin(), o.formats.end(), format) != o.formats.end())
        f->item(i).fail("format listed twice");
      o.formats.push_back(format);
    }
  }
  opt_number(m, "adaptivity", o.adaptivity, interval(0, 1, "[]"));
  return o;
}

Camera read_camera(const Field& f) {
  const MapReader m(f, {"position", "look_at", "fov"});
  Camera c;
  c.position = to_position(m.require("position"));
  const Field look_at = m.require("look_at");
  c.look_at = to_position(look_at);
  if (c.look_at == c.position) {
    look_at.fail("expected a point other than position " + format_vec(c.position) + ", got " +
                 format_vec(c.look_at));
  }
  opt_number(m, "fov", c.fov, interval(1, 179, "()"));
  return c;
}

PreviewOutput read_preview(const MapReader& output) {
  const MapReader m = output.map("preview", {"enabled", "width", "height", "camera"});
  PreviewOutput p;
  opt_bool(m, "enabled", p.enabled);
  opt_integer(m, "width", p.width, interval(16, 8192, "[]"));
  opt_integer(m, "height", p.height, interval(16, 8192, "[]"));
  if (auto c = m.get("camera")) p.camera = read_camera(*c);
  return p;
}

/// `format: vtu`, `format: ply` or `format: [vtu, ply]`.
ParticleFormats read_particle_formats(const Field& f) {
  const std::vector<std::string> names = {"vtu", "ply"};
  std::vector<Field> items;
  if (f.node.IsSequence()) {
    if (f.node.size() == 0) f.expected("vtu, ply or a list of them");
    for (std::size_t i = 0; i < f.node.size(); ++i) items.push_back(f.item(i));
  } else {
    items.push_back(f);
  }
  ParticleFormats formats{false, false};
  for (const Field& item : items) {
    bool& on = to_choice(item, names) == 0 ? formats.vtu : formats.ply;
    if (on) item.fail("expected each format once, got " + describe(item.node) + " twice");
    on = true;
  }
  return formats;
}

/// `particles: true | false` or `particles: {enabled, format}`.
void read_particles(const MapReader& output, OutputSettings& o) {
  const std::optional<Field> f = output.get("particles");
  if (!f) return;
  if (!f->node.IsMap()) {
    if (f->node.IsScalar()) {
      o.particles = to_bool(*f);
      return;
    }
    f->expected("true, false or a map {enabled, format}");
  }
  const MapReader p(*f, {"enabled", "format"});
  opt_bool(p, "enabled", o.particles);
  if (auto format = p.get("format")) o.particle_formats = read_particle_formats(*format);
}

}  // namespace

Domain read_domain(const Field& f) {
  const MapReader m(f, {"min", "max", "adhesion", "animation"});
  Domain d;
  d.box = read_min_max(m);
  opt_number(m, "adhesion", d.adhesion, interval(0, 1, "[]"));
  if (auto a = m.get("animation")) d.animation = read_wall_animation(*a, d.box);
  return d;
}

SolverSettings read_solver(const MapReader& scene, const Box& domain) {
  const MapReader m = scene.map("solver", {"substeps", "iterations", "cfl", "max_substeps", "max_density_error",
                                           "min_iterations", "max_iterations", "chebyshev", "gravity",
                                           "particle_spacing", "kernel_radius", "rest_density", "relaxation",
                                           "artificial_pressure", "vorticity", "viscosity", "surface_tension",
                                           "max_particles"});
  SolverSettings s;
  opt_auto_integer(m, "substeps", s.substeps, interval(1, 100, "[]"));
  opt_auto_integer(m, "iterations", s.iterations, interval(1, 100, "[]"));
  opt_number(m, "cfl", s.cfl, interval(0, 2, "(]"));
  opt_auto_integer(m, "max_substeps", s.max_substeps, interval(1, 1000, "[]"));
  opt_number(m, "max_density_error", s.max_density_error, interval(0, 0.5, "()"));
  opt_integer(m, "max_iterations", s.max_iterations, interval(1, 1000, "[]"));
  opt_integer(m, "min_iterations", s.min_iterations,
              interval(0, s.max_iterations, "[]", "at most solver.max_iterations"));
  opt_number(m, "chebyshev", s.chebyshev, interval(0, 1, "[)"));
  opt_vec3(m, "gravity", s.gravity, interval(-1e4, 1e4, "[]"));
  opt_number(m, "particle_spacing", s.particle_spacing, spacing_range(domain));
  check_float32_resolution(m, s.particle_spacing, domain);
  s.kernel_radius = 2 * s.particle_spacing;
  // Open below: a kernel of exactly one spacing reaches no neighbor of the rest lattice (r < h),
  // so the constraint's scale is 0 and the solver's constants (k / scale) are inf or NaN.
  opt_number(m, "kernel_radius", s.kernel_radius,
             interval(s.particle_spacing, 4 * s.particle_spacing, "(]", "1 to 4 x particle_spacing"));
  opt_number(m, "rest_density", s.rest_density, interval(0.1, 100000, "[]"));
  // Absent, relaxation stays 0: the solver picks it from the kernel (solver/parameters).
  if (auto r = m.get("relaxation")) s.relaxation = to_number(*r, interval(1e-30, 1e30, "[]"));

  const MapReader ap = m.map("artificial_pressure", {"k", "n", "dq"});
  opt_number(ap, "k", s.artificial_pressure.k, interval(0, 10, "[]"));
  opt_number(ap, "n", s.artificial_pressure.n, interval(1, 8, "[]"));
  opt_number(ap, "dq", s.artificial_pressure.dq, interval(0, 1, "()"));

  opt_number(m, "vorticity", s.vorticity, interval(0, 100, "[]"));
  opt_number(m, "viscosity", s.viscosity, interval(0, 1, "[]"));
  opt_number(m, "surface_tension", s.surface_tension, interval(0, 10, "[]"));
  int max_particles = 0;
  opt_auto_integer(m, "max_particles", max_particles, interval(1, 2147483647, "[]"));
  s.max_particles = static_cast<std::uint32_t>(max_particles);
  return s;
}

WhitewaterSettings read_whitewater(const MapReader& scene) {
  const MapReader m = scene.map("whitewater", {"enabled", "trapped_air", "wave_crest", "speed", "lifetime", "drag",
                                               "buoyancy", "bubble_drag", "max_particles"});
  WhitewaterSettings w;
  opt_bool(m, "enabled", w.enabled);
  const auto potential = [&](const char* key, WhitewaterSettings::Potential& p, double top) {
    const MapReader k = m.map(key, {"min", "max", "rate"});
    opt_number(k, "min", p.min, interval(0, top, "[)"));
    opt_number(k, "max", p.max, interval(p.min, top, "(]", "above min"));
    opt_number(k, "rate", p.rate, interval(0, 1e6, "[]", "diffuse particles per fluid particle per second"));
  };
  potential("trapped_air", w.trapped_air, 1e4);
  potential("wave_crest", w.wave_crest, 1e4);
  const MapReader speed = m.map("speed", {"min", "max"});
  opt_number(speed, "min", w.min_speed, interval(0, 1e4, "[)"));
  opt_number(speed, "max", w.max_speed, interval(w.min_speed, 1e4, "(]", "above min"));
  opt_number(m, "lifetime", w.lifetime, interval(1e-3, 1e4, "[]"));
  opt_number(m, "drag", w.drag, interval(0, 1e3, "[]"));
  opt_number(m, "buoyancy", w.buoyancy, interval(0, 100, "[]"));
  opt_number(m, "bubble_drag", w.bubble_drag, interval(0, 1, "[]"));
  int max_particles = 0;
  opt_auto_integer(m, "max_particles", max_particles, interval(1, 2147483647, "[]"));
  w.max_particles = static_cast<std::uint32_t>(max_particles);
  return w;
}

OutputSettings read_output(const MapReader& scene, const SolverSettings& solver, const Box& domain) {
  const MapReader m = scene.map("output", {"fps", "frames", "particles", "surface", "mesh", "preview",
                                           "checkpoint_every", "checkpoint_keep"});
  OutputSettings o;
  // At least one frame per 100 s: frame times f / fps and the step 1 / (fps x substeps) stay
  // meaningful (fps 1e-320 would make them infinite).
  opt_number(m, "fps", o.fps, interval(0.01, 1000, "[]"));
  opt_integer(m, "frames", o.frames, interval(0, 1000000, "[]"));
  read_particles(m, o);
  o.surface = read_surface(m, solver, domain);
  o.mesh = read_mesh(m);
  o.preview = read_preview(m);
  opt_integer(m, "checkpoint_every", o.checkpoint_every, at_least(0));
  opt_integer(m, "checkpoint_keep", o.checkpoint_keep, at_least(1));
  return o;
}

}  // namespace pbf::scene_yaml
