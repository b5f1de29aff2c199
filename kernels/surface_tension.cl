/* Surface tension and adhesion (Akinci, Akinci & Teschner 2013, "Versatile surface tension and
 * adhesion for SPH fluids"), as an external force on the step's prediction, after the neighbor
 * grid and before the density solve. Runs only where solver.surface_tension > 0.
 * The coefficients (PbfParams cohesion, curvature, adhesion) come from sigma in N/m
 * (libpbf/solver/surface_tension.cpp). */
#include "sph.h"
#include "solid_boundary.h"

/* Akinci's cohesion spline without its 32 / (pi h^9): attracting between h / 2 and h, repelling
 * below (so the pull does not collapse a pair), 0 beyond h. */
static inline float cohesion_spline(float r, float h) {
  if (r >= h) return 0.0f;
  const float a = (h - r) * (h - r) * (h - r) * r * r * r;
  if (2.0f * r > h) return a;
  const float h3 = h * h * h;
  return 2.0f * a - h3 * h3 * (1.0f / 64.0f);
}

/* The density rho_i at the predicted positions (the solids' share included, as compute_lambda
 * has it) and the surface normal n_i = h sum_j (m / rho_0) grad W_ij (each neighbor at its rest
 * volume: rho_j is not known yet in this pass): long at the surface, about 0 inside, pointing into
 * the fluid (towards the neighbors). Written to `normal` as (n_i, rho_i). */
__kernel void compute_surface_normals(Params p, __global const float4* predicted, __global const uint2* neighbor_header,
                                      __global const ushort* neighbors, __global float4* normal, float4 box_min,
                                      float4 box_max, __global const PbfPose* poses, __global const float* sdf) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const Solids solids = {box_min, box_max, poses, sdf};
  const float3 xi = predicted[i].xyz;
  float3 n = (float3)(0.0f);
  float rho = p->mass * p->spiky * p->h * p->h * p->h;  /* the particle itself */
  NeighborWalk walk = neighbor_walk(neighbor_header, i);
  while (next_neighbor(p, neighbors, i, &walk)) {
    const uint j = walk.j;
    const float3 r = xi - predicted[j].xyz;
    const float r2 = dot(r, r);
    float3 gradient;
    rho += p->mass * spiky_and_gradient(p, r, r2, &gradient);  /* 0 beyond h */
    n += gradient;
  }
  float3 unused;
  rho += boundary_density(p, &solids, xi, &unused);
  normal[i] = (float4)((p->h * p->mass * p->inv_rest_density) * n, rho);
}

/* a_i = sum_j K_ij (-cohesion C(r) r/|r| - curvature (n_i - n_j)), K_ij = 2 rho_0 / (rho_i + rho_j)
 * (Akinci's eq. 5: the pull is stronger where the neighborhood is thinner, at the surface), plus
 * the solids' adhesion (solid_adhesion). Applied as an external force on the prediction, before
 * the density solve: v_i += dt a_i and x*_i += dt^2 a_i (into predicted_out), so the solve answers
 * the pull within the same step and the step's velocity holds no unanswered kick. */
__kernel void apply_surface_tension(Params p, __global const float4* predicted, __global const uint2* neighbor_header,
                                    __global const ushort* neighbors, __global const float4* normal,
                                    __global float4* velocity, __global float4* predicted_out, float4 box_min,
                                    float4 box_max, __global const PbfPose* poses, __global const float* sdf) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const Solids solids = {box_min, box_max, poses, sdf};
  const float3 xi = predicted[i].xyz, ni = normal[i].xyz;
  const float rho_i = normal[i].w;
  float3 a = (float3)(0.0f);
  NeighborWalk walk = neighbor_walk(neighbor_header, i);
  while (next_neighbor(p, neighbors, i, &walk)) {
    const uint j = walk.j;
    const float3 r = xi - predicted[j].xyz;
    const float r2 = dot(r, r);
    if (r2 >= p->h2) continue;
    const float4 nj = normal[j];
    float3 pair = -p->curvature * (ni - nj.xyz);
    if (r2 > 1e-12f * p->h2) {
      const float inv_len = rsqrt(r2);
      pair -= (p->cohesion * cohesion_spline(r2 * inv_len, p->h) * inv_len) * r;
    }
    a += (2.0f * p->rest_density / (rho_i + nj.w)) * pair;
  }
  a += solid_adhesion(p, &solids, xi);
  velocity[i] = (float4)(velocity[i].xyz + p->dt * a, 0.0f);
  predicted_out[i] = (float4)(collide(p, &solids, xi + (p->dt * p->dt) * a), 0.0f);
}
