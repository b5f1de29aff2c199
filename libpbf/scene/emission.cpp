/// @file emission.cpp
/// @brief The emitters' batches on the lattice and their schedule (see emission.hpp).
#include "pbf/emission.hpp"

#include "pbf/lattice.hpp"
#include "scene_math.hpp"
#include "scene_text.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace pbf {

namespace {

using scene_math::dot;

Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

Vec3 normalized(const Vec3& v) {
  const double l = std::sqrt(dot(v, v));
  return {v[0] / l, v[1] / l, v[2] / l};
}

// A box or sphere: the points of the global lattice (as the initial fluid fills it) inside it.
std::vector<Vec3> volume_points(const Scene& scene, const Emitter& e) {
  Scene one = scene;
  FluidVolume v;
  v.shape = e.shape == Emitter::Shape::Box ? FluidVolume::Shape::Box : FluidVolume::Shape::Sphere;
  v.box = e.box;
  v.sphere = e.sphere;
  one.fluid = {v};
  one.colliders.clear();  // an emitter's batch is what it injects, solids or not
  return fill_lattice(one).positions;
}

// A disc: one square-lattice layer in its plane (disc_axes), centred on it.
std::vector<Vec3> disc_points(const Emitter& e, double s) {
  const auto [u, w] = disc_axes(e.normal);
  const double r = e.sphere.radius / s;
  const long reach = static_cast<long>(std::floor(r + 1e-9));
  std::vector<Vec3> points;
  for (long j = -reach; j <= reach; ++j)
    for (long i = -reach; i <= reach; ++i) {
      if (static_cast<double>(i * i + j * j) > r * r * (1 + 1e-9)) continue;
      Vec3 p;
      for (int a = 0; a < 3; ++a) p[a] = e.sphere.center[a] + s * (i * u[a] + j * w[a]);
      points.push_back(p);
    }
  return points;
}

/// Beyond any capacity (2^31 particles), and exact in a double: counts saturate here.
constexpr double kManyBatches = 4503599627370496.0;  // 2^52

}  // namespace

std::array<Vec3, 2> disc_axes(const Vec3& normal) {
  int least = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(normal[a]) < std::abs(normal[least])) least = a;
  Vec3 axis{0, 0, 0};
  axis[least] = 1;
  const Vec3 u = normalized(cross(normal, axis));
  return {u, cross(normal, u)};
}

std::uint64_t EmitterPlan::batches_until(double t) const {
  if (points.empty() || t < start) return 0;
  // A relative tolerance, so a batch born exactly at a step's start is not lost to rounding.
  const double slack = 1e-9 * interval;
  double due = std::floor((t - start + slack) / interval) + 1;
  if (std::isfinite(end)) due = std::min(due, std::max(0.0, std::ceil((end - start - slack) / interval)));  // birth < end
  return static_cast<std::uint64_t>(std::min(due, kManyBatches));
}

double EmitterPlan::volume_rate(double spacing) const {
  return static_cast<double>(points.size()) * spacing * spacing * spacing / interval;
}

std::vector<EmitterPlan> plan_emitters(const Scene& scene) {
  const double s = scene.solver.particle_spacing;
  std::vector<EmitterPlan> plans;
  for (const Emitter& e : scene.emitters) {
    EmitterPlan p;
    p.velocity = e.velocity;
    p.start = e.start;
    p.end = e.end;
    const double speed = std::sqrt(dot(e.velocity, e.velocity));
    if (e.shape == Emitter::Shape::Disc) {
      p.points = disc_points(e, s);
      p.interval = s / dot(e.velocity, e.normal);
    } else {
      p.points = volume_points(scene, e);
      const Vec3 along = normalized(e.velocity);
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const Vec3& x : p.points) {
        lo = std::min(lo, dot(x, along));
        hi = std::max(hi, dot(x, along));
      }
      p.interval = ((p.points.empty() ? 0 : hi - lo) + s) / speed;
    }
    plans.push_back(std::move(p));
  }
  return plans;
}

std::uint64_t particles_emitted_until(const std::vector<EmitterPlan>& plans, double t) {
  double total = 0;  // saturates, like batches_until: far beyond any capacity either way
  for (const EmitterPlan& p : plans) total += static_cast<double>(p.batches_until(t)) * static_cast<double>(p.points.size());
  return static_cast<std::uint64_t>(std::min(total, kManyBatches));
}

std::uint64_t particle_capacity(const Scene& scene, const std::vector<EmitterPlan>& plans, std::uint64_t initial) {
  const double run_end = scene.output.frames / scene.output.fps;
  const std::uint64_t reach = initial + particles_emitted_until(plans, run_end);
  const std::uint32_t given = scene.solver.max_particles;
  if (given == 0 && reach >= (std::uint64_t{1} << 31)) {
    throw SceneError(scene.where("emitters"), "emitters",
                     "expected emitters injecting fewer than 2^31 particles by the last frame (the capacity "
                     "solver.max_particles: auto allocates), got about " +
                         scene_text::short_number(static_cast<double>(reach)) +
                         ": end them sooner, or give solver.max_particles and sinks that keep the count down");
  }
  if (given == 0) return reach;
  const std::string key = "solver.max_particles";
  if (given < initial)
    throw SceneError(scene.where(key), key,
                     "expected at least the initial fluid's " + std::to_string(initial) + " particles, got " +
                         std::to_string(given));
  if (given < reach && scene.sinks.empty())
    throw SceneError(scene.where(key), key,
                     "expected at least " + std::to_string(reach) + " (the initial " + std::to_string(initial) +
                         " particles plus what the emitters inject by the last frame; the scene has no sinks), got " +
                         std::to_string(given) + ": raise it or leave it auto");
  return given;
}

}  // namespace pbf
