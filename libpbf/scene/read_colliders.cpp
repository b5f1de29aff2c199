/// @file read_colliders.cpp
/// @brief The `colliders` list: each solid's shape, surface (friction, slip) and animation.
#include "pbf_shared.h"
#include "scene_math.hpp"
#include "scene_text.hpp"
#include "section_readers.hpp"

namespace pbf::scene_yaml {

namespace {

constexpr std::size_t kMaxColliders = PBF_MAX_COLLIDERS;  // what the kernels hold

/// At most this many keys per collider animation: a key on every frame of an hour at 240 fps.
constexpr std::size_t kMaxAnimationKeys = 1000000;

/// `animation:` of a collider: keyed offsets (type keys) or a sine, ramp or compress motion.
ColliderAnimation read_collider_animation(const Field& f) {
  const MapReader m(f, {"type", "keys", "interpolation", "translate", "rotate", "period"});
  ColliderAnimation a;
  a.type = m.get("keys") ? ColliderAnimation::Type::Keys : ColliderAnimation::Type::Sine;
  if (auto t = m.get("type"))
    a.type = static_cast<ColliderAnimation::Type>(to_choice(*t, scene_text::kColliderMotions));
  const Range degrees = interval(-1e5, 1e5, "[]", "degrees");
  const Range offset = interval(-scene_limits::kMaxCoordinate, scene_limits::kMaxCoordinate, "[]");
  if (a.type == ColliderAnimation::Type::Keys) {
    for (const char* k : {"translate", "rotate", "period"})
      if (m.get(k)) m.key_of(k).fail(std::string("\"") + k + "\" belongs to the sine, ramp and compress motions; keys give their own");
    const Field keys = m.require("keys");
    if (!keys.node.IsSequence() || keys.node.size() == 0) keys.expected("a non-empty sequence of keys");
    if (keys.node.size() > kMaxAnimationKeys)
      keys.fail("expected at most " + std::to_string(kMaxAnimationKeys) + " keys, got " + std::to_string(keys.node.size()));
    if (auto i = m.get("interpolation"))
      a.interpolation = static_cast<ColliderAnimation::Interpolation>(to_choice(*i, scene_text::kInterpolations));
    for (std::size_t k = 0; k < keys.node.size(); ++k) {
      const MapReader km(keys.item(k), {"time", "translate", "rotate"});
      ColliderAnimation::Key key;
      const Field time = km.require("time");
      const double earliest = a.keys.empty() ? 0.0 : a.keys.back().time;
      key.time = to_number(time, a.keys.empty() ? interval(0, 1e6, "[]")
                                                : interval(earliest, 1e6, "(]", "after the previous key's time"));
      opt_vec3(km, "translate", key.translate, offset);
      opt_vec3(km, "rotate", key.rotate, degrees);
      a.keys.push_back(key);
    }
    return a;
  }
  for (const char* k : {"keys", "interpolation"})
    if (m.get(k)) m.key_of(k).fail(std::string("\"") + k + "\" belongs to keyed motion (type: keys)");
  opt_vec3(m, "translate", a.translate, offset);
  opt_vec3(m, "rotate", a.rotate, degrees);
  opt_number(m, "period", a.period, interval(1e-3, 1e6, "[]"));
  return a;
}

}  // namespace

// Colliders may reach through the walls (a block standing on the floor), but must touch the domain.
std::vector<Collider> read_colliders(const Field& f, const Box& domain, const SolverSettings& solver,
                                     std::vector<std::string>& warnings) {
  if (!f.node.IsSequence()) f.expected("a sequence of colliders");
  if (f.node.size() > kMaxColliders) {
    f.fail("expected at most " + std::to_string(kMaxColliders) + " colliders, got " +
           std::to_string(f.node.size()));
  }
  std::vector<Collider> colliders;
  for (std::size_t i = 0; i < f.node.size(); ++i) {
    const MapReader m(f.item(i), {"box", "sphere", "mesh", "vdb", "friction", "slip", "adhesion", "animation"});
    Collider c;
    if (auto a = m.get("animation")) c.animation = read_collider_animation(*a);
    // A static shape's distance is needed only inside the domain; a moving one's everywhere.
    const ShapeContext files{&solver, c.animation ? nullptr : &domain, scene_math::largest_extent(domain), &warnings};
    const Shape s = read_shape(m, &files);
    if (!c.animation && !overlaps(s, domain)) {
      s.field.fail("expected a volume overlapping the domain " + format_box(domain) + ", got " +
                   describe_volume(s));
    }
    c.shape = s.file ? (s.level_set ? Collider::Shape::Vdb : Collider::Shape::Mesh)
                     : s.is_sphere ? Collider::Shape::Sphere : Collider::Shape::Box;
    if (s.file) c.file = *s.file;
    if (s.is_sphere) c.sphere = s.sphere; else c.box = s.box;
    opt_number(m, "friction", c.friction, interval(0, 1, "[]"));
    opt_number(m, "adhesion", c.adhesion, interval(0, 1, "[]"));
    if (auto slip = m.get("slip")) c.no_slip = to_choice(*slip, scene_text::kSlips) == 0;
    colliders.push_back(c);
  }
  return colliders;
}

}  // namespace pbf::scene_yaml
