// Surface tension and adhesion (Akinci, Akinci & Teschner 2013) from a scene's sigma in N/m: the
// model's coefficients, the adhesion kernel's half-space table, and the capillary time-step limit.
//
// The curvature term -curvature sum_j K_ij (n_i - n_j) carries the surface tension: its
// coefficient makes it push a sphere's surface layer inwards with Laplace's 2 sigma / R (measured
// on lattice spheres below), so a drop's pace follows sigma at any spacing. The cohesion pair
// force F(r) = -gamma M m C(r) (M the particle's inertial mass, m the kernels' mass) holds the
// surface layer, which the curvature term alone pulls outwards (particles leave the surface), at
// a quarter of sigma's work of cohesion: two half-spaces held by it would have, per unit area,
// 2 sigma / 4 = n^2 M m gamma pi / 4 int_0^h C(s) s^4 ds (n = 1 / s^3 particles per volume; pairs
// straddling a plane, integrated over their separation). At the full work of cohesion its pull
// between every pair at the rest spacing makes the fluid a soft solid whose stiffness grows as
// sigma / s against the Laplace pressure sigma / R: a drop stops short of round at fine spacings.
// The adhesion coefficient follows the work of adhesion, doubled: a wall's pull on the fluid
// beside it would release, per unit area, 2 sigma (1 + cos theta), so that a collider's `adhesion`
// (1 + cos theta) / 2 is 1 for a wall water wets fully, 0.5 for a contact angle of 90 degrees.
// Measured on a 4 mm block of water settling on a floor (docs/performance.md): at the work of
// adhesion itself `adhesion` 1 left a contact angle of 92 degrees, not a film; doubled, 1 spreads
// and 0.5 gives 91-92 degrees at 0.3, 0.2 and 0.15 mm (below 0.5 the angles stop short of theory:
// 100 degrees at 0.25, 127-137 with no adhesion, where PBF's walls hold a drop as a cap).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "pbf/solver.hpp"

namespace pbf {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The share of sigma's work of cohesion the cohesion force carries (see the top of the file).
constexpr double kCohesionShare = 0.25;
// What the adhesion's pull carries of the work of adhesion (see the top of the file).
constexpr double kAdhesionShare = 2;

// Akinci's cohesion spline C(r), with its 32 / (pi h^9).
double cohesion_kernel(double r, double h) {
  if (r >= h) return 0;
  const double a = std::pow(h - r, 3) * std::pow(r, 3);
  const double c = 2 * r > h ? a : 2 * a - std::pow(h, 6) / 64;
  return 32 / (kPi * std::pow(h, 9)) * c;
}

// Akinci's adhesion kernel A(r): 0 below h / 2 and beyond h.
double adhesion_kernel(double r, double h) {
  if (2 * r <= h || r >= h) return 0;
  return 0.007 / std::pow(h, 3.25) * std::pow(-4 * r * r / h + 6 * r - 2 * h, 0.25);
}

// Simpson's rule over [a, b] with `intervals` (even) pieces.
template <class F>
double integrate(F&& f, double a, double b, int intervals = 2048) {
  if (b <= a) return 0;
  const double step = (b - a) / intervals;
  double sum = f(a) + f(b);
  for (int k = 1; k < intervals; ++k) sum += (k % 2 ? 4 : 2) * f(a + k * step);
  return sum * step / 3;
}


// The pressure the curvature term with coefficient 1 builds at the centre of a large sphere, times
// its radius R: each particle's inward push M a . (-x / |x|) spread over its shell 4 pi |x|^2,
// summed. The particles fill spheres of 6 and 10 h on the scene's lattice (spacing s), with the
// device's kernels (spiky density and gradient, K_ij from the densities). The term sums over
// neighbors within h without a kernel weight, and a lattice has pairs at exactly h (at h = 2 s, 6
// of a particle's 38) that rounding would put in or out of the sum: they count half, as in a fluid,
// where as many pairs cross h inwards as outwards. The two radii extrapolate, linearly in 1 / R,
// to R -> infinity (the term's pressure has a 1 / R^2 part: at R = 5 h the coefficient would be 6%
// smaller, at 14 h 2%).
double curvature_pressure_times_radius(double s, double h, double kernel_mass, double inertial_mass, double rho0) {
  // The particles are lattice sites, so their neighbors are the lattice offsets within h (ties at
  // exactly h weighted 1/2), each with its kernel terms, looked up through a dense index of sites.
  struct Offset {
    int di, dj, dk;
    double weight, density, gradient[3];  // the pair's share of the sum, m W(r), (m / rho0) grad W
  };
  std::vector<Offset> offsets;
  const int reach = static_cast<int>(std::ceil(h / s));
  for (int k = -reach; k <= reach; ++k)
    for (int j = -reach; j <= reach; ++j)
      for (int i = -reach; i <= reach; ++i) {
        const double r = s * std::sqrt(double(i * i + j * j + k * k));
        if ((i == 0 && j == 0 && k == 0) || r > h * (1 + 1e-9)) continue;
        const double d = std::max(h - r, 0.0);
        const double g = -45 / (kPi * std::pow(h, 6)) * d * d / r * kernel_mass / rho0;  // grad W = W'(r) x / r
        offsets.push_back({i, j, k, r < h * (1 - 1e-9) ? 1.0 : 0.5, kernel_mass * 15 / (kPi * std::pow(h, 6)) * d * d * d,
                           {g * i * s, g * j * s, g * k * s}});
      }
  const double self_density = kernel_mass * 15 / (kPi * std::pow(h, 3));
  const double radii_in_h[2] = {6, 10};
  double pressure_times_radius[2] = {0, 0};
  for (int which = 0; which < 2; ++which) {
    const double radius = radii_in_h[which] * h;
    // Sites (i + 1/2, j + 1/2, k + 1/2) s for i, j, k in [-side, side), with a margin of reach.
    const int side = static_cast<int>(std::ceil(radius / s)), width = 2 * (side + reach);
    auto site = [&](int i, int j, int k) {
      return (static_cast<std::size_t>(k + side + reach) * width + (j + side + reach)) * width + (i + side + reach);
    };
    auto inside = [&](int i, int j, int k) {
      const double x = (i + 0.5) * s, y = (j + 0.5) * s, z = (k + 0.5) * s;
      return x * x + y * y + z * z < radius * radius;
    };
    std::vector<double> density(static_cast<std::size_t>(width) * width * width, 0.0);
    std::vector<std::array<double, 3>> normal(density.size(), {0, 0, 0});
    for (int k = -side; k < side; ++k)
      for (int j = -side; j < side; ++j)
        for (int i = -side; i < side; ++i) {
          if (!inside(i, j, k)) continue;
          double& rho = density[site(i, j, k)];
          std::array<double, 3>& n = normal[site(i, j, k)];
          rho = self_density;
          for (const Offset& o : offsets) {
            if (!inside(i + o.di, j + o.dj, k + o.dk)) continue;
            rho += o.density;
            for (int a = 0; a < 3; ++a) n[a] -= h * o.gradient[a];  // r = x_i - x_j = -offset
          }
        }
    double pressure = 0;
    for (int k = -side; k < side; ++k)
      for (int j = -side; j < side; ++j)
        for (int i = -side; i < side; ++i) {
          if (!inside(i, j, k)) continue;
          const std::size_t me = site(i, j, k);
          double a[3] = {0, 0, 0};
          for (const Offset& o : offsets) {
            if (!inside(i + o.di, j + o.dj, k + o.dk)) continue;
            const std::size_t other = site(i + o.di, j + o.dj, k + o.dk);
            const double weight = o.weight * 2 * rho0 / (density[me] + density[other]);
            for (int q = 0; q < 3; ++q) a[q] -= weight * (normal[me][q] - normal[other][q]);
          }
          const double x[3] = {(i + 0.5) * s, (j + 0.5) * s, (k + 0.5) * s};
          const double r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
          pressure += inertial_mass * -(a[0] * x[0] + a[1] * x[1] + a[2] * x[2]) / std::sqrt(r2) / (4 * kPi * r2);
        }
    pressure_times_radius[which] = pressure * radius;
  }
  // P R = A + B / R: A from the two radii.
  return (pressure_times_radius[1] * radii_in_h[1] - pressure_times_radius[0] * radii_in_h[0]) /
         (radii_in_h[1] - radii_in_h[0]);
}

}  // namespace

double adhesion_half_space(double d, double h) {
  // The pull along the normal of a solid filling everything beyond distance d:
  // int A(|r|) cos(theta) dV over the half-space = pi int_d^h A(r) (r^2 - d^2) dr.
  d = std::max(d, 0.0);
  return kPi * integrate([&](double r) { return adhesion_kernel(r, h) * (r * r - d * d); }, std::max(d, h / 2), h);
}

SurfaceTensionCoefficients surface_tension_coefficients(const Scene& scene, const SolverConstants& c) {
  SurfaceTensionCoefficients out;
  const double sigma = scene.solver.surface_tension;
  if (!(sigma > 0)) return out;
  const double h = scene.solver.kernel_radius, s = scene.solver.particle_spacing;
  const double n = 1 / (s * s * s);
  const double moment = integrate([&](double r) { return cohesion_kernel(r, h) * std::pow(r, 4); }, 0, h);
  out.gamma = kCohesionShare * 8 * sigma / (kPi * n * c.particle_mass * n * c.mass * moment);
  out.cohesion = out.gamma * c.mass * 32 / (kPi * std::pow(h, 9));
  // Laplace: 2 sigma / R = curvature * (the pressure of coefficient 1 at radius R).
  out.curvature = 2 * sigma / curvature_pressure_times_radius(s, h, c.mass, c.particle_mass, scene.solver.rest_density);
  // W_a = n M B int_0^h d A_half(d) dd for a pull B per unit of the table: B per unit of `adhesion`.
  const double work = integrate([&](double d) { return d * adhesion_half_space(d, h); }, 0, h, 256);
  out.adhesion_per_unit = kAdhesionShare * 2 * sigma / (n * c.particle_mass * work);
  return out;
}

double capillary_time_step(const Scene& scene) {
  const double sigma = scene.solver.surface_tension;
  if (!(sigma > 0)) return std::numeric_limits<double>::infinity();
  const double s = scene.solver.particle_spacing;
  return std::sqrt(scene.solver.rest_density * s * s * s / (2 * kPi * sigma));
}

}  // namespace pbf
