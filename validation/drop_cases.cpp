// The zero-gravity drop (drop_cases.hpp): a block pulled round by surface tension, its oscillation
// measured from the second moments of the particle positions.
#include "drop_cases.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>

#include "pbf/cl.hpp"
#include "pbf/solver.hpp"

namespace pbf::validation {

namespace {

constexpr double kPi = 3.14159265358979323846;

Scene drop_scene(const DropCase& c) {
  Scene s;
  s.name = "drop";
  s.source = "drop";
  const double room = 1.5 * c.length;  // the domain leaves the drop and its oscillation clear of the walls
  s.domain.box = {{-room, -room, -room}, {room, room, room}};
  FluidVolume v;
  v.box = {{-c.length / 2, -c.width / 2, -c.width / 2}, {c.length / 2, c.width / 2, c.width / 2}};
  s.fluid = {v};
  s.output.particles = false;
  s.output.fps = c.fps;
  s.solver.particle_spacing = c.spacing;
  s.solver.kernel_radius = 2 * c.spacing;
  s.solver.gravity = {0, 0, 0};
  s.solver.surface_tension = c.sigma;
  if (c.max_density_error > 0) s.solver.max_density_error = c.max_density_error;
  if (c.viscosity >= 0) s.solver.viscosity = c.viscosity;
  return resolve_solver_defaults(s);
}

struct Shape {
  double centre[3] = {0, 0, 0};
  double aspect = 0;  ///< RMS extent along x over the mean of y's and z's
};

Shape shape_of(const ParticleFrame& f) {
  Shape s;
  const std::size_t n = f.size();
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) s.centre[a] += f.positions[3 * i + a] / n;
  double second[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) second[a] += std::pow(f.positions[3 * i + a] - s.centre[a], 2) / n;
  s.aspect = std::sqrt(second[0]) / (0.5 * (std::sqrt(second[1]) + std::sqrt(second[2])));
  return s;
}

// The cohesion's pair potential energy, U = -gamma M m sum_pairs int_r^h C(s) ds (M the particles'
// inertial mass, m the kernels'): what the rounding releases as the drop's pairs draw together.
class CohesionEnergy {
 public:
  CohesionEnergy(double gamma, double inertial_mass, double kernel_mass, double h) : h_(h) {
    // tail_[k] = int_{r_k}^h C(s) ds on kSamples + 1 points over [0, h], trapezoids of 8 pieces each.
    tail_.assign(kSamples + 1, 0.0);
    for (int k = kSamples - 1; k >= 0; --k) {
      double piece = 0;
      for (int q = 0; q < 8; ++q) piece += cohesion((k + (q + 0.5) / 8) * h / kSamples) * h / kSamples / 8;
      tail_[k] = tail_[k + 1] + piece;
    }
    scale_ = -gamma * inertial_mass * kernel_mass;
  }
  double of(const ParticleFrame& f) const {
    const std::size_t n = f.size();
    // Cells of size h: every pair within h is in neighboring cells.
    std::vector<std::array<long, 3>> cell(n);
    std::map<std::array<long, 3>, std::vector<std::size_t>> cells;
    for (std::size_t i = 0; i < n; ++i) {
      for (int a = 0; a < 3; ++a) cell[i][a] = static_cast<long>(std::floor(f.positions[3 * i + a] / h_));
      cells[cell[i]].push_back(i);
    }
    double u = 0;
    for (std::size_t i = 0; i < n; ++i)
      for (long dz = -1; dz <= 1; ++dz)
        for (long dy = -1; dy <= 1; ++dy)
          for (long dx = -1; dx <= 1; ++dx) {
            const auto it = cells.find({cell[i][0] + dx, cell[i][1] + dy, cell[i][2] + dz});
            if (it == cells.end()) continue;
            for (std::size_t j : it->second) {
              if (j <= i) continue;
              double r2 = 0;
              for (int a = 0; a < 3; ++a) r2 += std::pow(double(f.positions[3 * i + a]) - f.positions[3 * j + a], 2);
              if (r2 < h_ * h_) u += tail(std::sqrt(r2));
            }
          }
    return scale_ * u;
  }

 private:
  static constexpr int kSamples = 4096;
  double cohesion(double r) const {
    const double a = std::pow(h_ - r, 3) * std::pow(r, 3);
    return 32 / (kPi * std::pow(h_, 9)) * (2 * r > h_ ? a : 2 * a - std::pow(h_, 6) / 64);
  }
  double tail(double r) const {
    const double u = r / h_ * kSamples;
    const int k = std::min(static_cast<int>(u), kSamples - 1);
    return tail_[k] + (u - k) * (tail_[k + 1] - tail_[k]);
  }
  double h_, scale_ = 0;
  std::vector<double> tail_;
};

double kinetic_energy(const ParticleFrame& f, double mass) {
  double e = 0;
  for (std::size_t i = 0; i < f.size(); ++i)
    for (int a = 0; a < 3; ++a) e += 0.5 * mass * f.velocities[3 * i + a] * f.velocities[3 * i + a];
  return e;
}

}  // namespace

DropResult run_drop(const DropCase& c) {
  const Scene scene = drop_scene(c);
  ClContext cl("", false);
  Solver solver(scene, cl);
  const double mass = solver.constants().particle_mass;
  DropResult r;
  const double volume = c.length * c.width * c.width;
  r.radius = std::cbrt(3 * volume / (4 * kPi));
  r.rayleigh_period = 2 * kPi / std::sqrt(8 * c.sigma / (scene.solver.rest_density * std::pow(r.radius, 3)));
  const double block_area = 2 * (2 * c.length * c.width + c.width * c.width);
  r.released_surface_energy = c.sigma * (block_area - 4 * kPi * r.radius * r.radius);
  const int frames = static_cast<int>(std::lround(c.seconds * c.fps));
  const CohesionEnergy cohesion(surface_tension_coefficients(scene, solver.constants()).gamma, mass,
                                solver.constants().mass, scene.solver.kernel_radius);
  ParticleFrame f = solver.read_frame(0);
  const double u0 = cohesion.of(f);
  r.particles = f.size();
  const auto start = std::chrono::steady_clock::now();
  double first_crossing = 0;
  for (int k = 0; k <= frames; ++k) {
    if (k > 0) {
      solver.advance_frame();
      f = solver.read_frame(k);
    }
    r.times.push_back(f.time);
    r.aspect.push_back(shape_of(f).aspect);
    r.kinetic.push_back(kinetic_energy(f, mass));
    r.released.push_back(u0 - cohesion.of(f));
    r.worst_energy_gain = std::max(r.worst_energy_gain, r.kinetic.back() - r.released.back());
    r.peak_kinetic_energy = std::max(r.peak_kinetic_energy, r.kinetic.back());
    if (3 * k >= 2 * frames) r.settled_kinetic_energy = std::max(r.settled_kinetic_energy, r.kinetic.back());
    // The first crossing of aspect 1 (round), by linear interpolation between frames.
    const double a0 = k > 0 ? r.aspect[k - 1] - 1 : 1, a1 = r.aspect[k] - 1;
    if (k > 0 && first_crossing == 0 && a0 > 0 && a1 <= 0)
      first_crossing = r.times[k - 1] + (r.times[k] - r.times[k - 1]) * a0 / (a0 - a1);
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.measured_period = 4 * first_crossing;
  r.min_aspect = *std::min_element(r.aspect.begin(), r.aspect.end());
  r.final_aspect = r.aspect.back();
  r.final_particles = f.size();
  const Shape last = shape_of(f);
  for (std::size_t i = 0; i < f.size(); ++i) {
    double d2 = 0;
    for (int a = 0; a < 3; ++a) d2 += std::pow(f.positions[3 * i + a] - last.centre[a], 2);
    r.detached += d2 > std::pow(1.5 * r.radius, 2);
  }
  r.steps = solver.totals().steps;
  return r;
}

WettingResult run_wetting(const WettingCase& c) {
  Scene s;
  s.name = "wetting";
  s.source = "wetting";
  s.domain.box = {{0, 0, 0}, {0.016, 0.008, 0.016}};
  s.domain.adhesion = c.adhesion;
  FluidVolume v;
  v.box = {{0.006, 0, 0.006}, {0.010, 0.002, 0.010}};
  s.fluid = {v};
  s.output.particles = false;
  s.output.fps = 20;
  s.solver.particle_spacing = c.spacing;
  s.solver.kernel_radius = 2 * c.spacing;
  s.solver.surface_tension = c.sigma;
  const Scene scene = resolve_solver_defaults(s);
  ClContext cl("", false);
  Solver solver(scene, cl);
  const int frames = std::max(1, static_cast<int>(std::lround(c.seconds * scene.output.fps)));
  for (int k = 0; k < frames; ++k) solver.advance_frame();
  const ParticleFrame f = solver.read_frame(frames);
  WettingResult r;
  r.particles = f.size();
  // The cap: from the lowest layer's outermost particle to the highest particle, each counted to
  // its outer edge (half a spacing).
  double cx = 0, cz = 0, lowest = 1e30, highest = -1e30;
  for (std::size_t i = 0; i < f.size(); ++i) {
    cx += f.positions[3 * i] / f.size();
    cz += f.positions[3 * i + 2] / f.size();
    lowest = std::min<double>(lowest, f.positions[3 * i + 1]);
    highest = std::max<double>(highest, f.positions[3 * i + 1]);
  }
  double radius = 0;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f.positions[3 * i + 1] < lowest + 0.5 * c.spacing)
      radius = std::max(radius, std::hypot(f.positions[3 * i] - cx, f.positions[3 * i + 2] - cz));
  r.contact_radius = radius + 0.5 * c.spacing;
  r.height = highest - lowest + c.spacing;
  r.contact_angle = 2 * std::atan(r.height / r.contact_radius) * 180 / kPi;
  return r;
}

}  // namespace pbf::validation
