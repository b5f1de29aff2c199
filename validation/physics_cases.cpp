#include "physics_cases.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

#include "pbf/cl.hpp"
#include "pbf/solver.hpp"

namespace pbf::validation {

namespace {

constexpr double kG = 9.81;

double seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double speed2(const ParticleFrame& f, std::size_t i) {
  double v2 = 0;
  for (int a = 0; a < 3; ++a) v2 += double(f.velocities[3 * i + a]) * f.velocities[3 * i + a];
  return v2;
}

double kinetic(const ParticleFrame& f, double mass) {
  double e = 0;
  for (std::size_t i = 0; i < f.size(); ++i) e += 0.5 * mass * speed2(f, i);
  return e;
}

double potential(const ParticleFrame& f, double mass) {
  double e = 0;
  for (std::size_t i = 0; i < f.size(); ++i) e += mass * kG * f.positions[3 * i + 1];
  return e;
}

double max_speed(const ParticleFrame& f) {
  double m = 0;
  for (std::size_t i = 0; i < f.size(); ++i) m = std::max(m, speed2(f, i));
  return std::sqrt(m);
}

double mean_compression(const ParticleFrame& f, double rho0) {
  double c = 0;
  for (float d : f.densities) c += std::max(0.0, d / rho0 - 1.0);
  return f.size() ? c / f.size() : 0;
}

// Particles with another particle closer than `radius` (a hash grid of that cell size).
std::size_t coincident(const ParticleFrame& f, double radius) {
  auto cell = [&](std::size_t i, int a) { return static_cast<std::int64_t>(std::floor(f.positions[3 * i + a] / radius)); };
  auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) { return (x * 73856093) ^ (y * 19349663) ^ (z * 83492791); };
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells;
  for (std::size_t i = 0; i < f.size(); ++i) cells[key(cell(i, 0), cell(i, 1), cell(i, 2))].push_back(i);
  std::size_t count = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    bool hit = false;
    for (int dz = -1; dz <= 1 && !hit; ++dz)
      for (int dy = -1; dy <= 1 && !hit; ++dy)
        for (int dx = -1; dx <= 1 && !hit; ++dx) {
          const auto it = cells.find(key(cell(i, 0) + dx, cell(i, 1) + dy, cell(i, 2) + dz));
          if (it == cells.end()) continue;
          for (std::size_t j : it->second) {
            double d2 = 0;
            for (int a = 0; a < 3; ++a) d2 += std::pow(f.positions[3 * i + a] - f.positions[3 * j + a], 2);
            if (j != i && d2 < radius * radius) {
              hit = true;
              break;
            }
          }
        }
    count += hit;
  }
  return count;
}

Scene block_scene(const char* name, const Box& domain, const Box& water, double spacing, const SolverChoice& c) {
  Scene s;
  s.name = name;
  s.source = name;
  s.domain.box = domain;
  FluidVolume v;
  v.box = water;
  s.fluid = {v};
  s.output.particles = false;
  s.solver.particle_spacing = spacing;
  s.solver.kernel_radius = 2 * spacing;
  if (c.substeps > 0) s.solver.substeps = c.substeps;
  if (c.iterations > 0) s.solver.iterations = c.iterations;
  if (c.max_density_error > 0) s.solver.max_density_error = c.max_density_error;
  if (c.cfl > 0) s.solver.cfl = c.cfl;
  if (c.fps > 0) s.output.fps = c.fps;
  if (c.chebyshev >= 0) s.solver.chebyshev = c.chebyshev;
  return resolve_solver_defaults(s);
}

double iterations_per_step(const Solver& solver) {
  const SolverTotals t = solver.totals();
  return t.steps ? double(t.iterations) / t.steps : 0.0;
}

}  // namespace

const double kMartinMoyce[14][2] = {{0.84, 1.22}, {1.19, 1.44}, {1.43, 1.67}, {1.63, 1.89}, {1.83, 2.11},
                                    {1.98, 2.33}, {2.20, 2.56}, {2.32, 2.78}, {2.51, 3.00}, {2.65, 3.22},
                                    {2.83, 3.44}, {2.98, 3.67}, {3.11, 3.89}, {3.33, 4.11}};

namespace {

// The pool: c.layers of water in a tank half as high again (and 4 spacings), with solver choice `solver`.
Scene pool_scene(const PoolCase& c, const SolverChoice& solver) {
  const double s = c.spacing, depth = c.layers * s, width = c.width * s;
  return block_scene("pool", Box{{0, 0, 0}, {width, 1.5 * depth + 4 * s, width}}, Box{{0, 0, 0}, {width, depth, width}},
                     s, solver);
}

}  // namespace

PoolResult run_pool(const PoolCase& c) {
  const double s = c.spacing, depth = c.layers * s;
  const Scene scene = pool_scene(c, c.solver);
  ClContext cl("", false);
  Solver solver(scene, cl);
  const double rho0 = scene.solver.rest_density, mass = solver.constants().particle_mass;
  const int frames = static_cast<int>(std::lround(c.seconds * scene.output.fps));
  ParticleFrame f = solver.read_frame(0);
  PoolResult r;
  r.particles = f.size();
  r.potential_energy = potential(f, mass);
  const double start = seconds_now();
  for (int k = 1; k <= frames; ++k) {
    solver.advance_frame();
    f = solver.read_frame(k);
    r.peak_kinetic_energy = std::max(r.peak_kinetic_energy, kinetic(f, mass));
  }
  r.wall_seconds = seconds_now() - start;
  double error = 0;
  std::size_t lower = 0;
  std::vector<float> heights;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const float y = f.positions[3 * i + 1];
    heights.push_back(y);
    if (y < 0.6 * depth) error += std::abs(f.densities[i] / rho0 - 1), ++lower;
  }
  std::sort(heights.begin(), heights.end());
  const std::size_t per_layer = f.size() / c.layers;
  double top = 0;
  for (std::size_t i = heights.size() - per_layer; i < heights.size(); ++i) top += heights[i];
  top /= per_layer;
  const double initial_top = depth - 0.5 * s;
  r.lower_density_error = lower ? error / lower : 0;
  r.max_speed = max_speed(f);
  r.surface_offset = (top - initial_top) / s;
  r.highest_offset = (heights.back() - initial_top) / s;
  r.steps = solver.totals().steps;
  r.iterations_per_step = iterations_per_step(solver);
  return r;
}

std::vector<double> first_step_peak_compression(const PoolCase& c, int corrections) {
  std::vector<double> peaks;
  for (int k = 0; k <= corrections; ++k) {
    SolverChoice fixed = c.solver;
    fixed.iterations = k + 1;
    fixed.substeps = 1;
    fixed.fps = 60;
    const Scene scene = pool_scene(c, fixed);
    ClContext cl("", false);
    Solver solver(scene, cl);
    solver.advance_frame();
    const ParticleFrame f = solver.read_frame(1);
    double peak = 0;
    for (float d : f.densities) peak = std::max(peak, d / scene.solver.rest_density - 1.0);
    peaks.push_back(peak);
  }
  return peaks;
}

DamResult run_dam(const DamCase& c) {
  const double a = c.width, s = c.spacing;
  const Scene scene = block_scene("dam", Box{{0, 0, 0}, {5.5 * a, 2.2 * a, c.depth}}, Box{{0, 0, 0}, {a, 2 * a, c.depth}},
                                  s, c.solver);
  ClContext cl("", false);
  Solver solver(scene, cl);
  const double rho0 = scene.solver.rest_density, mass = solver.constants().particle_mass;
  const double end = c.seconds > 0 ? c.seconds : 3.4 / std::sqrt(2 * kG / a);
  const int frames = static_cast<int>(std::ceil(end * scene.output.fps));
  ParticleFrame f = solver.read_frame(0);
  DamResult r;
  r.particles = f.size();
  const double e0 = kinetic(f, mass) + potential(f, mass), pe0 = potential(f, mass);
  r.worst_energy_gain = -1e30;
  const double start = seconds_now();
  for (int k = 1; k <= frames; ++k) {
    solver.advance_frame();
    f = solver.read_frame(k);
    const double pe = potential(f, mass), released = std::max(pe0 - pe, 1e-9 * pe0);
    r.worst_energy_gain = std::max(r.worst_energy_gain, (kinetic(f, mass) + pe - e0) / released);
    r.peak_speed = std::max(r.peak_speed, max_speed(f));
    r.peak_compression = std::max(r.peak_compression, mean_compression(f, rho0));
    if (k % 5 == 0 || k == frames) r.peak_coincident = std::max(r.peak_coincident, coincident(f, 0.05 * s));
    std::vector<float> xs;
    for (std::size_t i = 0; i < f.size(); ++i)
      if (f.positions[3 * i + 1] < 0.25 * a) xs.push_back(f.positions[3 * i]);
    std::sort(xs.begin(), xs.end());
    const double x = xs.empty() ? 0 : xs[static_cast<std::size_t>(c.front_quantile * (xs.size() - 1))] + 0.5 * s;
    r.front.emplace_back(f.time * std::sqrt(2 * kG / a), x / a);
  }
  r.wall_seconds = seconds_now() - start;
  r.lists_grown = solver.neighbor_lists_grown();
  r.steps = solver.totals().steps;
  r.iterations_per_step = iterations_per_step(solver);
  return r;
}

double front_at(const std::vector<std::pair<double, double>>& front, double T) {
  for (std::size_t k = 1; k < front.size(); ++k)
    if (front[k].first >= T) {
      const double u = (T - front[k - 1].first) / (front[k].first - front[k - 1].first);
      return front[k - 1].second + u * (front[k].second - front[k - 1].second);
    }
  return front.empty() ? 0 : front.back().second;
}

double worst_front_deviation(const std::vector<std::pair<double, double>>& front) {
  double worst = 0;
  for (const auto& m : kMartinMoyce) worst = std::max(worst, std::abs(front_at(front, m[0]) / m[1] - 1));
  return worst;
}

}  // namespace pbf::validation
