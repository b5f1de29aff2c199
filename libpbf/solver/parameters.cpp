// Solver constants derived from a scene: particle mass, kernel coefficients, the constraint's
// natural scale (for scale-free defaults), grid size and the device-memory estimate.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "pbf/geometry.hpp"
#include "pbf/memory.hpp"
#include "pbf/solver.hpp"

namespace pbf {

namespace {

constexpr double kPi = 3.14159265358979323846;

double poly6(double r, double h) {
  if (r >= h) return 0;
  const double d = h * h - r * r;
  return 315.0 / (64.0 * kPi * std::pow(h, 9)) * d * d * d;
}

// The solver's density kernel (Mueller et al. 2003's spiky): its gradient is the one the
// constraint uses, so a converged solve is a true projection onto the density constraint.
double spiky(double r, double h) {
  if (r >= h) return 0;
  return 15.0 / (kPi * std::pow(h, 6)) * (h - r) * (h - r) * (h - r);
}

double spiky_gradient_length(double r, double h) {
  if (r >= h || r <= 0) return 0;
  return 45.0 / (kPi * std::pow(h, 6)) * (h - r) * (h - r);
}

// Calls f(r, offset) for every lattice point (spacing s) within h of a lattice point, self excluded.
template <class F>
void for_lattice_neighbors(double s, double h, F&& f) {
  const int reach = static_cast<int>(std::ceil(h / s));
  for (int k = -reach; k <= reach; ++k)
    for (int j = -reach; j <= reach; ++j)
      for (int i = -reach; i <= reach; ++i) {
        if (i == 0 && j == 0 && k == 0) continue;
        const double r = s * std::sqrt(double(i * i + j * j + k * k));
        if (r < h) f(r, std::array<double, 3>{i * s, j * s, k * s});
      }
}

}  // namespace

WallSample wall_lattice_sum(double s, double h, double mass, double d) {
  // Wall particles at heights -(k + 1/2) s below the surface, laterally on the particle's own
  // lattice: at d = s/2 they are exactly the rest lattice's missing neighbors.
  WallSample w;
  const int reach = static_cast<int>(std::ceil(h / s));
  for (int k = 0; (k + 0.5) * s + d < h; ++k) {
    const double dy = d + (k + 0.5) * s;
    for (int j = -reach; j <= reach; ++j)
      for (int i = -reach; i <= reach; ++i) {
        const double r = std::sqrt(s * s * (i * i + j * j) + dy * dy);
        if (r >= h) continue;
        w.density += mass * spiky(r, h);
        w.gradient += mass * spiky_gradient_length(r, h) * dy / r;  // its component along the normal
      }
  }
  return w;
}

WallSample wall_pair_lattice_sum(double s, double h, double mass, double d1, double d2) {
  WallSample w;
  const int reach = static_cast<int>(std::ceil(h / s));
  for (int i = 0; (i + 0.5) * s + d1 < h; ++i)
    for (int j = 0; (j + 0.5) * s + d2 < h; ++j) {
      const double a = d1 + (i + 0.5) * s, b = d2 + (j + 0.5) * s;
      for (int k = -reach; k <= reach; ++k) {
        const double r = std::sqrt(a * a + b * b + s * s * k * k);
        if (r >= h) continue;
        w.density += mass * spiky(r, h);
        w.gradient += mass * spiky_gradient_length(r, h) * a / r;
      }
    }
  return w;
}

namespace {

// Jacobi weight x the fastest mode: that mode's error then changes by 1 - 1.95 = -0.95 per
// iteration, inside the interval [-0.95, 0.95] the default Chebyshev acceleration is tuned for.
constexpr double kFastestModeFactor = 1.95;

// The largest eigenvalue of the undamped Jacobi step's operator D^-1 J J^T on the rest lattice,
// over every wave vector k: for a constraint-multiplier wave lambda_j = exp(i k.x_j) the step gives
// J J^T lambda = |V(k)|^2 lambda, V(k) = sum_j sin(k.r_j) grad_j, with D = sum_j |grad_j|^2 + relaxation.
// At h = 2 s it is about 2.8 (2.45 for a wave of 4 spacings along an axis): above 2, so undamped
// Jacobi makes those waves' error grow instead of shrink.
double fastest_jacobi_mode(double s, double h, double grad_scale, double relaxation) {
  struct Neighbor {
    double offset[3], gradient[3];
  };
  std::vector<Neighbor> lattice;
  double diagonal = relaxation;
  for_lattice_neighbors(s, h, [&](double r, const std::array<double, 3>& d) {
    const double g = grad_scale * spiky_gradient_length(r, h) / r;
    lattice.push_back({{d[0], d[1], d[2]}, {g * d[0], g * d[1], g * d[2]}});
    diagonal += g * g * r * r;
  });
  // Wave vectors over the Brillouin zone: |V|^2 is even in each component of k and symmetric under
  // their permutation (the lattice is cubic), so pi / s >= k_x >= k_y >= k_z >= 0 covers it.
  constexpr int samples = 24;
  double largest = 0;
  for (int a = 0; a <= samples; ++a)
    for (int b = 0; b <= a; ++b)
      for (int c = 0; c <= b; ++c) {
        const double wave[3] = {kPi * a / (samples * s), kPi * b / (samples * s), kPi * c / (samples * s)};
        double v[3] = {0, 0, 0};
        for (const Neighbor& n : lattice) {
          const double phase = std::sin(wave[0] * n.offset[0] + wave[1] * n.offset[1] + wave[2] * n.offset[2]);
          for (int q = 0; q < 3; ++q) v[q] += phase * n.gradient[q];
        }
        largest = std::max(largest, (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / diagonal);
      }
  return largest;
}

// Saturates instead of overflowing int: check_fits_device refuses grids past 2^31 cells anyway.
int cells_along(double extent, double h) {
  const double cells = std::ceil(extent / h);
  return cells >= 1 ? static_cast<int>(std::min(cells, 2147483647.0)) : 1;
}

double cell_count(const SolverConstants& c) {
  return static_cast<double>(c.grid_dims[0]) * c.grid_dims[1] * c.grid_dims[2];
}

std::uint64_t saturate(double v) { return v < 1.8e19 ? static_cast<std::uint64_t>(v) : UINT64_MAX; }

// The float32 constants the kernels get must be finite, and normal or zero (the program is
// built with -cl-denorms-are-zero): the loader's ranges keep them so; this names the key when a
// scene built in code does not.
void check_float_constants(const Scene& scene, const PbfParams& p) {
  struct Constant {
    float value;
    const char* key;
    const char* what;
  };
  const Constant constants[] = {
      {p.h2, "solver.kernel_radius", "the squared kernel radius"},
      {p.poly6, "solver.kernel_radius", "the poly6 coefficient"},
      {p.spiky, "solver.kernel_radius", "the spiky coefficient"},
      {p.spiky_grad, "solver.kernel_radius", "the spiky gradient coefficient"},
      {p.mass, "solver.rest_density", "the particle mass"},
      {p.inv_rest_density, "solver.rest_density", "the inverse rest density"},
      {p.relaxation, "solver.relaxation", "the relaxation"},
      {p.scorr_k, "solver.artificial_pressure.k", "the artificial pressure's k"},
      {p.scorr_inv_w_dq, "solver.artificial_pressure.dq", "the artificial pressure's 1 / W(dq h)"},
      {p.vorticity, "solver.vorticity", "the vorticity epsilon"},
      {p.cohesion, "solver.surface_tension", "the cohesion coefficient"},
      {p.curvature, "solver.surface_tension", "the curvature coefficient"},
      {p.gravity[0], "solver.gravity", "gravity"},
      {p.gravity[1], "solver.gravity", "gravity"},
      {p.gravity[2], "solver.gravity", "gravity"},
  };
  for (const Constant& c : constants) {
    const bool usable = std::isfinite(c.value) && (c.value == 0 || std::fpclassify(c.value) == FP_NORMAL);
    if (usable) continue;
    char value[32];
    std::snprintf(value, sizeof value, "%g", static_cast<double>(c.value));
    throw SceneError(scene.where(c.key), c.key,
                     std::string("expected a value that keeps ") + c.what +
                         " a finite, normal float32 for the device, got one that makes it " + value);
  }
}

}  // namespace

SolverConstants derive_constants(const Scene& scene) {
  const double s = scene.solver.particle_spacing;
  const double h = scene.solver.kernel_radius;
  const double rho0 = scene.solver.rest_density;
  SolverConstants c;
  int lattice_neighbors = 0;
  c.lattice_kernel_sum = spiky(0, h);
  for_lattice_neighbors(s, h, [&](double r, const auto&) {
    c.lattice_kernel_sum += spiky(r, h);
    ++lattice_neighbors;
  });
  c.mass = rho0 / c.lattice_kernel_sum;
  // The kernel's lattice sum at h = 2 s is 1.23 / s^3, not 1 / s^3 (spiky peaks at r = 0): the
  // kernels' mass is then 0.81 of what the water a particle stands for weighs.
  c.particle_mass = rho0 * s * s * s;
  const double grad_scale = c.mass / rho0;
  for_lattice_neighbors(s, h, [&](double r, const auto&) {
    const double g = grad_scale * spiky_gradient_length(r, h);
    c.constraint_scale += g * g;
  });
  c.relaxation = scene.solver.relaxation > 0 ? scene.solver.relaxation : 0.01 * c.constraint_scale;
  c.jacobi_weight = kFastestModeFactor / fastest_jacobi_mode(s, h, grad_scale, c.relaxation);
  // Room for twice the resting neighborhood (splashes compress locally); overflow is reported.
  c.max_neighbors = static_cast<std::uint32_t>(std::clamp((2 * lattice_neighbors + 7) / 8 * 8, 32, 512));
  for (int a = 0; a < 3; ++a)
    c.grid_dims[a] = cells_along(scene.domain.box.max[a] - scene.domain.box.min[a], h);
  return c;
}

PbfParams make_params(const Scene& scene, const SolverConstants& c, std::uint32_t num_particles) {
  const double h = scene.solver.kernel_radius;
  const double s = scene.solver.particle_spacing;
  const double rho0 = scene.solver.rest_density;
  PbfParams p{};
  p.num_particles = num_particles;
  p.max_neighbors = c.max_neighbors;
  p.neighbor_stride_i = c.max_neighbors;  // particle-major; Solver switches GPUs to neighbor-major
  p.neighbor_stride_k = 1;
  p.num_cells = static_cast<std::uint32_t>(c.grid_dims[0]) * c.grid_dims[1] * c.grid_dims[2];
  p.num_colliders = static_cast<std::uint32_t>(scene.colliders.size());
  for (int a = 0; a < 3; ++a) {
    p.grid_dims[a] = c.grid_dims[a];
    p.grid_origin[a] = static_cast<float>(scene.domain.box.min[a]);
    p.gravity[a] = static_cast<float>(scene.solver.gravity[a]);
  }
  const std::array<double, 3> up = up_direction(scene);
  for (int a = 0; a < 3; ++a) p.up[a] = static_cast<float>(up[a]);
  p.cell_size = static_cast<float>(h);
  p.h = static_cast<float>(h);
  p.h2 = static_cast<float>(h * h);
  p.mass = static_cast<float>(c.mass);
  p.rest_density = static_cast<float>(rho0);
  p.inv_rest_density = static_cast<float>(1.0 / rho0);
  p.poly6 = static_cast<float>(315.0 / (64.0 * kPi * std::pow(h, 9)));
  p.spiky = static_cast<float>(15.0 / (kPi * std::pow(h, 6)));
  p.spiky_grad = static_cast<float>(-45.0 / (kPi * std::pow(h, 6)));
  // A half-space of fluid at rest holds mass / s^3 per unit volume (one particle per lattice cell).
  for (int k = 0; k <= PBF_WALL_SAMPLES; ++k) {
    const WallSample w = wall_lattice_sum(s, h, c.mass, k * h / PBF_WALL_SAMPLES);
    p.wall_density_table[k] = static_cast<float>(w.density);
    p.wall_gradient_table[k] = static_cast<float>(w.gradient);
  }
  constexpr int row = PBF_WALL_PAIR_SAMPLES + 1;
  for (int i = 0; i < row; ++i)
    for (int j = 0; j < row; ++j) {
      const WallSample w = wall_pair_lattice_sum(s, h, c.mass, i * h / PBF_WALL_PAIR_SAMPLES, j * h / PBF_WALL_PAIR_SAMPLES);
      p.wall_pair_density_table[i * row + j] = static_cast<float>(w.density);
      p.wall_pair_gradient_table[i * row + j] = static_cast<float>(w.gradient);
    }
  p.contact_margin = static_cast<float>(0.5 * s);
  p.relaxation = static_cast<float>(c.relaxation);
  p.jacobi_weight = static_cast<float>(c.jacobi_weight);
  p.compression_damping = scene.solver.iterations > 0 ? 1.0f : 0.0f;
  // s_corr is added to lambdas, which scale as 1 / constraint_scale: scaling k the same way makes
  // the scene's k mean the same at every particle spacing.
  const ArtificialPressure& ap = scene.solver.artificial_pressure;
  p.scorr_k = static_cast<float>(ap.k / c.constraint_scale);
  p.scorr_n = static_cast<std::int32_t>(std::lround(ap.n));
  // Shifted by W(s) so the rest lattice feels none; unshifted where dq h is not closer than s.
  const double w_dq = poly6(ap.dq * h, h), w_rest = poly6(s, h) < w_dq ? poly6(s, h) : 0.0;
  p.scorr_w_rest = static_cast<float>(w_rest);
  p.scorr_inv_w_dq = static_cast<float>(1.0 / (w_dq - w_rest));
  p.vorticity = static_cast<float>(scene.solver.vorticity);
  p.viscosity = static_cast<float>(scene.solver.viscosity);
  const SurfaceTensionCoefficients tension = surface_tension_coefficients(scene, c);
  p.cohesion = static_cast<float>(tension.cohesion);
  p.curvature = static_cast<float>(tension.curvature);
  p.wall_adhesion = static_cast<float>(tension.adhesion_per_unit * scene.domain.adhesion);
  if (tension.adhesion_per_unit > 0)
    for (int k = 0; k <= PBF_WALL_SAMPLES; ++k)
      p.adhesion_table[k] = static_cast<float>(adhesion_half_space(k * h / PBF_WALL_SAMPLES, h));
  p.coincident_r2 = static_cast<float>(1e-8 * h * h);
  p.dt = 0;  // set per step by the solver (the substeps of a frame may change)
  p.inv_dt = 0;
  p.mass_scaling_rate = 0;  // with dt: mass_scaling_rate
  std::int64_t sdf_offset = 0;
  for (std::size_t i = 0; i < scene.colliders.size() && i < PBF_MAX_COLLIDERS; ++i) {
    const Collider& col = scene.colliders[i];
    PbfCollider& out = p.colliders[i];
    out.friction = static_cast<float>(col.friction);
    out.no_slip = col.no_slip ? 1 : 0;
    out.adhesion = static_cast<float>(tension.adhesion_per_unit * col.adhesion);
    switch (col.shape) {
      case Collider::Shape::Sphere:
        out.type = PBF_COLLIDER_SPHERE;
        for (int a = 0; a < 3; ++a) out.a[a] = static_cast<float>(col.sphere.center[a]);
        out.b[0] = static_cast<float>(col.sphere.radius);
        break;
      case Collider::Shape::Box:
        out.type = PBF_COLLIDER_BOX;
        for (int a = 0; a < 3; ++a) {
          out.a[a] = static_cast<float>((col.box.min[a] + col.box.max[a]) / 2);
          out.b[a] = static_cast<float>((col.box.max[a] - col.box.min[a]) / 2);
        }
        break;
      case Collider::Shape::Mesh:
      case Collider::Shape::Vdb: {
        out.type = PBF_COLLIDER_SDF;
        const SolidShape& g = *col.file.shape;
        for (int a = 0; a < 3; ++a) {
          out.a[a] = static_cast<float>(g.origin[a]);
          out.dims[a] = g.dims[a];
        }
        out.a[3] = static_cast<float>(g.voxel);
        out.dims[3] = static_cast<std::int32_t>(sdf_offset);
        sdf_offset += static_cast<std::int64_t>(g.distance.size());
        break;
      }
    }
  }
  return p;
}

std::array<double, 3> up_direction(const Scene& scene) {
  const auto& g = scene.solver.gravity;
  const double length = std::hypot(g[0], g[1], g[2]);
  if (length == 0) return {0, 0, 0};
  return {-g[0] / length, -g[1] / length, -g[2] / length};
}

double mass_scaling_load(const Scene& scene, double dt) {
  const SolverSettings& settings = scene.solver;
  if (settings.iterations <= 0) return 0;
  const auto& g = settings.gravity;
  const std::array<double, 3> up = up_direction(scene);
  double height = 0;  // the domain's extent along gravity
  for (int a = 0; a < 3; ++a) height += std::abs(up[a]) * (scene.domain.box.max[a] - scene.domain.box.min[a]);
  const double s = settings.particle_spacing;
  return std::hypot(g[0], g[1], g[2]) * dt * dt * height / (settings.iterations * s * s);
}

double mass_scaling_rate(const Scene& scene, double dt) {
  const double ramp = std::clamp(mass_scaling_load(scene, dt) / kMassScalingLoadHeld - 1, 0.0, 1.0);
  return ramp * std::log(2.0) / scene.solver.particle_spacing;
}

std::vector<float> collider_distance_grids(const Scene& scene) {
  std::vector<float> all;
  for (const Collider& c : scene.colliders)
    if (c.file.shape && (c.shape == Collider::Shape::Mesh || c.shape == Collider::Shape::Vdb))
      all.insert(all.end(), c.file.shape->distance.begin(), c.file.shape->distance.end());
  if (all.empty()) all.push_back(0.0f);
  return all;
}

std::vector<PbfPose> collider_poses(const Scene& scene, double t) {
  std::vector<PbfPose> poses(std::max<std::size_t>(scene.colliders.size(), 1));
  for (std::size_t i = 0; i < scene.colliders.size(); ++i) {
    const RigidPose q = collider_pose_at(scene.colliders[i], t);
    PbfPose& out = poses[i];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out.rotation[4 * r + c] = static_cast<float>(q.rotation[3 * r + c]);
    for (int a = 0; a < 3; ++a) {
      out.origin[a] = static_cast<float>(q.origin[a]);
      out.pivot[a] = static_cast<float>(q.pivot[a]);
      out.velocity[a] = static_cast<float>(q.velocity[a]);
      out.spin[a] = static_cast<float>(q.spin[a]);
    }
  }
  return poses;
}

std::uint64_t estimate_device_memory(const Scene& scene, std::size_t num_particles, std::uint32_t max_neighbors) {
  const SolverConstants c = derive_constants(scene);
  const double slots = max_neighbors ? max_neighbors : c.max_neighbors;
  const double n = static_cast<double>(num_particles);
  const double cells = cell_count(c) + 1;
  const double float4 = 16, word = 4;
  const double per_particle =
      6 * float4                 // position, velocity, predicted, and their reorder targets (which
                                 // hold delta p, the vorticity, the velocity after viscosity)
      + 2 * float4 + word        // the frame's start (position, velocity, ids), to redo a frame
      + float4                   // the solids' gradient
      + 2 * word                 // density, lambda
      + 2 * word                 // ids and their reorder target
      + 2 * word                 // particle cell, sorted index
      + 2 * word                 // the neighbor list's header
      + 4 * word / 256 + 1       // error partials per work-group
      + slots * 2;               // neighbor lists, 16 bits a slot
  const double per_cell = 2 * word + word / 128 + 1;  // start table, fill counters, scan sums
  double distance_grids = 0;  // SDF colliders
  for (const Collider& col : scene.colliders)
    if (col.file.shape) distance_grids += word * static_cast<double>(col.file.shape->distance.size());
  // Whitewater (solver/whitewater.cpp): per diffuse slot position, velocity, id, their compaction
  // targets and the frame's start, and the scanned flags; per fluid slot the emission counts.
  double whitewater = 0;
  if (scene.whitewater.enabled) {
    const double slots_white = whitewater_capacity(scene, num_particles);
    whitewater = slots_white * (3 * (2 * float4 + word) + word + word / 256) + n * (word + word / 256);
  }
  return saturate(n * per_particle + cells * per_cell + distance_grids + whitewater + sizeof(PbfParams) + 4096);
}

void check_fits_device(const Scene& scene, std::size_t num_particles, const DeviceInfo& device) {
  const SolverConstants c = derive_constants(scene);
  const double cells = cell_count(c);
  const std::uint64_t need = estimate_device_memory(scene, num_particles);
  const std::uint64_t largest = saturate(static_cast<double>(num_particles) * c.max_neighbors * 2);  // neighbor lists
  auto mib = [](std::uint64_t b) { return std::to_string((b >> 20) + ((b & 0xfffff) != 0)) + " MiB"; };
  const std::string spacing = "solver.particle_spacing";
  const FileLoc at = scene.where(spacing);
  if (num_particles == 0)
    throw SceneError(scene.where("fluid"), "fluid",
                     "expected volumes holding at least one particle, got 0 (smaller than the spacing?)");
  if (num_particles > 0xffffffffull / 2 || cells > 0xffffffffull / 2) {
    char count[32];
    std::snprintf(count, sizeof count, "%.3g", cells);
    throw SceneError(at, spacing,
                     "expected fewer than 2^31 particles and grid cells, got " + std::to_string(num_particles) +
                         " particles and " + (cells < 1e15 ? std::to_string(static_cast<std::uint64_t>(cells)) : count) +
                         " cells");
  }
  check_float_constants(scene, make_params(scene, c, static_cast<std::uint32_t>(num_particles)));
  if (need > device.global_memory * 9 / 10 || largest > device.max_allocation)
    throw SceneError(at, spacing,
                     "expected a scene that fits " + device.name + " (" + mib(device.global_memory) +
                         ", largest buffer " + mib(device.max_allocation) + "), got " + std::to_string(num_particles) +
                         " particles needing about " + mib(need) + " (largest buffer " + mib(largest) +
                         "): use a larger particle_spacing or another --device");
  // Neighbor slots are indexed in 32 bits on the device (kernels/pbf_shared.h neighbor_slot).
  const double slots = static_cast<double>(num_particles) * c.max_neighbors;
  if (slots >= 4294967296.0)
    throw SceneError(at, spacing,
                     "expected fewer than 2^32 neighbor slots (particles x " + std::to_string(c.max_neighbors) +
                         " neighbors each), got " + std::to_string(num_particles) + " particles: use a larger "
                         "particle_spacing or a smaller kernel_radius");
}

std::uint64_t device_capacity(const Scene& scene, const std::vector<EmitterPlan>& plans, std::uint64_t initial,
                              const DeviceInfo& device) {
  const std::uint64_t capacity = particle_capacity(scene, plans, initial);
  if (capacity > initial) check_fits_device(scene, static_cast<std::size_t>(capacity), device);
  return capacity;
}

LatticeFill fill_lattice_for_device(const Scene& scene, const DeviceInfo& device) {
  // Before the fill: what clearly cannot fit the device, or this machine's memory for the fill.
  const double bound = particle_count_upper_bound(scene);
  const auto clipped = static_cast<std::size_t>(std::min(bound >= 0 ? bound : 0.0, 4294967295.0));
  if (!(bound < 2147483648.0) || estimate_device_memory(scene, clipped) > device.global_memory)
    check_fits_device(scene, clipped, device);
  const std::uint64_t fill_memory = estimate_lattice_memory(bound);
  const std::uint64_t host = host_memory_bytes();
  if (fill_memory > host)
    throw SceneError(scene.where("solver.particle_spacing"), "solver.particle_spacing",
                     "expected a scene whose lattice fill fits this machine's memory (" +
                         format_bytes(static_cast<double>(host)) + "), got up to " +
                         std::to_string(static_cast<std::uint64_t>(bound)) + " particles needing " +
                         format_bytes(static_cast<double>(fill_memory)));
  LatticeFill fill = fill_lattice(scene);
  check_fits_device(scene, fill.positions.size(), device);
  return fill;
}

Scene resolve_solver_defaults(Scene scene) {
  scene.solver.relaxation = derive_constants(scene).relaxation;
  return scene;
}

}  // namespace pbf
