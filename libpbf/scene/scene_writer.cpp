/// @file scene_writer.cpp
/// @brief pbf::Scene -> YAML text with every key written, so a run records exactly what it used.
///
/// Loading the text gives an equal Scene: doubles are written as the shortest text that reads
/// back as the same value. Keys whose value means "decided later" are left out, since the file
/// format has no word for it: relaxation 0 (the solver's choice), and an unresolved (0)
/// kernel_radius or voxel_size in a Scene that was built in code rather than loaded.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>
#include <vector>

#include "pbf/scene.hpp"
#include "scene_text.hpp"

namespace pbf {
namespace {

using scene_text::format_number;
using scene_text::kAnimationTypes;
using scene_text::kColliderMotions;
using scene_text::kInterpolations;
using scene_text::kMeshFormats;
using scene_text::kSlips;
using scene_text::kSurfaceMethods;
using scene_text::kWalls;

// One `key: value` per call; doubles go out as text so that they round-trip exactly.
void put(YAML::Emitter& out, const char* key, double v) {
  out << YAML::Key << key << YAML::Value << format_number(v);
}
void put(YAML::Emitter& out, const char* key, int v) { out << YAML::Key << key << YAML::Value << v; }
void put(YAML::Emitter& out, const char* key, bool v) { out << YAML::Key << key << YAML::Value << v; }
void put(YAML::Emitter& out, const char* key, const std::string& v) {
  out << YAML::Key << key << YAML::Value << v;
}

void put(YAML::Emitter& out, const char* key, const Vec3& v) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double x : v) out << format_number(x);
  out << YAML::EndSeq;
}

void put_box(YAML::Emitter& out, const char* key, const Box& b) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginMap;
  put(out, "min", b.min);
  put(out, "max", b.max);
  out << YAML::EndMap;
}

void put_sphere(YAML::Emitter& out, const Sphere& s) {
  out << YAML::Key << "sphere" << YAML::Value << YAML::Flow << YAML::BeginMap;
  put(out, "center", s.center);
  put(out, "radius", s.radius);
  out << YAML::EndMap;
}

void write_output(YAML::Emitter& out, const OutputSettings& o) {
  out << YAML::Key << "output" << YAML::Value << YAML::BeginMap;
  put(out, "fps", o.fps);
  put(out, "frames", o.frames);
  out << YAML::Key << "particles" << YAML::Value << YAML::BeginMap;
  put(out, "enabled", o.particles);
  out << YAML::Key << "format" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  if (o.particle_formats.vtu) out << "vtu";
  if (o.particle_formats.ply) out << "ply";
  out << YAML::EndSeq << YAML::EndMap;

  out << YAML::Key << "surface" << YAML::Value << YAML::BeginMap;
  put(out, "enabled", o.surface.enabled);
  put(out, "method", kSurfaceMethods[static_cast<std::size_t>(o.surface.method)]);
  if (o.surface.voxel_size > 0) put(out, "voxel_size", o.surface.voxel_size);
  if (o.surface.kernel_scale > 0) put(out, "kernel_scale", o.surface.kernel_scale);
  if (o.surface.iso > 0) put(out, "iso", o.surface.iso);
  put(out, "smoothing", o.surface.smoothing);
  put(out, "density_grid", o.surface.density_grid);
  put(out, "velocity_grid", o.surface.velocity_grid);
  put(out, "half_float", o.surface.half_float);
  out << YAML::EndMap;

  out << YAML::Key << "mesh" << YAML::Value << YAML::BeginMap;
  put(out, "enabled", o.mesh.enabled);
  out << YAML::Key << "formats" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (MeshOutput::Format f : o.mesh.formats) out << kMeshFormats[static_cast<std::size_t>(f)];
  out << YAML::EndSeq;
  put(out, "adaptivity", o.mesh.adaptivity);
  out << YAML::EndMap;

  out << YAML::Key << "preview" << YAML::Value << YAML::BeginMap;
  put(out, "enabled", o.preview.enabled);
  put(out, "width", o.preview.width);
  put(out, "height", o.preview.height);
  if (o.preview.camera) {
    out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
    put(out, "position", o.preview.camera->position);
    put(out, "look_at", o.preview.camera->look_at);
    put(out, "fov", o.preview.camera->fov);
    out << YAML::EndMap;
  }
  out << YAML::EndMap;

  put(out, "checkpoint_every", o.checkpoint_every);
  put(out, "checkpoint_keep", o.checkpoint_keep);
  out << YAML::EndMap;
}

void write_solver(YAML::Emitter& out, const SolverSettings& s) {
  out << YAML::Key << "solver" << YAML::Value << YAML::BeginMap;
  auto put_auto = [&](const char* key, int v) {
    if (v > 0) put(out, key, v);
    else put(out, key, std::string("auto"));
  };
  put_auto("substeps", s.substeps);
  put(out, "cfl", s.cfl);
  put_auto("max_substeps", s.max_substeps);
  put_auto("iterations", s.iterations);
  put(out, "max_density_error", s.max_density_error);
  put(out, "min_iterations", s.min_iterations);
  put(out, "max_iterations", s.max_iterations);
  put(out, "chebyshev", s.chebyshev);
  put(out, "gravity", s.gravity);
  put(out, "particle_spacing", s.particle_spacing);
  if (s.kernel_radius > 0) put(out, "kernel_radius", s.kernel_radius);
  put(out, "rest_density", s.rest_density);
  if (s.relaxation > 0) put(out, "relaxation", s.relaxation);
  out << YAML::Key << "artificial_pressure" << YAML::Value << YAML::Flow << YAML::BeginMap;
  put(out, "k", s.artificial_pressure.k);
  put(out, "n", s.artificial_pressure.n);
  put(out, "dq", s.artificial_pressure.dq);
  out << YAML::EndMap;
  put(out, "vorticity", s.vorticity);
  put(out, "viscosity", s.viscosity);
  put(out, "surface_tension", s.surface_tension);
  if (s.max_particles > 0) put(out, "max_particles", static_cast<int>(s.max_particles));
  else put(out, "max_particles", std::string("auto"));
  out << YAML::EndMap;
}

void write_domain(YAML::Emitter& out, const Domain& d) {
  out << YAML::Key << "domain" << YAML::Value << YAML::BeginMap;
  put(out, "min", d.box.min);
  put(out, "max", d.box.max);
  put(out, "adhesion", d.adhesion);
  if (d.animation) {
    out << YAML::Key << "animation" << YAML::Value << YAML::BeginMap;
    put(out, "type", kAnimationTypes[static_cast<std::size_t>(d.animation->type)]);
    put(out, "wall", kWalls[static_cast<std::size_t>(d.animation->wall)]);
    put(out, "amplitude", d.animation->amplitude);
    put(out, "period", d.animation->period);
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
}

void put_shape_file(YAML::Emitter& out, const char* key, const ShapeFile& f) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  put(out, "file", f.file);
  if (!f.grid.empty()) put(out, "grid", f.grid);
  put(out, "scale", f.placement.scale);
  put(out, "rotate", f.placement.rotate);
  put(out, "translate", f.placement.translate);
  out << YAML::EndMap;
}

void put_animation(YAML::Emitter& out, const ColliderAnimation& a) {
  out << YAML::Key << "animation" << YAML::Value << YAML::BeginMap;
  put(out, "type", kColliderMotions[static_cast<std::size_t>(a.type)]);
  if (a.type == ColliderAnimation::Type::Keys) {
    put(out, "interpolation", kInterpolations[static_cast<std::size_t>(a.interpolation)]);
    out << YAML::Key << "keys" << YAML::Value << YAML::BeginSeq;
    for (const auto& k : a.keys) {
      out << YAML::Flow << YAML::BeginMap;
      put(out, "time", k.time);
      put(out, "translate", k.translate);
      put(out, "rotate", k.rotate);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  } else {
    put(out, "translate", a.translate);
    put(out, "rotate", a.rotate);
    put(out, "period", a.period);
  }
  out << YAML::EndMap;
}

void write_whitewater(YAML::Emitter& out, const WhitewaterSettings& w) {
  out << YAML::Key << "whitewater" << YAML::Value << YAML::BeginMap;
  put(out, "enabled", w.enabled);
  const auto potential = [&](const char* key, const WhitewaterSettings::Potential& p) {
    out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginMap;
    put(out, "min", p.min);
    put(out, "max", p.max);
    put(out, "rate", p.rate);
    out << YAML::EndMap;
  };
  potential("trapped_air", w.trapped_air);
  potential("wave_crest", w.wave_crest);
  out << YAML::Key << "speed" << YAML::Value << YAML::Flow << YAML::BeginMap;
  put(out, "min", w.min_speed);
  put(out, "max", w.max_speed);
  out << YAML::EndMap;
  put(out, "lifetime", w.lifetime);
  put(out, "drag", w.drag);
  put(out, "buoyancy", w.buoyancy);
  put(out, "bubble_drag", w.bubble_drag);
  if (w.max_particles > 0) put(out, "max_particles", static_cast<int>(w.max_particles));
  else put(out, "max_particles", std::string("auto"));
  out << YAML::EndMap;
}

void write_fluid(YAML::Emitter& out, const std::vector<FluidVolume>& fluid) {
  out << YAML::Key << "fluid" << YAML::Value << YAML::BeginSeq;
  for (const auto& v : fluid) {
    out << YAML::BeginMap;
    switch (v.shape) {
      case FluidVolume::Shape::Box: put_box(out, "box", v.box); break;
      case FluidVolume::Shape::Sphere: put_sphere(out, v.sphere); break;
      case FluidVolume::Shape::Mesh: put_shape_file(out, "mesh", v.file); break;
      case FluidVolume::Shape::Vdb: put_shape_file(out, "vdb", v.file); break;
    }
    put(out, "velocity", v.velocity);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

void write_colliders(YAML::Emitter& out, const std::vector<Collider>& colliders) {
  out << YAML::Key << "colliders" << YAML::Value;
  if (colliders.empty()) out << YAML::Flow;  // `colliders: []` rather than a block on its own line
  out << YAML::BeginSeq;
  for (const auto& c : colliders) {
    out << YAML::BeginMap;
    switch (c.shape) {
      case Collider::Shape::Box: put_box(out, "box", c.box); break;
      case Collider::Shape::Sphere: put_sphere(out, c.sphere); break;
      case Collider::Shape::Mesh: put_shape_file(out, "mesh", c.file); break;
      case Collider::Shape::Vdb: put_shape_file(out, "vdb", c.file); break;
    }
    put(out, "friction", c.friction);
    put(out, "slip", kSlips[c.no_slip ? 0 : 1]);  // kSlips[0] is no_slip, as the loader reads it
    put(out, "adhesion", c.adhesion);
    if (c.animation) put_animation(out, *c.animation);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

void write_emitters(YAML::Emitter& out, const std::vector<Emitter>& emitters) {
  out << YAML::Key << "emitters" << YAML::Value;
  if (emitters.empty()) out << YAML::Flow;
  out << YAML::BeginSeq;
  for (const auto& e : emitters) {
    out << YAML::BeginMap;
    if (e.shape == Emitter::Shape::Box) {
      put_box(out, "box", e.box);
    } else if (e.shape == Emitter::Shape::Sphere) {
      put_sphere(out, e.sphere);
    } else {
      out << YAML::Key << "disc" << YAML::Value << YAML::Flow << YAML::BeginMap;
      put(out, "center", e.sphere.center);
      put(out, "normal", e.normal);
      put(out, "radius", e.sphere.radius);
      out << YAML::EndMap;
    }
    put(out, "velocity", e.velocity);
    put(out, "start", e.start);
    if (std::isfinite(e.end)) put(out, "end", e.end);  // absent: the run's end
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

void write_sinks(YAML::Emitter& out, const std::vector<Sink>& sinks) {
  out << YAML::Key << "sinks" << YAML::Value;
  if (sinks.empty()) out << YAML::Flow;
  out << YAML::BeginSeq;
  for (const auto& k : sinks) {
    out << YAML::BeginMap;
    if (k.shape == Sink::Shape::Box) put_box(out, "box", k.box); else put_sphere(out, k.sphere);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

}  // namespace

std::string to_yaml(const Scene& scene) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  put(out, "version", 1);
  put(out, "name", scene.name);
  write_output(out, scene.output);
  write_solver(out, scene.solver);
  write_domain(out, scene.domain);
  write_fluid(out, scene.fluid);
  write_colliders(out, scene.colliders);
  write_emitters(out, scene.emitters);
  write_sinks(out, scene.sinks);
  write_whitewater(out, scene.whitewater);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace pbf
