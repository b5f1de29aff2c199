// Surface tension and adhesion (Akinci, Akinci & Teschner 2013) from a scene's sigma in N/m: the
// model's coefficients, the adhesion kernel's half-space table, and the capillary time-step limit.
//
// The model's gamma is a pair-force strength, not sigma. Two half-spaces of fluid held by the
// cohesion pair force F(r) = -gamma M m C(r) (M the particle's inertial mass, m the kernels' mass)
// have, per unit area, the work of cohesion 2 sigma = n^2 M m gamma pi / 4 int_0^h C(s) s^4 ds
// (n = 1 / s^3 particles per volume; pairs straddling a plane, integrated over their separation):
// gamma follows from sigma. The adhesion coefficient is set the same way: a wall's pull on the
// fluid beside it releases, per unit area, the work of adhesion sigma (1 + cos theta), so a
// collider's `adhesion` (1 + cos theta) / 2 is 1 for a wall water wets fully, 0.5 for a contact
// angle of 90 degrees, 0 for none.
#include <algorithm>
#include <cmath>
#include <limits>

#include "pbf/solver.hpp"

namespace pbf {

namespace {

constexpr double kPi = 3.14159265358979323846;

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
  out.gamma = 8 * sigma / (kPi * n * c.particle_mass * n * c.mass * moment);
  out.cohesion = out.gamma * c.mass * 32 / (kPi * std::pow(h, 9));
  // Akinci's curvature term takes the same gamma, as the paper has it, although its units differ
  // from the cohesion's (an acceleration per unit of normal, not a pair force per mass squared): at
  // water's density it sets the drop's pace near Rayleigh's; docs/performance.md has what is open.
  out.curvature = out.gamma;
  // W_a = n M B int_0^h d A_half(d) dd for a pull B per unit of the table: B per unit of `adhesion`.
  const double work = integrate([&](double d) { return d * adhesion_half_space(d, h); }, 0, h, 256);
  out.adhesion_per_unit = 2 * sigma / (n * c.particle_mass * work);
  return out;
}

double capillary_time_step(const Scene& scene) {
  const double sigma = scene.solver.surface_tension;
  if (!(sigma > 0)) return std::numeric_limits<double>::infinity();
  const double s = scene.solver.particle_spacing;
  return std::sqrt(scene.solver.rest_density * s * s * s / (2 * kPi * sigma));
}

}  // namespace pbf
