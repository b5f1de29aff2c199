#include "reference.hpp"

#include <algorithm>
#include <complex>
#include <cmath>

namespace pbf::reference {

namespace {

V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 add(const V3& a, const V3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
V3 mul(double s, const V3& a) { return {s * a[0], s * a[1], s * a[2]}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double len(const V3& a) { return std::sqrt(dot(a, a)); }
V3 cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// Calls f(r) for every rest-lattice point within h of a lattice point, itself excluded.
template <class F>
void for_each_lattice_neighbor(double spacing, double h, F&& f) {
  const int reach = static_cast<int>(h / spacing) + 1;
  for (int k = -reach; k <= reach; ++k)
    for (int j = -reach; j <= reach; ++j)
      for (int i = -reach; i <= reach; ++i) {
        const V3 r{i * spacing, j * spacing, k * spacing};
        if ((i || j || k) && len(r) < h) f(r);
      }
}

// Solids combine as independent half-spaces: the uncovered fraction of the rest neighborhood is
// the product of each solid's uncovered fraction. Collects what each covers; boundary_density
// differentiates the product.
struct Covered {
  double covered;
  V3 gradient;  // d density / d x of this solid alone
};

void add_half_space(const Constants& c, double d, const V3& n, std::vector<Covered>& solids) {
  if (d >= c.h) return;
  double g = 0;
  const double b = wall_density(c, std::max(d, 0.0), &g);
  solids.push_back({b / c.rest_density, mul(-g, n)});
}

V3 col_a(const PbfCollider& c) { return {c.a[0], c.a[1], c.a[2]}; }
V3 col_b(const PbfCollider& c) { return {c.b[0], c.b[1], c.b[2]}; }

// Collider k's rest frame: R^T (x - origin) + pivot, and directions back: R n.
V3 to_rest(const Walls& w, std::uint32_t k, const V3& x) {
  if (w.poses.empty()) return x;
  const PbfPose& q = w.poses[k];
  V3 d, out;
  for (int a = 0; a < 3; ++a) d[a] = x[a] - q.origin[a];
  for (int a = 0; a < 3; ++a)
    out[a] = q.rotation[a] * d[0] + q.rotation[4 + a] * d[1] + q.rotation[8 + a] * d[2] + q.pivot[a];
  return out;
}
V3 to_world_direction(const Walls& w, std::uint32_t k, const V3& n) {
  if (w.poses.empty()) return n;
  const PbfPose& q = w.poses[k];
  V3 out;
  for (int a = 0; a < 3; ++a) out[a] = q.rotation[4 * a] * n[0] + q.rotation[4 * a + 1] * n[1] + q.rotation[4 * a + 2] * n[2];
  return out;
}

// Signed distance to collider k (box: centre a, half extents b; sphere: centre a, radius b[0])
// and the outward normal, in the world.
double collider_distance(const PbfCollider& col, const Walls& w, std::uint32_t k, const V3& x, V3& normal) {
  const V3 y = to_rest(w, k, x), a = col_a(col);
  double d = 0;
  V3 n{0, 1, 0};
  if (col.type == PBF_COLLIDER_SPHERE) {
    const V3 r = sub(y, a);
    const double l = len(r);
    d = l - col.b[0];
    if (l > 0) n = mul(1 / l, r);
  } else {
    V3 r = sub(y, a), outside, beyond;
    for (int q = 0; q < 3; ++q) {
      outside[q] = std::abs(r[q]) - col.b[q];
      beyond[q] = std::max(outside[q], 0.0) * (r[q] < 0 ? -1 : 1);
    }
    const double l = len(beyond);
    if (l > 0) {
      d = l;
      n = mul(1 / l, beyond);
    } else {
      int best = 0;
      for (int q = 1; q < 3; ++q)
        if (outside[q] > outside[best]) best = q;
      d = outside[best];
      n = {0, 0, 0};
      n[best] = r[best] < 0 ? -1 : 1;
    }
  }
  normal = to_world_direction(w, k, n);
  return d;
}

}  // namespace

std::vector<std::uint32_t> exclusive_scan(const std::vector<std::uint32_t>& in) {
  std::vector<std::uint32_t> out(in.size());
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    out[i] = sum;
    sum += in[i];
  }
  return out;
}

std::uint32_t cell_index(const PbfParams& p, const V3& x) {
  int c[3];
  for (int a = 0; a < 3; ++a)
    c[a] = std::clamp(static_cast<int>(std::floor((x[a] - p.grid_origin[a]) / p.cell_size)), 0, p.grid_dims[a] - 1);
  return static_cast<std::uint32_t>(c[0] + p.grid_dims[0] * (c[1] + p.grid_dims[1] * c[2]));
}

Neighbors brute_force_neighbors(const PbfParams& p, const std::vector<V3>& x) {
  Neighbors nb(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = 0; j < x.size(); ++j)
      if (i != j && dot(sub(x[i], x[j]), sub(x[i], x[j])) < double(p.h2)) nb[i].push_back(static_cast<std::uint32_t>(j));
  return nb;
}

double poly6(double h, double r) {
  if (r >= h) return 0;
  return 315.0 / (64.0 * M_PI * std::pow(h, 9)) * std::pow(h * h - r * r, 3);
}

double spiky(double h, double r) {
  if (r >= h) return 0;
  return 15.0 / (M_PI * std::pow(h, 6)) * std::pow(h - r, 3);
}

V3 spiky_gradient(double h, const V3& r) {
  const double l = len(r);
  if (l <= 0 || l >= h) return {0, 0, 0};
  return mul(-45.0 / (M_PI * std::pow(h, 6)) * (h - l) * (h - l) / l, r);
}

Constants make_constants(double spacing, double h, double rest_density, double scorr_k, int scorr_n, double scorr_dq,
                         double relaxation, double viscosity, double vorticity, double dt) {
  Constants c;
  c.spacing = spacing, c.h = h, c.rest_density = rest_density;
  double kernel_sum = spiky(h, 0);
  for_each_lattice_neighbor(spacing, h, [&](const V3& r) { kernel_sum += spiky(h, len(r)); });
  c.mass = rest_density / kernel_sum;
  for_each_lattice_neighbor(spacing, h, [&](const V3& r) {
    const V3 g = mul(c.mass / rest_density, spiky_gradient(h, r));
    c.constraint_scale += dot(g, g);
  });
  c.relaxation = relaxation > 0 ? relaxation : 0.01 * c.constraint_scale;
  // The undamped Jacobi operator's largest eigenvalue on the rest lattice: for multipliers
  // lambda_j = exp(i k.x_j) it multiplies them by |sum_j exp(i k.r_j) grad_j|^2 / (sum_j |grad_j|^2 + eps).
  double diagonal = c.relaxation, fastest = 0;
  for_each_lattice_neighbor(spacing, h, [&](const V3& r) {
    const V3 g = mul(c.mass / rest_density, spiky_gradient(h, r));
    diagonal += dot(g, g);
  });
  constexpr int samples = 32;
  for (int a = -samples; a <= samples; a += 2)
    for (int b = -samples; b <= samples; b += 2)
      for (int q = -samples; q <= samples; q += 2) {
        const V3 k{M_PI * a / (samples * spacing), M_PI * b / (samples * spacing), M_PI * q / (samples * spacing)};
        std::complex<double> v[3];
        for_each_lattice_neighbor(spacing, h, [&](const V3& r) {
          const V3 g = mul(c.mass / rest_density, spiky_gradient(h, r));
          const std::complex<double> phase = std::polar(1.0, dot(k, r));
          for (int d = 0; d < 3; ++d) v[d] += phase * g[d];
        });
        fastest = std::max(fastest, (std::norm(v[0]) + std::norm(v[1]) + std::norm(v[2])) / diagonal);
      }
  c.fastest_jacobi_mode = fastest;
  c.jacobi_weight = 1.95 / fastest;
  c.scorr_k = scorr_k / c.constraint_scale;
  c.scorr_n = scorr_n;
  c.scorr_dq = scorr_dq;
  c.viscosity = viscosity, c.vorticity = vorticity, c.dt = dt;
  return c;
}

double wall_density(const Constants& c, double d, double* normal_gradient) {
  // Rest-lattice particles beyond the surface, at depths (k + 1/2) spacing, laterally aligned
  // with the particle; at d = spacing / 2 they are its missing lattice neighbors.
  const double s = c.spacing;
  const int reach = static_cast<int>(c.h / s) + 1;
  double rho = 0, g = 0;
  for (int k = 0; k <= 2 * reach; ++k)
    for (int j = -reach; j <= reach; ++j)
      for (int i = -reach; i <= reach; ++i) {
        const V3 r{i * s, d + (k + 0.5) * s, j * s};  // from the wall particle to x, along +y
        rho += c.mass * spiky(c.h, len(r));
        g -= c.mass * spiky_gradient(c.h, r)[1];
      }
  if (normal_gradient) *normal_gradient = g;
  return rho;
}

double wall_pair_density(const Constants& c, double d1, double d2, double* gradient_1) {
  // Rest-lattice particles beyond two perpendicular walls, on the walls' own lattice.
  const double s = c.spacing;
  const int reach = static_cast<int>(c.h / s) + 1;
  double rho = 0, g = 0;
  for (int i = 0; i <= 2 * reach; ++i)
    for (int j = 0; j <= 2 * reach; ++j)
      for (int k = -reach; k <= reach; ++k) {
        const V3 r{d1 + (i + 0.5) * s, d2 + (j + 0.5) * s, k * s};
        rho += c.mass * spiky(c.h, len(r));
        g -= c.mass * spiky_gradient(c.h, r)[0];
      }
  if (gradient_1) *gradient_1 = g;
  return rho;
}

double boundary_density(const PbfParams& p, const Constants& c, const V3& x, const Walls& w, V3& gradient) {
  // Domain walls: each wall's lattice, minus what two perpendicular walls both count.
  std::vector<std::pair<double, V3>> walls;  // distance, normal into the fluid
  for (int a = 0; a < 3; ++a) {
    V3 n{0, 0, 0};
    n[a] = 1;
    walls.push_back({x[a] - w.min[a], n});
    n[a] = -1;
    walls.push_back({w.max[a] - x[a], n});
  }
  double wall_rho = 0;
  V3 wall_gradient{0, 0, 0};
  for (std::size_t a = 0; a < walls.size(); ++a) {
    double g = 0;
    wall_rho += wall_density(c, std::max(walls[a].first, 0.0), &g);
    wall_gradient = add(wall_gradient, mul(-g, walls[a].second));
    for (std::size_t b = a + 1; b < walls.size(); ++b) {
      if (dot(walls[a].second, walls[b].second) != 0) continue;  // only perpendicular walls meet
      const double da = std::max(walls[a].first, 0.0), db = std::max(walls[b].first, 0.0);
      double ga = 0, gb = 0;
      wall_rho -= wall_pair_density(c, da, db, &ga);
      wall_pair_density(c, db, da, &gb);
      wall_gradient = add(wall_gradient, add(mul(ga, walls[a].second), mul(gb, walls[b].second)));
    }
  }
  std::vector<Covered> solids;
  for (std::uint32_t k = 0; k < p.num_colliders; ++k) {
    V3 n;
    const double d = collider_distance(p.colliders[k], w, k, x, n);
    if (d > 0) add_half_space(c, d, n, solids);
  }
  // Colliders fold in as independent half-spaces: with W = 1 - walls / rho_0 and
  // open = prod (1 - s_k), density = rho_0 (1 - W open); differentiate the product.
  const double wall_open = 1 - wall_rho / c.rest_density;
  double open = 1;
  for (const Covered& s : solids) open *= 1 - s.covered;
  gradient = mul(open, wall_gradient);
  for (std::size_t k = 0; k < solids.size(); ++k) {
    double others = wall_open;
    for (std::size_t l = 0; l < solids.size(); ++l)
      if (l != k) others *= 1 - solids[l].covered;
    gradient = add(gradient, mul(others, solids[k].gradient));
  }
  return c.rest_density * (1 - wall_open * open);
}

V3 collide(const PbfParams& p, const Constants& c, V3 x, const Walls& w) {
  const double m = 0.5 * c.spacing;
  for (std::uint32_t k = 0; k < p.num_colliders; ++k) {
    V3 n;
    const double d = collider_distance(p.colliders[k], w, k, x, n);
    if (d < m) x = add(x, mul(m - d, n));
  }
  for (int q = 0; q < 3; ++q) x[q] = std::clamp(x[q], w.min[q] + m, w.max[q] - m);
  return x;
}

double mass_scaling_weight(const PbfParams& p, const V3& offset) {
  // Mass scaling: inverse masses grow as exp(kappa height), so a particle `offset` above another
  // has exp(kappa up . offset) times its inverse mass; the kernels use exp's (2, 2) Pade form.
  const double x = double(p.mass_scaling_rate) * (double(p.up[0]) * offset[0] + double(p.up[1]) * offset[1] + double(p.up[2]) * offset[2]);
  return (12 + 6 * x + x * x) / (12 - 6 * x + x * x);
}

void density_and_lambda(const PbfParams& p, const Constants& c, const std::vector<V3>& x, const Neighbors& nb,
                        const Walls& w, std::vector<double>& density, std::vector<double>& lambda) {
  const double m = c.mass, rho0 = c.rest_density, h = c.h;
  density.assign(x.size(), 0);
  lambda.assign(x.size(), 0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    double rho = m * spiky(h, 0);
    V3 grad_i{0, 0, 0};
    double sum_grad2 = 0;
    for (std::uint32_t j : nb[i]) {
      const V3 r = sub(x[i], x[j]);
      rho += m * spiky(h, len(r));
      const V3 g = mul(m / rho0, spiky_gradient(h, r));  // grad_{x_j} C_i = -g, same square
      grad_i = add(grad_i, g);
      sum_grad2 += mass_scaling_weight(p, sub(x[j], x[i])) * dot(g, g);  // j's inverse mass relative to i's
    }
    V3 wall_gradient;
    rho += boundary_density(p, c, x[i], w, wall_gradient);
    grad_i = add(grad_i, mul(1 / rho0, wall_gradient));
    const double constraint = std::max(rho / rho0 - 1, 0.0);
    density[i] = rho;
    lambda[i] = -double(p.jacobi_weight) * constraint /
                ((1 + double(p.compression_damping) * constraint) * (sum_grad2 + dot(grad_i, grad_i) + c.relaxation));
  }
}

std::vector<V3> delta_p(const PbfParams& p, const Constants& c, const std::vector<V3>& x, const Neighbors& nb,
                        const std::vector<double>& lambda, const Walls& w) {
  const double m = c.mass, rho0 = c.rest_density, h = c.h;
  // s_corr = -k ((W(r) - W(s)) / (W(dq h) - W(s)))^n, zero at and beyond the rest spacing s
  const double w_rest = poly6(h, c.spacing), w_dq = poly6(h, c.scorr_dq * h);
  std::vector<V3> dp(x.size(), V3{0, 0, 0});
  for (std::size_t i = 0; i < x.size(); ++i) {
    V3 sum{0, 0, 0};
    for (std::uint32_t j : nb[i]) {
      const V3 r = sub(x[i], x[j]);
      const double s_corr = -c.scorr_k * std::pow(std::max(poly6(h, len(r)) - w_rest, 0.0) / (w_dq - w_rest), c.scorr_n);
      sum = add(sum, mul(lambda[i] + mass_scaling_weight(p, r) * lambda[j] + s_corr, spiky_gradient(h, r)));
    }
    V3 wall_gradient;
    boundary_density(p, c, x[i], w, wall_gradient);
    dp[i] = add(mul(m / rho0, sum), mul(lambda[i] / rho0, wall_gradient));
    const double limit = 0.5 * h;  // at most half a kernel radius per iteration
    if (len(dp[i]) > limit) dp[i] = mul(limit / len(dp[i]), dp[i]);
  }
  return dp;
}

std::vector<V3> vorticity(const Constants& c, const std::vector<V3>& x, const std::vector<V3>& v, const Neighbors& nb,
                          const std::vector<double>& density) {
  std::vector<V3> omega(x.size(), V3{0, 0, 0});
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::uint32_t j : nb[i]) {
      const V3 grad_j = mul(-1, spiky_gradient(c.h, sub(x[i], x[j])));
      omega[i] = add(omega[i], mul(c.mass / density[j], cross(sub(v[j], v[i]), grad_j)));
    }
  return omega;
}

namespace {

// Velocity of collider k's material at world x.
V3 solid_velocity(const Walls& w, std::uint32_t k, const V3& x) {
  if (w.poses.empty()) return {0, 0, 0};
  const PbfPose& q = w.poses[k];
  const V3 spin{q.spin[0], q.spin[1], q.spin[2]}, r{x[0] - q.origin[0], x[1] - q.origin[1], x[2] - q.origin[2]};
  return add(V3{q.velocity[0], q.velocity[1], q.velocity[2]}, cross(spin, r));
}

// The solids' term of XSPH: walls as still fluid, each collider as fluid moving with it (only
// across its surface when free-slip).
V3 solid_drag(const PbfParams& p, const Constants& c, const V3& x, const V3& v, const Walls& w) {
  PbfParams walls_only = p;
  walls_only.num_colliders = 0;
  V3 unused;
  V3 drag = mul(-boundary_density(walls_only, c, x, w, unused) / c.rest_density, v);
  for (std::uint32_t k = 0; k < p.num_colliders; ++k) {
    V3 n;
    const double d = collider_distance(p.colliders[k], w, k, x, n);
    if (d >= c.h) continue;
    const double covered = wall_density(c, std::max(d, 0.0)) / c.rest_density;
    const V3 relative = sub(solid_velocity(w, k, x), v);
    drag = add(drag, mul(covered, p.colliders[k].no_slip ? relative : mul(dot(relative, n), n)));
  }
  return drag;
}

V3 friction(const PbfParams& p, const Constants& c, const V3& x, V3 v, const Walls& w) {
  for (std::uint32_t k = 0; k < p.num_colliders; ++k) {
    const double f = p.colliders[k].friction;
    if (f <= 0) continue;
    V3 n;
    if (collider_distance(p.colliders[k], w, k, x, n) > 1.5 * 0.5 * c.spacing) continue;
    const V3 vs = solid_velocity(w, k, x), relative = sub(v, vs), normal = mul(dot(relative, n), n);
    const double keep = f >= 1 ? 0.0 : std::pow(1 - f, 60 * c.dt);
    v = add(add(vs, normal), mul(keep, sub(relative, normal)));
  }
  return v;
}

}  // namespace

std::vector<V3> vorticity_and_viscosity(const PbfParams& p, const Constants& c, const std::vector<V3>& x,
                                        const std::vector<V3>& v, const std::vector<V3>& omega, const Neighbors& nb,
                                        const std::vector<double>& density, const Walls& w) {
  std::vector<V3> out(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    V3 eta{0, 0, 0}, smoothing{0, 0, 0};
    for (std::uint32_t j : nb[i]) {
      const V3 r = sub(x[i], x[j]);
      const double volume = c.mass / density[j];
      eta = add(eta, mul(volume * (len(omega[j]) - len(omega[i])), spiky_gradient(c.h, r)));
      smoothing = add(smoothing, mul(volume * poly6(c.h, len(r)), sub(v[j], v[i])));
    }
    // The solids are still fluid: their share of the XSPH sum is (rho_solid / rho_0) (0 - v_i).
    smoothing = add(smoothing, solid_drag(p, c, x[i], v[i], w));
    V3 vi = add(v[i], mul(c.viscosity, smoothing));
    if (c.vorticity > 0 && len(eta) > 1e-9) vi = add(vi, mul(c.dt * c.vorticity, cross(mul(1 / len(eta), eta), omega[i])));
    out[i] = friction(p, c, x[i], vi, w);
  }
  return out;
}

}  // namespace pbf::reference

namespace pbf::reference {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Akinci et al. 2013, eq. 2 and eq. 7, as the paper writes them.
double cohesion_kernel(double h, double r) {
  if (r >= h || r <= 0) return 0;
  const double a = std::pow(h - r, 3) * std::pow(r, 3);
  return 32 / (kPi * std::pow(h, 9)) * (2 * r > h ? a : 2 * a - std::pow(h, 6) / 64);
}
double adhesion_kernel(double h, double r) {
  if (2 * r <= h || r >= h) return 0;
  return 0.007 / std::pow(h, 3.25) * std::pow(-4 * r * r / h + 6 * r - 2 * h, 0.25);
}

// The pull along the normal of a solid half-space beyond distance d, summed in cylinder
// coordinates around the normal (height z, radius q): a midpoint rule over the solid itself.
double adhesion_pull(double h, double d) {
  constexpr int steps = 300;
  double sum = 0;
  const double dz = (h - d) / steps;
  for (int a = 0; a < steps; ++a) {
    const double z = d + (a + 0.5) * dz, reach = std::sqrt(std::max(h * h - z * z, 0.0)), dq = reach / steps;
    for (int b = 0; b < steps; ++b) {
      const double q = (b + 0.5) * dq, r = std::sqrt(q * q + z * z);
      sum += adhesion_kernel(h, r) * (z / r) * 2 * kPi * q * dq * dz;
    }
  }
  return sum;
}

}  // namespace

SurfaceTension surface_tension_constants(const Constants& c, double sigma) {
  SurfaceTension t;
  // Midpoint sums of the paper's kernels: 2 sigma / 4 = n^2 M m gamma pi / 4 int C(r) r^4 dr.
  constexpr int steps = 200000;
  double moment = 0;
  for (int k = 0; k < steps; ++k) {
    const double r = (k + 0.5) * c.h / steps;
    moment += cohesion_kernel(c.h, r) * std::pow(r, 4) * c.h / steps;
  }
  const double n = 1 / std::pow(c.spacing, 3), particle_mass = c.rest_density * std::pow(c.spacing, 3);
  t.gamma = 2 * sigma / (kPi * n * particle_mass * n * c.mass * moment);
  // Twice the work of adhesion, 2 sigma (1 + cos theta) = 4 sigma adhesion = n M B int d pull(d) dd.
  constexpr int samples = 64;
  double work = 0;
  for (int k = 0; k < samples; ++k) {
    const double d = (k + 0.5) * c.h / samples;
    work += d * adhesion_pull(c.h, d) * c.h / samples;
  }
  t.pull_per_adhesion = 2 * 2 * sigma / (n * particle_mass * work);  // doubled, as the host has it
  return t;
}

std::vector<V3> surface_normals(const Constants& c, const std::vector<V3>& x, const Neighbors& nb) {
  std::vector<V3> n(x.size(), V3{0, 0, 0});
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::uint32_t j : nb[i])
      n[i] = add(n[i], mul(c.h * c.mass / c.rest_density, spiky_gradient(c.h, sub(x[i], x[j]))));
  return n;
}

double curvature_pressure_in_sphere(const Constants& c, double curvature, double radius) {
  const double s = c.spacing, h = c.h;
  std::vector<V3> x;
  const int reach = static_cast<int>(std::ceil(radius / s));
  for (int k = -reach; k < reach; ++k)
    for (int j = -reach; j < reach; ++j)
      for (int i = -reach; i < reach; ++i) {
        const V3 q{(i + 0.5) * s, (j + 0.5) * s, (k + 0.5) * s};
        if (dot(q, q) < radius * radius) x.push_back(q);
      }
  // Pairs at exactly h (the lattice has them) are neighbors that count half in the curvature sum.
  Neighbors nb(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = 0; j < x.size(); ++j)
      if (i != j && len(sub(x[i], x[j])) < h * (1 + 1e-9)) nb[i].push_back(static_cast<std::uint32_t>(j));
  const std::vector<V3> n = surface_normals(c, x, nb);
  std::vector<double> density(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    density[i] = c.mass * spiky(h, 0);
    for (std::uint32_t j : nb[i]) density[i] += c.mass * spiky(h, len(sub(x[i], x[j])));
  }
  double pressure = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    V3 a{0, 0, 0};
    for (std::uint32_t j : nb[i])
      a = add(a, mul(-curvature * (len(sub(x[i], x[j])) < h * (1 - 1e-9) ? 1.0 : 0.5) * 2 * c.rest_density /
                         (density[i] + density[j]),
                     sub(n[i], n[j])));
    const double r = len(x[i]);
    pressure += c.rest_density * s * s * s * -dot(a, x[i]) / r / (4 * kPi * r * r);
  }
  return pressure;
}

std::vector<V3> surface_tension(const PbfParams& p, const Constants& c, const SurfaceTension& t,
                                const std::vector<V3>& x, std::vector<V3>& v, const Neighbors& nb,
                                const std::vector<double>& density, const Walls& w, double wall_adhesion,
                                const std::vector<double>& collider_adhesion) {
  const std::vector<V3> n = surface_normals(c, x, nb);
  std::vector<V3> out(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    V3 a{0, 0, 0};
    for (std::uint32_t j : nb[i]) {
      const V3 r = sub(x[i], x[j]);
      const double l = len(r), k = 2 * c.rest_density / (density[i] + density[j]);
      V3 pair = mul(-t.curvature, sub(n[i], n[j]));
      if (l > 0) pair = add(pair, mul(-t.gamma * c.mass * cohesion_kernel(c.h, l) / l, r));
      a = add(a, mul(k, pair));
    }
    // Walls: each pulls towards itself; colliders along their normal.
    for (int q = 0; q < 3; ++q) {
      const double lo = x[i][q] - w.min[q], hi = w.max[q] - x[i][q];
      if (lo < c.h) a[q] -= wall_adhesion * t.pull_per_adhesion * adhesion_pull(c.h, std::max(lo, 0.0));
      if (hi < c.h) a[q] += wall_adhesion * t.pull_per_adhesion * adhesion_pull(c.h, std::max(hi, 0.0));
    }
    for (std::uint32_t k = 0; k < p.num_colliders; ++k) {
      V3 normal;
      const double d = collider_distance(p.colliders[k], w, k, x[i], normal);
      if (d < c.h && collider_adhesion[k] > 0)
        a = sub(a, mul(collider_adhesion[k] * t.pull_per_adhesion * adhesion_pull(c.h, std::max(d, 0.0)), normal));
    }
    v[i] = add(v[i], mul(c.dt, a));
    out[i] = collide(p, c, add(x[i], mul(c.dt * c.dt, a)), w);
  }
  return out;
}

double whitewater_random(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  std::uint32_t h = (a * 0x9E3779B1u) ^ ((b + 0x7F4A7C15u) * 0x85EBCA77u) ^ ((c + 0x165667B1u) * 0xC2B2AE3Du);
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  h ^= h >> 15;
  return static_cast<double>(h >> 8) / 16777216.0;
}

double whitewater_ramp(double value, double lo, double hi) {
  return (std::min(value, hi) - std::min(value, lo)) / (hi - lo);
}

int whitewater_type(const PbfWhitewater& w, std::uint32_t fluid_neighbors) {
  if (fluid_neighbors < w.spray_below) return 0;
  if (fluid_neighbors > w.bubble_above) return 2;
  return 1;
}

WhitewaterEmission whitewater_emission(const PbfParams& p, const PbfWhitewater& w, const std::vector<V3>& x,
                                       const std::vector<V3>& v, const std::vector<std::uint32_t>& ids,
                                       const Neighbors& nb, const std::vector<V3>& normal, std::uint32_t step) {
  const std::size_t n = x.size();
  const double h = p.h;
  WhitewaterEmission out;
  for (auto* a : {&out.speed_potential, &out.trapped_air, &out.wave_crest, &out.expected, &out.draw})
    a->assign(n, 0.0);
  out.count.assign(n, 0);
  // Outward unit normals: compute_surface_normals' n points into the fluid.
  std::vector<V3> outward(n, V3{0, 0, 0});
  std::vector<bool> has_normal(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    const double l = len(normal[i]);
    if (l > 0.5) {
      outward[i] = mul(-1 / l, normal[i]);
      has_normal[i] = true;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double speed = len(v[i]);
    const double kinetic = whitewater_ramp(speed, w.speed[0], w.speed[1]);
    // Ihmsen's delta^vn: the particle moves along its outward normal.
    const bool crest = has_normal[i] && speed > 0 && dot(v[i], outward[i]) / speed >= 0.6;
    double trapped_air = 0, curvature = 0;
    for (std::uint32_t j : nb[i]) {
      const V3 x_ij = sub(x[i], x[j]), v_ij = sub(v[i], v[j]);
      const double r = len(x_ij), vl = len(v_ij);
      if (r <= 0) continue;
      const double weight = std::max(1 - r / h, 0.0);
      if (vl > 0) trapped_air += vl * (1 - dot(v_ij, x_ij) / (vl * r)) * weight;
      // kappa_ij = 1 - n^_i . n^_j where x^_ji . n^_i < 0 (j behind i's surface), else 0.
      if (crest && has_normal[j] && dot(sub(x[j], x[i]), outward[i]) < 0)
        curvature += (1 - dot(outward[i], outward[j])) * weight;
    }
    out.speed_potential[i] = kinetic;
    out.trapped_air[i] = trapped_air;
    out.wave_crest[i] = curvature;
    const double rate = w.trapped_air[2] * whitewater_ramp(trapped_air, w.trapped_air[0], w.trapped_air[1]) +
                        w.wave_crest[2] * whitewater_ramp(curvature, w.wave_crest[0], w.wave_crest[1]);
    out.expected[i] = kinetic * rate * p.dt;
    out.draw[i] = whitewater_random(ids[i], step, 0);
    out.count[i] = static_cast<std::uint32_t>(
        std::min(std::floor(out.expected[i] + out.draw[i]), static_cast<double>(PBF_WHITEWATER_MAX_EMIT)));
  }
  return out;
}

WhitewaterBirth whitewater_birth(const PbfParams& p, const PbfWhitewater& w, double speed, std::uint32_t id,
                                 std::uint32_t step, std::uint32_t k) {
  const double x_r = whitewater_random(id, step, 3 * k + 1), x_h = whitewater_random(id, step, 3 * k + 3);
  WhitewaterBirth b;
  b.radius = w.emit_radius * std::sqrt(x_r);
  b.along = speed * p.dt * x_h;
  b.angle = 2 * M_PI * whitewater_random(id, step, 3 * k + 2);
  b.radial_speed = w.spread * speed * std::sqrt(x_r);
  return b;
}

std::vector<WhiteParticle> advect_whitewater(const PbfParams& p, const PbfWhitewater& w,
                                             const std::vector<V3>& fluid_x, const std::vector<V3>& fluid_v,
                                             std::vector<WhiteParticle> white, const V3& box_min, const V3& box_max) {
  const double h = p.h, dt = p.dt;
  const V3 g{p.gravity[0], p.gravity[1], p.gravity[2]};
  for (WhiteParticle& d : white) {
    std::uint32_t neighbors = 0;
    double weights = 0;
    V3 fluid{0, 0, 0};
    for (std::size_t j = 0; j < fluid_x.size(); ++j) {
      const V3 r = sub(d.x, fluid_x[j]);
      if (dot(r, r) >= double(p.h2)) continue;
      const double weight = std::max(1 - len(r) / h, 0.0);
      ++neighbors;
      weights += weight;
      fluid = add(fluid, mul(weight, fluid_v[j]));
    }
    d.type = weights > 0 ? whitewater_type(w, neighbors) : 0;
    if (d.type == 0) {
      d.v = add(d.v, mul(dt, sub(g, mul(w.drag, d.v))));
    } else if (d.type == 2) {
      const V3 mean = mul(1 / weights, fluid);
      d.v = add(d.v, add(mul(-dt * w.buoyancy, g), mul(w.bubble_drag, sub(mean, d.v))));
    } else {
      d.v = mul(1 / weights, fluid);
    }
    d.x = add(d.x, mul(dt, d.v));
    d.age += dt;
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && d.x[a] > box_min[a] && d.x[a] < box_max[a];
    const double life = w.lifetime * (0.5 + whitewater_random(d.id, 0, 7));
    const bool dissolved = (d.type == 1 && d.age > life) || d.age > 5 * w.lifetime;
    d.alive = inside && !dissolved;
  }
  return white;
}

}  // namespace pbf::reference
