#pragma once
// Scalar double-precision reference of every solver kernel, written from the paper's equations
// independently of kernels/*.cl. Used only by the tests.
#include <array>
#include <cstdint>
#include <vector>

#include "pbf_shared.h"

namespace pbf::reference {

using V3 = std::array<double, 3>;
using Neighbors = std::vector<std::vector<std::uint32_t>>;  // per particle, indices of others within h

struct Walls {
  V3 min, max;
  std::vector<PbfPose> poses;  ///< where each collider is (empty: every collider at rest)
};

/// What the kernels' constants must be, derived here from the scene's settings by brute-force
/// lattice sums, independently of solver/parameters.cpp: the tests compare the device against
/// these, so a wrong host constant (mass, wall density, s_corr scale) fails them.
struct Constants {
  double spacing = 0, h = 0, rest_density = 0;
  double mass = 0;              ///< makes the rest lattice exactly rest density
  double constraint_scale = 0;  ///< sum of |grad C|^2 over a rest particle's lattice neighbors
  double relaxation = 0;
  double fastest_jacobi_mode = 0;  ///< largest eigenvalue of the undamped Jacobi operator on the rest lattice
  double jacobi_weight = 0;        ///< 1.95 / fastest_jacobi_mode (the kernels' own weight is checked against it)
  double scorr_k = 0, scorr_dq = 0;
  int scorr_n = 0;
  double viscosity = 0, vorticity = 0, dt = 0;
};
/// relaxation <= 0: 1% of the constraint scale, the solver's documented default.
Constants make_constants(double spacing, double h, double rest_density, double scorr_k, int scorr_n, double scorr_dq,
                         double relaxation, double viscosity, double vorticity, double dt);

std::vector<std::uint32_t> exclusive_scan(const std::vector<std::uint32_t>& in);
std::uint32_t cell_index(const PbfParams& p, const V3& x);
Neighbors brute_force_neighbors(const PbfParams& p, const std::vector<V3>& x);

double poly6(double h, double r);
double spiky(double h, double r);
V3 spiky_gradient(double h, const V3& r);

/// Density a plane solid adds to a particle at distance d: the explicit sum over the lattice of
/// fluid at rest continuing beyond the surface (normal component of its spiky gradient too).
double wall_density(const Constants& c, double d, double* normal_gradient = nullptr);
/// What lies beyond two perpendicular walls at distances d1, d2; the gradient's component along
/// the first wall's normal.
double wall_pair_density(const Constants& c, double d1, double d2, double* gradient_1 = nullptr);

/// Density the walls and colliders (p.colliders) add at x and its gradient; solids combine as
/// independent half-spaces.
double boundary_density(const PbfParams& p, const Constants& c, const V3& x, const Walls& w, V3& gradient);
/// Out of colliders, inside the walls, half a spacing from every solid surface.
V3 collide(const PbfParams& p, const Constants& c, V3 x, const Walls& w);

/// A neighbor's inverse mass relative to the particle's own, `offset` (x_j - x_i) away, under the
/// fixed counts' mass scaling (PbfParams::mass_scaling_rate; 1 where it is 0).
double mass_scaling_weight(const PbfParams& p, const V3& offset);

void density_and_lambda(const PbfParams& p, const Constants& c, const std::vector<V3>& x, const Neighbors& nb,
                        const Walls& w, std::vector<double>& density, std::vector<double>& lambda);
std::vector<V3> delta_p(const PbfParams& p, const Constants& c, const std::vector<V3>& x, const Neighbors& nb,
                        const std::vector<double>& lambda, const Walls& w);
std::vector<V3> vorticity(const Constants& c, const std::vector<V3>& x, const std::vector<V3>& v, const Neighbors& nb,
                          const std::vector<double>& density);
/// Vorticity confinement and XSPH, the solids (walls, colliders) taking part as fluid at rest.
std::vector<V3> vorticity_and_viscosity(const PbfParams& p, const Constants& c, const std::vector<V3>& x,
                                        const std::vector<V3>& v, const std::vector<V3>& omega, const Neighbors& nb,
                                        const std::vector<double>& density, const Walls& w);

/// Akinci et al. 2013's surface tension from sigma (N/m), derived here from the paper's kernels by
/// midpoint sums: the pair-force gamma, and the adhesion pull (m/s^2 per unit of its half-space
/// sum) of a solid whose adhesion is 1.
struct SurfaceTension {
  double gamma = 0;      ///< the cohesion's, at a quarter of sigma's work of cohesion
  double curvature = 0;  ///< the curvature term's coefficient (not derived here: the caller sets it)
  double pull_per_adhesion = 0;
};
SurfaceTension surface_tension_constants(const Constants& c, double sigma);
/// The pressure Akinci's curvature term (coefficient `curvature`, K_ij from the densities) builds
/// at the centre of a sphere of particles on the lattice (cell centres within `radius`): each
/// particle's inward push M a spread over its shell 4 pi r^2, summed; pairs at exactly h count
/// half. Laplace's is 2 sigma / R.
double curvature_pressure_in_sphere(const Constants& c, double curvature, double radius);
/// n_i = h sum_j (m / rho_0) grad W_ij.
std::vector<V3> surface_normals(const Constants& c, const std::vector<V3>& x, const Neighbors& nb);
/// The acceleration a from cohesion and curvature between neighbors (K_ij = 2 rho_0 / (rho_i + rho_j),
/// rho with the solids' share), adhesion to the walls and to each collider with its adhesion:
/// v becomes v + dt a; returns the prediction x + dt^2 a, kept out of the solids.
std::vector<V3> surface_tension(const PbfParams& p, const Constants& c, const SurfaceTension& t,
                                const std::vector<V3>& x, std::vector<V3>& v, const Neighbors& nb,
                                const std::vector<double>& density, const Walls& w, double wall_adhesion,
                                const std::vector<double>& collider_adhesion);

/// Whitewater (Ihmsen, Akinci, Gissler & Teschner 2012, "Unified spray, foam and bubbles for
/// particle-based fluids"), from the paper's formulas as kernels/whitewater.cl's comments state them.
///
/// The kernels' draw: a uniform number in [0, 1) from (a, b, c), the top 24 bits of an integer hash.
/// Its constants are the one thing taken from the kernel (a draw cannot be derived): uint32 arithmetic,
/// bit for bit the device's, exact in double.
double whitewater_random(std::uint32_t a, std::uint32_t b, std::uint32_t c);
/// Ihmsen's clamp Phi(I, lo, hi) = (min(I, hi) - min(I, lo)) / (hi - lo).
double whitewater_ramp(double value, double lo, double hi);
/// 0 spray (fewer than spray_below fluid neighbors), 2 bubble (more than bubble_above), else 1 foam.
int whitewater_type(const PbfWhitewater& w, std::uint32_t fluid_neighbors);

/// Per fluid particle: the speed potential ramp(|v|), the trapped-air potential
/// I_ta = sum_j |v_ij| (1 - v^_ij . x^_ij) (1 - |x_ij| / h), the wave-crest potential
/// I_wc = sum_j (1 - n^_i . n^_j) (1 - |x_ij| / h) over the j with x_ji . n^_i < 0, only where
/// v^_i . n^_i >= 0.6 (n^: the outward unit normal, -n / |n| of surface_normals' n where |n| > 0.5,
/// none elsewhere); expected = ramp(speed) (k_ta ramp(I_ta) + k_wc ramp(I_wc)) dt and
/// count = min(floor(expected + draw(id, step, 0)), PBF_WHITEWATER_MAX_EMIT).
struct WhitewaterEmission {
  std::vector<double> speed_potential, trapped_air, wave_crest, expected, draw;
  std::vector<std::uint32_t> count;
};
/// `normal`: surface_normals' n (pointing into the fluid).
WhitewaterEmission whitewater_emission(const PbfParams& p, const PbfWhitewater& w, const std::vector<V3>& x,
                                       const std::vector<V3>& v, const std::vector<std::uint32_t>& ids,
                                       const Neighbors& nb, const std::vector<V3>& normal, std::uint32_t step);

/// Diffuse particle k of emitter `id` at `step`: the paper's cylinder coordinates, distance from
/// the axis emit_radius sqrt(X_r) and along it |v| dt X_h, X_r = draw(id, step, 3k + 1),
/// X_h = draw(id, step, 3k + 3), around it 2 pi X_theta, X_theta = draw(id, step, 3k + 2) (from a
/// direction of the kernel's choosing); its velocity's radial part spread |v| sqrt(X_r).
struct WhitewaterBirth {
  double radius = 0, along = 0, angle = 0, radial_speed = 0;
};
WhitewaterBirth whitewater_birth(const PbfParams& p, const PbfWhitewater& w, double speed, std::uint32_t id,
                                 std::uint32_t step, std::uint32_t k);

/// One diffuse particle: position, velocity, age (s), id, type (0 spray, 1 foam, 2 bubble), stays.
struct WhiteParticle {
  V3 x{0, 0, 0}, v{0, 0, 0};
  double age = 0;
  std::uint32_t id = 0;
  int type = 0;
  bool alive = true;
};
/// One step: classified by the fluid particles within h (brute force over all of them; weights
/// K = 1 - r / h, v~_f = sum K v_f / sum K); spray v += dt (g - drag v), foam v = v~_f, bubbles
/// v += -dt buoyancy g + bubble_drag (v~_f - v); x += dt v; age += dt. Gone if it leaves the open box,
/// foam older than lifetime (0.5 + draw(id, 0, 7)), any type older than 5 lifetimes.
std::vector<WhiteParticle> advect_whitewater(const PbfParams& p, const PbfWhitewater& w,
                                             const std::vector<V3>& fluid_x, const std::vector<V3>& fluid_v,
                                             std::vector<WhiteParticle> white, const V3& box_min, const V3& box_max);

}  // namespace pbf::reference
