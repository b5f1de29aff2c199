/* The PBF step's kernels (Macklin & Mueller 2013, Algorithm 1), one per loop, in the order the step
 * launches them: predict positions; [the neighbor grid: grid.cl]; density and lambda; delta p with
 * s_corr; apply delta p with collisions, plain or Chebyshev-accelerated; velocity update and commit;
 * vorticity confinement; XSPH viscosity. Last, the reduction the host reads to end the solve.
 * Arrays are in cell order (grid.cl); neighbor lists are laid out as PbfParams' strides say
 * (neighbor_walk, neighbor_slot). box_min / box_max are the domain walls at the end of this step (one may be
 * animated); the solids' terms are in solid_boundary.h, the SPH kernels in sph.h. */
#include "sph.h"
#include "solid_boundary.h"

/* x^n for a small integer n by multiplication: pow and pown are library calls that keep the
 * neighbor loop from vectorising on CPUs. */
static inline float power(float x, int n) {
  float result = 1.0f;
  for (int k = 0; k < n; ++k) result *= x;
  return result;
}

/* s_corr = -k ((W(r) - W(s)) / (W(dq) - W(s)))^n for pairs closer than the rest spacing s:
 * the paper's form, shifted so that the rest lattice feels no artificial pressure (unshifted,
 * it pushes the free surface of a pool at rest upward every iteration). */
static inline float artificial_pressure(Params p, float r2) {
  return -p->scorr_k * power(fmax(poly6(p, r2) - p->scorr_w_rest, 0.0f) * p->scorr_inv_w_dq, p->scorr_n);
}

/* The same for eight pairs; lanes at or beyond h come out as anything (their gradient is 0). */
static inline float8 artificial_pressure8(Params p, float8 r2) {
  const float8 d = p->h2 - r2;
  const float8 base = fmax(p->poly6 * d * d * d - p->scorr_w_rest, 0.0f) * p->scorr_inv_w_dq;
  float8 result = 1.0f;
  for (int k = 0; k < p->scorr_n; ++k) result *= base;
  return -p->scorr_k * result;
}

/* The inverse mass of a neighbor standing x / kappa higher than the particle (mass_scaling_rate),
 * relative to the particle's own: exp(x) as its (2, 2) Pade approximant, within 0.1% of it for
 * |x| < 1.4 (neighbors within h = 2 s at kappa = ln 2 / s), far cheaper, and exactly
 * 1 / mass_scaling_weight(-x), so the pair's two ratios stay each other's inverse. 1 where kappa = 0. */
static inline float mass_scaling_weight(float x) {
  const float x2 = x * x;
  return (12.0f + 6.0f * x + x2) / (12.0f - 6.0f * x + x2);
}

/* The same for eight pairs. */
static inline float8 mass_scaling_weight8(float8 x) {
  const float8 x2 = x * x;
  return (12.0f + 6.0f * x + x2) / (12.0f - 6.0f * x + x2);
}

/* The vectors r = x_i - x_j of a chunk's pairs, one coordinate a vector, their squared lengths, the
 * lanes that hold a neighbor within h (`inside`), and those of them on (almost) one point with i
 * (`coincident`: their direction comes from ids, lane by lane). compute_lambda and compute_delta_p
 * take their pairs from here. */
typedef struct {
  float8 x, y, z, r2;
  int8 inside, coincident;
} ChunkPairs;

static inline ChunkPairs chunk_pairs(Params p, __global const float4* position, const NeighborChunk* chunk, float3 xi) {
  ChunkPairs pairs;
  gather_positions(position, chunk, &pairs.x, &pairs.y, &pairs.z);
  pairs.x = xi.x - pairs.x;
  pairs.y = xi.y - pairs.y;
  pairs.z = xi.z - pairs.z;
  pairs.r2 = pairs.x * pairs.x + pairs.y * pairs.y + pairs.z * pairs.z;
  pairs.inside = chunk->valid & (pairs.r2 < p->h2);
  pairs.coincident = pairs.inside & (pairs.r2 <= p->coincident_r2);
  return pairs;
}

/* Lines 1-4: apply forces, predict positions, and keep the prediction out of the solids. */
__kernel void predict_positions(Params p, __global const float4* position, __global float4* velocity,
                                __global float4* predicted, float4 box_min, float4 box_max,
                                __global const PbfPose* poses, __global const float* sdf) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const Solids solids = {box_min, box_max, poses, sdf};
  const float3 g = (float3)(p->gravity[0], p->gravity[1], p->gravity[2]);
  const float3 v = velocity[i].xyz + p->dt * g;
  velocity[i] = (float4)(v, 0.0f);
  predicted[i] = (float4)(collide(p, &solids, position[i].xyz + p->dt * v), 0.0f);
}

/* Lines 9-11: density and the constraint's Lagrange multiplier
 * lambda_i = -w C_i / ((1 + d C_i) (sum_k |grad_k C_i|^2 + epsilon)), C_i = max(rho_i / rho_0 - 1, 0),
 * each neighbor's |grad_k C_i|^2 weighted by its inverse mass relative to i's (1 unscaled).
 * - Density by the spiky kernel, whose gradient the constraint uses: corrections then lie along
 *   the density's gradient, and a converged solve moves no particle sideways.
 * - Unilateral: only compression is resolved, so the free surface does not pull particles into
 *   clumps; artificial pressure (s_corr) handles what is left of tensile instability.
 * - w (jacobi_weight, about 0.7) damps the Jacobi step, whose operator has eigenvalues up to 2.8
 *   on the rest lattice: undamped, those error modes change by 1 - 2.8 = -1.8 per iteration.
 * - d (compression_damping) damps by 1 / (1 + d C) more where the fluid is compressed, whose modes
 *   are faster still (neighbors closer, and more of them): d = 1 for a fixed count, which leaves
 *   a deep pool 5-10% compressed; d = 0 for the auto solve, which keeps C under 1%.
 * - Mass scaling (mass_scaling_rate kappa; Macklin et al. 2014, "Unified particle physics", stacking):
 *   a fixed count too small to carry a deep fluid's weight up from the floor (mass_scaling_load) scales
 *   inverse masses by exp(kappa height), and compute_delta_p gives i the inverse ratio of j's
 *   multiplier: a correction lifts the particle above instead of pushing down the one below, so
 *   the floor's support climbs the column in a few iterations.
 * - Neighbors are taken eight at a time in float8 lanes (next_neighbor_chunk): one AVX register on
 *   CPUs, where PoCL does not vectorise across work-items whose neighbor loops differ in length.
 * - The per-pair terms (spiky gradient, s_corr) are not stored: compute_delta_p takes them from
 *   the same positions (they do not move in between) with the same pair_spiky, which costs an
 *   rsqrt a pair and spares a 16-byte store and load per neighbor slot. The solids' gradient is
 *   kept per particle. */
__kernel void compute_lambda(Params p, __global const float4* predicted, __global const uint2* neighbor_header,
                             __global const ushort* neighbors, __global const uint* ids, __global float* density,
                             __global float* lambda, __global float4* boundary_gradient,
                             float4 box_min, float4 box_max, __global const PbfPose* poses,
                             __global const float* sdf) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const Solids solids = {box_min, box_max, poses, sdf};
  const float3 xi = predicted[i].xyz;
  const float grad_scale = p->mass * p->inv_rest_density;
  const float3 up = (float3)(p->up[0], p->up[1], p->up[2]);
  const float kappa = p->mass_scaling_rate;
  float rho = p->mass * p->spiky * p->h * p->h * p->h;  /* the particle itself: W(0) = spiky h^3 */
  float3 grad_i = (float3)(0.0f);
  float sum_grad2 = 0.0f;
  /* Eight neighbors a pass, one per float8 lane (next_neighbor_chunk); the lanes' sums are added at the end. */
  float8 rho8 = 0.0f, grad_x8 = 0.0f, grad_y8 = 0.0f, grad_z8 = 0.0f, sum_grad2_8 = 0.0f;
  NeighborWalk walk = neighbor_walk(neighbor_header, i);
  NeighborChunk chunk;
  while (next_neighbor_chunk(p, neighbors, i, &walk, &chunk)) {
    const ChunkPairs pairs = chunk_pairs(p, predicted, &chunk, xi);
    const float8 rx = pairs.x, ry = pairs.y, rz = pairs.z, r2 = pairs.r2;
    int8 inside = pairs.inside;
    const int8 coincident = pairs.coincident;
    if (any(coincident)) {
      /* Rare: these pairs take their direction from ids (pair_spiky), one lane at a time. */
      for (uint k = 0; k < chunk.count; ++k) {
        const uint j = chunk.j[k];
        const float3 r = xi - predicted[j].xyz;
        const float r2_k = dot(r, r);
        if (r2_k > p->coincident_r2) continue;
        float3 gradient;
        rho += p->mass * pair_spiky(p, r, r2_k, ids, i, j, &gradient);
        const float3 grad_j = grad_scale * gradient;
        grad_i += grad_j;
        sum_grad2 += (kappa != 0.0f ? mass_scaling_weight(kappa * dot(up, -r)) : 1.0f) * dot(grad_j, grad_j);
      }
      inside &= ~coincident;
    }
    float8 gradient_over_r;
    const float8 w = spiky_and_gradient8(p, r2, inside, &gradient_over_r);
    rho8 += p->mass * w;
    const float8 g = grad_scale * gradient_over_r;  /* grad_j = g r */
    grad_x8 += g * rx;
    grad_y8 += g * ry;
    grad_z8 += g * rz;
    float8 grad2 = g * g * r2;
    /* j's inverse mass relative to i's: j stands dot(up, -r) higher */
    if (kappa != 0.0f) grad2 *= mass_scaling_weight8(-kappa * (up.x * rx + up.y * ry + up.z * rz));
    sum_grad2_8 += grad2;
  }
  rho += lane_sum(rho8);
  grad_i += (float3)(lane_sum(grad_x8), lane_sum(grad_y8), lane_sum(grad_z8));
  sum_grad2 += lane_sum(sum_grad2_8);
  float3 wall_gradient;
  rho += boundary_density(p, &solids, xi, &wall_gradient);
  boundary_gradient[i] = (float4)(wall_gradient, 0.0f);
  grad_i += p->inv_rest_density * wall_gradient;
  density[i] = rho;
  const float c = fmax(rho * p->inv_rest_density - 1.0f, 0.0f);
  lambda[i] = -p->jacobi_weight * c / ((1.0f + p->compression_damping * c) * (sum_grad2 + dot(grad_i, grad_i) + p->relaxation));
}

/* Lines 12-13: position correction with the artificial-pressure term,
 * dp_i = (m / rho_0) sum_j (lambda_i + a_ij lambda_j + s_corr) grad W_ij (a_ij: i's inverse mass
 * relative to j's, 1 unless mass scaling is on; see compute_lambda), plus the solids' term
 * (they carry no constraint of their own, so only lambda_i acts through them).
 * A correction is limited to half a kernel radius per iteration: with large time steps a
 * particle squeezed between fluid and a solid can get a lambda whose full step would throw it
 * across the domain; the limit leaves ordinary corrections untouched. */
__kernel void compute_delta_p(Params p, __global const float4* predicted, __global const uint2* neighbor_header, __global const ushort* neighbors,
                              __global const uint* ids, __global const float4* boundary_gradient,
                              __global const float* lambda, __global float4* delta) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const float lambda_i = lambda[i];
  float3 dp = (float3)(0.0f);
  const float3 up = (float3)(p->up[0], p->up[1], p->up[2]);
  const float3 xi = predicted[i].xyz;
  const float kappa = p->mass_scaling_rate;
  float8 dp_x8 = 0.0f, dp_y8 = 0.0f, dp_z8 = 0.0f;
  NeighborWalk walk = neighbor_walk(neighbor_header, i);
  NeighborChunk chunk;
  while (next_neighbor_chunk(p, neighbors, i, &walk, &chunk)) {
    /* The pair's terms as compute_lambda had them, from the same positions. */
    const ChunkPairs pairs = chunk_pairs(p, predicted, &chunk, xi);
    const float8 rx = pairs.x, ry = pairs.y, rz = pairs.z, r2 = pairs.r2;
    int8 inside = pairs.inside;
    const int8 coincident = pairs.coincident;
    if (any(coincident)) {
      for (uint k = 0; k < chunk.count; ++k) {
        const uint j = chunk.j[k];
        const float3 r = xi - predicted[j].xyz;
        const float r2_k = dot(r, r);
        if (r2_k > p->coincident_r2) continue;
        float3 gradient;
        pair_spiky(p, r, r2_k, ids, i, j, &gradient);
        const float ratio = kappa != 0.0f ? mass_scaling_weight(kappa * dot(up, r)) : 1.0f;
        dp += (lambda_i + ratio * lambda[j] + artificial_pressure(p, r2_k)) * gradient;
      }
      inside &= ~coincident;
    }
    float8 gradient_over_r;
    spiky_and_gradient8(p, r2, inside, &gradient_over_r);
    float8 ratio = 1.0f;
    if (kappa != 0.0f) ratio = mass_scaling_weight8(kappa * (up.x * rx + up.y * ry + up.z * rz));
    const float8 lambda_j = gather_float(lambda, &chunk);
    const float8 coefficient = (lambda_i + ratio * lambda_j + artificial_pressure8(p, r2)) * gradient_over_r;
    dp_x8 += coefficient * rx;
    dp_y8 += coefficient * ry;
    dp_z8 += coefficient * rz;
  }
  dp += (float3)(lane_sum(dp_x8), lane_sum(dp_y8), lane_sum(dp_z8));
  dp = p->mass * p->inv_rest_density * dp + lambda_i * p->inv_rest_density * boundary_gradient[i].xyz;
  const float limit = 0.5f * p->h, len = length(dp);
  if (len > limit) dp *= limit / len;
  delta[i] = (float4)(dp, 0.0f);
}

/* Lines 14, 16-18: apply the correction, then collision detection and response. */
__kernel void apply_delta_p(Params p, __global float4* predicted, __global const float4* delta,
                            float4 box_min, float4 box_max, __global const PbfPose* poses, __global const float* sdf) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const Solids solids = {box_min, box_max, poses, sdf};
  predicted[i] = (float4)(collide(p, &solids, predicted[i].xyz + delta[i].xyz), 0.0f);
}

/* Lines 14, 16-18 with Chebyshev semi-iterative acceleration of the Jacobi solve (Wang 2015,
 * "A Chebyshev semi-iterative approach for accelerating projective and position-based dynamics"):
 * x_{k+1} = x_{k-1} + omega_{k+1} (x_k + dp_k - x_{k-1}). `previous` holds x_{k-1} and gets x_k. */
__kernel void apply_delta_p_accelerated(Params p, __global float4* predicted, __global const float4* delta,
                                        __global float4* previous, float omega, float4 box_min, float4 box_max,
                                        __global const PbfPose* poses, __global const float* sdf) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const Solids solids = {box_min, box_max, poses, sdf};
  const float3 x = predicted[i].xyz, x_old = previous[i].xyz;
  previous[i] = (float4)(x, 0.0f);
  predicted[i] = (float4)(collide(p, &solids, x_old + omega * (x + delta[i].xyz - x_old)), 0.0f);
}

/* Lines 21 and 23: velocity from the position change, then commit the position
 * (vorticity and viscosity need only the committed positions). */
__kernel void update_velocity(Params p, __global float4* position, __global const float4* predicted,
                              __global float4* velocity) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const float3 x_new = predicted[i].xyz;
  velocity[i] = (float4)((x_new - position[i].xyz) * p->inv_dt, 0.0f);
  position[i] = (float4)(x_new, 0.0f);
}

/* Line 22, first half: vorticity omega_i = sum_j (m / rho_j) (v_j - v_i) x grad_j W_ij. */
__kernel void compute_vorticity(Params p, __global const float4* position, __global const float4* velocity,
                                __global const uint2* neighbor_header, __global const ushort* neighbors,
                                __global const float* density, __global float4* vorticity) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const float3 xi = position[i].xyz, vi = velocity[i].xyz;
  float3 omega = (float3)(0.0f);
  NeighborWalk walk = neighbor_walk(neighbor_header, i);
  while (next_neighbor(p, neighbors, i, &walk)) {
    const uint j = walk.j;
    const float3 r = xi - position[j].xyz;
    const float r2 = dot(r, r);
    if (r2 >= p->h2) continue;
    /* grad_j W(x_i - x_j) = -grad_i W */
    omega += (p->mass / density[j]) * cross(velocity[j].xyz - vi, -spiky_gradient(p, r, r2));
  }
  vorticity[i] = (float4)(omega, 0.0f);
}

/* Line 22, second half: vorticity confinement f = epsilon (N x omega), N = eta / |eta|,
 * eta = grad |omega|, and XSPH viscosity v_i += c sum_j (m / rho_j) (v_j - v_i) W_ij, the
 * solids taking part as the fluid at rest they stand for, moving with them (solid_drag), so water
 * drags along walls and the floor as on any still water and is carried by a moving paddle;
 * then friction against colliders in contact.
 * Reads velocity, writes velocity_out (Jacobi style: every particle sees the same old field). */
__kernel void apply_vorticity_and_viscosity(Params p, __global const float4* position,
                                            __global const float4* velocity, __global const float4* vorticity,
                                            __global const uint2* neighbor_header, __global const ushort* neighbors,
                                            __global const float* density, __global float4* velocity_out,
                                            float4 box_min, float4 box_max, __global const PbfPose* poses,
                                            __global const float* sdf) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const Solids solids = {box_min, box_max, poses, sdf};
  const float3 xi = position[i].xyz, vi = velocity[i].xyz;
  const float3 omega_i = vorticity[i].xyz;
  const float omega_len_i = length(omega_i);
  float3 eta = (float3)(0.0f);
  float3 smoothing = (float3)(0.0f);
  NeighborWalk walk = neighbor_walk(neighbor_header, i);
  while (next_neighbor(p, neighbors, i, &walk)) {
    const uint j = walk.j;
    const float3 r = xi - position[j].xyz;
    const float r2 = dot(r, r);
    if (r2 >= p->h2) continue;
    const float volume_j = p->mass / density[j];
    if (p->vorticity > 0.0f)
      eta += volume_j * (length(vorticity[j].xyz) - omega_len_i) * spiky_gradient(p, r, r2);
    smoothing += volume_j * (velocity[j].xyz - vi) * poly6(p, r2);
  }
  smoothing += solid_drag(p, &solids, xi, vi);
  float3 v = vi + p->viscosity * smoothing;
  const float eta_len = length(eta);
  if (p->vorticity > 0.0f && eta_len > 1e-9f) v += p->dt * p->vorticity * cross(eta / eta_len, omega_i);
  velocity_out[i] = (float4)(apply_friction(p, &solids, xi, v), 0.0f);
}

/* The solve's error and the flow's top speed, as per work-group partials the host finishes:
 * the sum of compression max(rho / rho_0 - 1, 0) in fixed point (PBF_COMPRESSION_SCALE units,
 * an integer: integer sums are exact, so the total is the same whatever the order or the split
 * of the particles over work-groups and MPI ranks), the max speed^2 and the largest
 * compression. partial[g] = (sum, 0, speed^2 bits, peak bits). The auto solve reads them after
 * compute_lambda to decide whether to stop, and the top speed picks the next frame's substeps
 * (CFL). The work-group size must be a power of two, at most 256 (the sum's bound). */
__kernel void reduce_solver_error(Params p, __global const float* density, __global const float4* velocity,
                                  __global uint4* partial, __local uint* sums, __local float2* maxima) {
  const uint i = get_global_id(0), l = get_local_id(0);
  uint sum = 0;
  float2 top = (float2)(0.0f);
  if (i < p->num_particles) {
    const float compression = fmin(fmax(density[i] * p->inv_rest_density - 1.0f, 0.0f), PBF_MAX_COMPRESSION);
    sum = (uint)(compression * PBF_COMPRESSION_SCALE + 0.5f);  /* rounded: a plain cast truncates */
    const float3 v = velocity[i].xyz;
    top = (float2)(dot(v, v), compression);
  }
  sums[l] = sum;
  maxima[l] = top;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint half_size = get_local_size(0) / 2; half_size > 0; half_size /= 2) {
    if (l < half_size) {
      sums[l] += sums[l + half_size];
      maxima[l] = fmax(maxima[l], maxima[l + half_size]);
    }
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  if (l == 0) partial[get_group_id(0)] = (uint4)(sums[0], 0u, as_uint(maxima[0].x), as_uint(maxima[0].y));
}
