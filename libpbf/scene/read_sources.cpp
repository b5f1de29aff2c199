/// @file read_sources.cpp
/// @brief The `emitters` and `sinks` lists: where fluid enters the scene and where it leaves.
#include <algorithm>
#include <cmath>

#include "scene_math.hpp"
#include "section_readers.hpp"

namespace pbf::scene_yaml {

using scene_limits::kMaxCoordinate;
using scene_math::dot;

namespace {

/// A disc's bounding box: the centre plus r sqrt(1 - n_a^2) along each axis.
Box disc_bounds(const Vec3& center, const Vec3& normal, double radius) {
  Box b;
  for (int a = 0; a < 3; ++a) {
    const double reach = radius * std::sqrt(std::max(0.0, 1.0 - normal[a] * normal[a]));
    b.min[a] = center[a] - reach;
    b.max[a] = center[a] + reach;
  }
  return b;
}

/// A box, sphere or disc inside the domain; its velocity (a disc's may be a speed along its normal)
/// and the time it runs.
Emitter read_emitter(const Field& f, const Box& domain) {
  const MapReader m(f, {"box", "sphere", "disc", "velocity", "speed", "start", "end"});
  Emitter e;
  Box bounds;
  Field shape_field = m.self();
  require_one_of(m, {"box", "sphere", "disc"});
  const auto disc = m.get("disc");
  if (disc) {
    shape_field = *disc;
    const MapReader dm(*disc, {"center", "normal", "radius"});
    e.shape = Emitter::Shape::Disc;
    e.sphere.center = to_position(dm.require("center"));
    e.sphere.radius = to_number(dm.require("radius"), interval(0, kMaxCoordinate, "(]"));
    if (auto n = dm.get("normal")) {
      const Vec3 normal = to_vec3(*n, interval(-1e6, 1e6, "[]"));
      const double length = std::sqrt(dot(normal, normal));
      if (!(length > 1e-12)) n->fail("expected a non-zero direction, got " + format_vec(normal));
      for (int a = 0; a < 3; ++a) e.normal[a] = normal[a] / length;
    }
    bounds = disc_bounds(e.sphere.center, e.normal, e.sphere.radius);
  } else {
    const Shape s = read_shape(m);
    shape_field = s.field;
    e.shape = s.is_sphere ? Emitter::Shape::Sphere : Emitter::Shape::Box;
    if (s.is_sphere) e.sphere = s.sphere; else e.box = s.box;
    bounds = s.bounds;
  }
  if (!inside(bounds, domain))
    shape_field.fail("expected an emitter inside the domain " + format_box(domain) + ", got " + format_box(bounds));

  const auto velocity = m.get("velocity");
  const auto speed = m.get("speed");
  if (velocity && speed) m.key_of("speed").fail("give either velocity or speed, not both");
  if (speed && !disc) m.key_of("speed").fail("unknown key for a box or sphere emitter (speed is a disc's, along its normal); give velocity");
  if (!velocity && !speed)
    m.self().fail(disc ? R"(missing required key "velocity" or "speed")" : R"(missing required key "velocity")");
  if (speed) {
    const double v = to_number(*speed, interval(0, 1e4, "(]"));
    for (int a = 0; a < 3; ++a) e.velocity[a] = v * e.normal[a];
  } else {
    e.velocity = to_vec3(*velocity, velocity_range());
    if (disc && !(dot(e.velocity, e.normal) > 0))
      velocity->fail("expected a velocity leaving the disc (velocity . normal > 0, normal " + format_vec(e.normal) +
                     "), got " + format_vec(e.velocity));
    if (!disc && !(dot(e.velocity, e.velocity) > 0))
      velocity->fail("expected a non-zero velocity (the emitter refills as its fluid moves out), got " +
                     format_vec(e.velocity));
  }
  opt_number(m, "start", e.start, interval(0, 1e6, "[]"));
  e.end = kInf;
  if (auto end = m.get("end")) e.end = to_number(*end, interval(e.start, 1e6, "(]", "after start"));
  return e;
}

}  // namespace

std::vector<Emitter> read_emitters(const Field& f, const Box& domain) {
  if (!f.node.IsSequence()) f.expected("a sequence of emitters");
  if (f.node.size() > scene_limits::kMaxEmitters)
    f.fail("expected at most " + std::to_string(scene_limits::kMaxEmitters) + " emitters, got " +
           std::to_string(f.node.size()));
  std::vector<Emitter> emitters;
  for (std::size_t i = 0; i < f.node.size(); ++i) emitters.push_back(read_emitter(f.item(i), domain));
  return emitters;
}

std::vector<Sink> read_sinks(const Field& f, const Box& domain) {
  if (!f.node.IsSequence()) f.expected("a sequence of sinks");
  if (f.node.size() > scene_limits::kMaxSinks)
    f.fail("expected at most " + std::to_string(scene_limits::kMaxSinks) + " sinks, got " + std::to_string(f.node.size()));
  std::vector<Sink> sinks;
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    const Shape s = read_shape(MapReader(f.item(i), {"box", "sphere"}));
    if (!overlaps(s, domain))
      s.field.fail("expected a volume overlapping the domain " + format_box(domain) + ", got " + describe_volume(s));
    Sink k;
    k.shape = s.is_sphere ? Sink::Shape::Sphere : Sink::Shape::Box;
    if (s.is_sphere) k.sphere = s.sphere; else k.box = s.box;
    sinks.push_back(k);
  }
  return sinks;
}

}  // namespace pbf::scene_yaml
