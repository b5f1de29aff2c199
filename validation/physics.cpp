// pbf-physics: the solver's physics checks at the resolutions users run, printed as figures.
// Resting pools (density error in the lower 60%, speed, surface height), dam breaks (energy
// budget, top speed, coincident particles, truncated neighbor lists) and the Martin & Moyce
// (1952) surge front. Everything runs in-process on the default OpenCL device, without output.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <array>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "pbf/cl.hpp"
#include "pbf/solver.hpp"

using namespace pbf;

namespace {

struct Options {
  std::map<std::string, std::string> values;
  double num(const std::string& k, double d) const {
    auto it = values.find(k);
    return it == values.end() ? d : std::atof(it->second.c_str());
  }
  std::string str(const std::string& k, const std::string& d) const {
    auto it = values.find(k);
    return it == values.end() ? d : it->second;
  }
};

// Applies the solver overrides every case accepts: iterations=, substeps=, error=, cfl=, ...
void apply_solver_options(Scene& s, const Options& o) {
  s.solver.particle_spacing = o.num("spacing", s.solver.particle_spacing);
  s.solver.kernel_radius = 2 * s.solver.particle_spacing;
  if (o.values.count("substeps")) s.solver.substeps = static_cast<int>(o.num("substeps", 4));
  if (o.values.count("iterations")) s.solver.iterations = static_cast<int>(o.num("iterations", 4));
  s.solver.viscosity = o.num("viscosity", s.solver.viscosity);
  s.solver.artificial_pressure.k = o.num("scorr", s.solver.artificial_pressure.k);
  s.output.fps = o.num("fps", s.output.fps);
  s.solver.gravity[1] = -o.num("g", 9.81);
  s.solver.max_density_error = o.num("error", s.solver.max_density_error);
  s.solver.cfl = o.num("cfl", s.solver.cfl);
  s.solver.min_iterations = static_cast<int>(o.num("min_iterations", s.solver.min_iterations));
}

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Energy {
  double kinetic = 0, potential = 0;
  double total() const { return kinetic + potential; }
};

Energy energy_of(const ParticleFrame& f, double mass, double g) {
  Energy e;
  for (std::size_t i = 0; i < f.size(); ++i) {
    double v2 = 0;
    for (int a = 0; a < 3; ++a) v2 += double(f.velocities[3 * i + a]) * f.velocities[3 * i + a];
    e.kinetic += 0.5 * mass * v2;
    e.potential += mass * g * f.positions[3 * i + 1];
  }
  return e;
}

double max_speed(const ParticleFrame& f) {
  double m = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    double v2 = 0;
    for (int a = 0; a < 3; ++a) v2 += double(f.velocities[3 * i + a]) * f.velocities[3 * i + a];
    m = std::max(m, v2);
  }
  return std::sqrt(m);
}

// Where the fastest particle is, and its density.
std::string fastest(const ParticleFrame& f, double rho0) {
  double m = -1;
  std::size_t at = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    double v2 = 0;
    for (int a = 0; a < 3; ++a) v2 += double(f.velocities[3 * i + a]) * f.velocities[3 * i + a];
    if (v2 > m) m = v2, at = i;
  }
  char text[200];
  std::snprintf(text, sizeof text, "fastest at (%.3f %.3f %.3f) v (%.2f %.2f %.2f) rho/rho0 %.3f", f.positions[3 * at],
                f.positions[3 * at + 1], f.positions[3 * at + 2], f.velocities[3 * at], f.velocities[3 * at + 1],
                f.velocities[3 * at + 2], f.densities[at] / rho0);
  return text;
}

double mean_compression(const ParticleFrame& f, double rho0) {
  double c = 0;
  for (float d : f.densities) c += std::max(0.0, d / rho0 - 1.0);
  return f.size() ? c / f.size() : 0;
}

// Particles with another particle closer than `radius` (hash grid of that cell size).
std::size_t coincident(const ParticleFrame& f, double radius) {
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells;
  auto key = [&](std::int64_t x, std::int64_t y, std::int64_t z) { return (x * 73856093) ^ (y * 19349663) ^ (z * 83492791); };
  auto cell = [&](std::size_t i, int a) { return static_cast<std::int64_t>(std::floor(f.positions[3 * i + a] / radius)); };
  for (std::size_t i = 0; i < f.size(); ++i) cells[key(cell(i, 0), cell(i, 1), cell(i, 2))].push_back(i);
  std::size_t count = 0;
  const double r2 = radius * radius;
  for (std::size_t i = 0; i < f.size(); ++i) {
    bool hit = false;
    for (int dz = -1; dz <= 1 && !hit; ++dz)
      for (int dy = -1; dy <= 1 && !hit; ++dy)
        for (int dx = -1; dx <= 1 && !hit; ++dx) {
          auto it = cells.find(key(cell(i, 0) + dx, cell(i, 1) + dy, cell(i, 2) + dz));
          if (it == cells.end()) continue;
          for (std::uint32_t j : it->second) {
            if (j == i) continue;
            double d2 = 0;
            for (int a = 0; a < 3; ++a) d2 += std::pow(f.positions[3 * i + a] - f.positions[3 * j + a], 2);
            if (d2 < r2) { hit = true; break; }
          }
        }
    count += hit;
  }
  return count;
}

Scene base_scene(const std::string& name, Box domain, std::vector<Box> blocks) {
  Scene s;
  s.name = name;
  s.source = name;
  s.domain.box = domain;
  for (const Box& b : blocks) {
    FluidVolume v;
    v.box = b;
    s.fluid.push_back(v);
  }
  s.output.particles = false;
  return s;
}

// A pool `layers` deep at rest: after `seconds`, the density error in its lower 60%, top speed,
// surface height against the initial one (in spacings), and whether anything rose above it.
int pool(const Options& o) {
  const double s = o.num("spacing", 0.015);
  const int layers = static_cast<int>(o.num("layers", 20));
  const double seconds = o.num("seconds", 3);
  const double width = o.num("width", 10) * s;
  const double depth = layers * s;
  const double headroom = o.num("closed", 0) > 0 ? depth : depth * 1.5 + 4 * s;
  Scene scene = base_scene("pool", Box{{0, 0, 0}, {width, headroom, width}}, {Box{{0, 0, 0}, {width, depth, width}}});
  apply_solver_options(scene, o);
  scene = resolve_solver_defaults(scene);
  ClContext cl("", false);
  Solver solver(scene, cl);
  const double rho0 = scene.solver.rest_density, mass = solver.constants().mass;
  const int frames = static_cast<int>(std::lround(seconds * scene.output.fps));
  if (o.num("noise", 0) > 0) {  // random initial velocities of this rms per axis (fixed seed)
    SolverState st = solver.save_state();
    std::uint64_t seed = 12345;
    auto uniform = [&] { seed = seed * 6364136223846793005ull + 1442695040888963407ull; return ((seed >> 11) * 0x1.0p-53) * 2 - 1; };
    for (std::size_t i = 0; i < st.ids.size(); ++i)
      for (int a = 0; a < 3; ++a) st.velocities[4 * i + a] = static_cast<float>(o.num("noise", 0) * std::sqrt(3.0) * uniform());
    solver.load_state(st, 0);
  }
  ParticleFrame f = solver.read_frame(0);
  const Energy e0 = energy_of(f, mass, 9.81);
  double peak_ke = 0;
  const double t0 = now();
  for (int k = 1; k <= frames; ++k) {
    solver.advance_frame();
    f = solver.read_frame(k);
    peak_ke = std::max(peak_ke, energy_of(f, mass, 9.81).kinetic);
    if (o.num("trace", 0) > 0 && k % static_cast<int>(o.num("trace", 1)) == 0)
      std::printf("  t=%.3f KE %.4g J max speed %.3f compression %.2f%% iterations %.1f/%d substeps %d\n", f.time,
                  energy_of(f, mass, 9.81).kinetic, max_speed(f), 100 * mean_compression(f, rho0),
                  solver.last_frame_stats().mean_iterations(), solver.last_frame_stats().max_iterations,
                  solver.last_frame_stats().substeps);
    if (o.num("where", 0) > 0) std::printf("    %s\n", fastest(f, rho0).c_str());
  }
  const double wall = now() - t0;
  if (o.num("profile", 0) > 0) {  // height bins of one spacing x 2: count, rms speed, mean rho/rho0
    std::map<int, std::array<double, 3>> bins;
    for (std::size_t i = 0; i < f.size(); ++i) {
      auto& b = bins[static_cast<int>(f.positions[3 * i + 1] / (2 * s))];
      double v2 = 0;
      for (int a = 0; a < 3; ++a) v2 += double(f.velocities[3 * i + a]) * f.velocities[3 * i + a];
      b[0] += 1, b[1] += v2, b[2] += f.densities[i] / rho0;
    }
    for (auto& [k, b] : bins)
      std::printf("  y %.3f..%.3f: %5.0f particles, rms speed %.3f, rho/rho0 %.3f\n", k * 2 * s, (k + 1) * 2 * s, b[0],
                  std::sqrt(b[1] / b[0]), b[2] / b[0]);
  }
  // Lower 60% of the initial depth; surface = mean height of the top layer's worth of particles.
  double err = 0, top = 0;
  int lower = 0;
  std::vector<float> ys;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const float y = f.positions[3 * i + 1];
    ys.push_back(y);
    if (y < 0.6 * depth) { err += std::abs(f.densities[i] / rho0 - 1); ++lower; }
  }
  std::sort(ys.begin(), ys.end());
  const std::size_t per_layer = f.size() / layers;
  for (std::size_t i = ys.size() - per_layer; i < ys.size(); ++i) top += ys[i];
  top /= per_layer;
  const double initial_top = depth - 0.5 * s;
  const SolverTotals totals = solver.totals();
  std::printf("pool layers=%d n=%zu spacing=%g t=%.2fs: lower60 |rho/rho0-1| %.2f%%, max speed %.4f m/s, "
              "surface %+.2f spacings, highest %+.2f spacings above initial surface, peak KE %.3g J (PE above floor %.3g J), "
              "steps %llu, iterations/step %.2f, wall %.1f s\n",
              layers, f.size(), s, f.time, 100 * err / std::max(lower, 1), max_speed(f), (top - initial_top) / s,
              (ys.back() - initial_top) / s, peak_ke, e0.potential, static_cast<unsigned long long>(solver.steps_taken()),
              totals.steps ? double(totals.iterations) / totals.steps : 0.0, wall);
  return 0;
}

// Dam break (column `a` wide, 2a high in a long tank): energy budget, speed, coincidence,
// truncated lists, and the surge front Z = x/a against T = t sqrt(2g/a) (Martin & Moyce 1952).
int dam(const Options& o) {
  const double a = o.num("a", 0.2);
  const double s = o.num("spacing", 0.01);
  const double width_z = o.num("depth", 0.1);
  const double seconds = o.num("seconds", 0.0);
  const double length = o.num("length", 5.5) * a;
  Scene scene = base_scene("dam", Box{{0, 0, 0}, {length, 2.2 * a, width_z}}, {Box{{0, 0, 0}, {a, 2 * a, width_z}}});
  if (o.values.count("block")) {  // the 0.4 x 0.6 x 0.4 column, or any W,H,D
    const double w = o.num("block", 0.4), h = o.num("height", 0.6), d = o.num("bdepth", 0.4);
    scene = base_scene("dam", Box{{0, 0, 0}, {o.num("tank", 1.6), o.num("tank_h", 0.8), d}}, {Box{{0, 0, 0}, {w, h, d}}});
  }
  apply_solver_options(scene, o);
  scene = resolve_solver_defaults(scene);
  ClContext cl("", false);
  Solver solver(scene, cl);
  const double rho0 = scene.solver.rest_density, mass = solver.constants().mass, g = 9.81;
  const double T_end = seconds > 0 ? seconds : 3.4 / std::sqrt(2 * g / a);
  const int frames = static_cast<int>(std::ceil(T_end * scene.output.fps));
  ParticleFrame f = solver.read_frame(0);
  const Energy e0 = energy_of(f, mass, g);
  double worst_gain = -1e30, peak_speed = 0, peak_comp = 0;
  std::size_t peak_coincident = 0;
  std::uint32_t overflow = 0;
  std::vector<std::pair<double, double>> front;  // (T, Z)
  const double t0 = now();
  for (int k = 1; k <= frames; ++k) {
    solver.advance_frame();
    f = solver.read_frame(k);
    overflow = std::max(overflow, solver.neighbor_lists_grown());
    const Energy e = energy_of(f, mass, g);
    const double released = e0.potential - e.potential;
    worst_gain = std::max(worst_gain, (e.total() - e0.total()) / std::max(released, 1e-9 * e0.potential));
    peak_speed = std::max(peak_speed, max_speed(f));
    peak_comp = std::max(peak_comp, mean_compression(f, rho0));
    if (k % 5 == 0 || k == frames) peak_coincident = std::max(peak_coincident, coincident(f, 0.05 * s));
    // Front: the 99.9th percentile of x among particles near the floor.
    std::vector<float> xs;
    for (std::size_t i = 0; i < f.size(); ++i)
      if (f.positions[3 * i + 1] < 0.25 * a) xs.push_back(f.positions[3 * i]);
    std::sort(xs.begin(), xs.end());
    const double x_front = xs.empty() ? 0 : xs[static_cast<std::size_t>(0.999 * (xs.size() - 1))] + 0.5 * s;
    front.emplace_back(f.time * std::sqrt(2 * g / a), x_front / a);
  }
  const double wall = now() - t0;
  const SolverTotals totals = solver.totals();
  std::printf("dam n=%zu spacing=%g a=%g t=%.2fs: energy gain max %.3f of released, top speed %.2f m/s (fall %.2f), "
              "peak compression %.2f%%, coincident<0.05s %zu, truncated lists %u, steps %llu, iterations/step %.2f (max %u), wall %.1f s\n",
              f.size(), s, a, f.time, worst_gain, peak_speed, std::sqrt(2 * g * 2 * a), 100 * peak_comp, peak_coincident,
              overflow, static_cast<unsigned long long>(solver.steps_taken()),
              totals.steps ? double(totals.iterations) / totals.steps : 0.0, totals.max_iterations, wall);
  if (!o.values.count("block")) {
    const double measured[][2] = {{0.84, 1.22}, {1.19, 1.44}, {1.43, 1.67}, {1.63, 1.89}, {1.83, 2.11},
                                  {1.98, 2.33}, {2.20, 2.56}, {2.32, 2.78}, {2.51, 3.00}, {2.65, 3.22},
                                  {2.83, 3.44}, {2.98, 3.67}, {3.11, 3.89}, {3.33, 4.11}};
    double worst = 0;
    std::printf("  Martin & Moyce: T Z_measured Z_pbf\n");
    for (const auto& m : measured) {
      // Linear interpolation of pbf's front at T.
      double z = front.back().second;
      for (std::size_t k = 1; k < front.size(); ++k)
        if (front[k].first >= m[0]) {
          const double u = (m[0] - front[k - 1].first) / (front[k].first - front[k - 1].first);
          z = front[k - 1].second + u * (front[k].second - front[k - 1].second);
          break;
        }
      worst = std::max(worst, std::abs(z / m[1] - 1));
      std::printf("  %.2f %.2f %.2f\n", m[0], m[1], z);
    }
    std::printf("  worst front deviation %.1f%%\n", 100 * worst);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: pbf-physics pool|dam [key=value ...]\n"
                         "  pool: layers= spacing= seconds= width= (in spacings)\n"
                         "  dam:  a= spacing= depth= seconds= | block=W height=H bdepth=D tank= tank_h=\n"
                         "  any:  substeps= iterations= fps= viscosity= scorr=\n");
    return 2;
  }
  Options o;
  for (int i = 2; i < argc; ++i) {
    std::string arg = argv[i];
    const auto eq = arg.find('=');
    if (eq != std::string::npos) o.values[arg.substr(0, eq)] = arg.substr(eq + 1);
  }
  const std::string what = argv[1];
  if (what == "pool") return pool(o);
  if (what == "dam") return dam(o);
  std::fprintf(stderr, "unknown case %s\n", what.c_str());
  return 2;
}
