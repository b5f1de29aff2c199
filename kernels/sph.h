/* SPH kernels and solid boundaries shared by the solver's kernels (device only).
 * Kernels from Mueller et al. 2003: poly6 for density, spiky gradient for constraint gradients. */
#ifndef PBF_SPH_H
#define PBF_SPH_H

#include "pbf_shared.h"

typedef __constant const PbfParams* Params;

static inline float poly6(Params p, float r2) {
  const float d = p->h2 - r2;
  return d > 0.0f ? p->poly6 * d * d * d : 0.0f;
}

/* Gradient with respect to x_i of W(x_i - x_j), r = x_i - x_j, r2 = |r|^2 < h^2.
 * One rsqrt gives both |r| and 1/|r|: cheaper than a sqrt and a division. */
static inline float3 spiky_gradient(Params p, float3 r, float r2) {
  if (r2 <= 1e-24f || r2 >= p->h2) return (float3)(0.0f);
  const float inv_len = rsqrt(r2);
  const float d = p->h - r2 * inv_len;
  return (p->spiky_grad * d * d * inv_len) * r;
}

/* Two particles (almost) on one point have no direction between them, and the spiky gradient
 * vanishes: nothing would ever separate them. Give the pair a direction from their ids instead,
 * the same for every run and opposite for the two (so momentum is kept), at the kernel's
 * steepest slope. */
static inline float3 coincident_gradient(Params p, uint id_i, uint id_j) {
  const uint lo = min(id_i, id_j), hi = max(id_i, id_j);
  uint h = lo * 0x9E3779B1u ^ (hi + 0x7F4A7C15u) * 0x85EBCA77u;
  h ^= h >> 15; h *= 0x2C1B3C6Du; h ^= h >> 12;
  const float3 d = (float3)((float)(h & 1023u), (float)((h >> 10) & 1023u), (float)((h >> 20) & 1023u)) - 511.5f;
  const float sign = id_i < id_j ? 1.0f : -1.0f;
  return (sign * p->spiky_grad * p->h * p->h) * normalize(d);
}

/* Linear interpolation in a wall table at distance d (0 beyond h). */
static inline float wall_lookup(Params p, __constant const float* table, float d) {
  const float u = fmax(d, 0.0f) * (PBF_WALL_SAMPLES / p->h);
  if (u >= (float)PBF_WALL_SAMPLES) return 0.0f;
  const int k = (int)u;
  const float t = u - (float)k;
  return table[k] + t * (table[k + 1] - table[k]);
}

/* Bilinear interpolation in a wall-pair table at distances (d1, d2), both below h. */
static inline float wall_pair_lookup(Params p, __constant const float* table, float d1, float d2) {
  const float scale = PBF_WALL_PAIR_SAMPLES / p->h;
  const float u = fmin(fmax(d1, 0.0f) * scale, PBF_WALL_PAIR_SAMPLES - 1e-3f);
  const float v = fmin(fmax(d2, 0.0f) * scale, PBF_WALL_PAIR_SAMPLES - 1e-3f);
  const int i = (int)u, j = (int)v;
  const float s = u - (float)i, t = v - (float)j;
  const int row = PBF_WALL_PAIR_SAMPLES + 1;
  __constant const float* c = table + i * row + j;
  return (1.0f - s) * ((1.0f - t) * c[0] + t * c[1]) + s * ((1.0f - t) * c[row] + t * c[row + 1]);
}

/* The domain walls as fluid at rest: what lies beyond each wall, minus what lies beyond two at
 * once (edges and corners would count it twice). Returns the density; `gradient` gets its
 * gradient. The walls are axis-aligned planes at box_min / box_max. */
static inline float domain_wall_density(Params p, float3 x, float4 box_min, float4 box_max, float3* gradient) {
  const float d[6] = {x.x - box_min.x, x.y - box_min.y, x.z - box_min.z,
                      box_max.x - x.x, box_max.y - x.y, box_max.z - x.z};
  float rho = 0.0f;
  float3 g = (float3)(0.0f);
  float3 normal[6] = {(float3)(1, 0, 0), (float3)(0, 1, 0), (float3)(0, 0, 1),
                      (float3)(-1, 0, 0), (float3)(0, -1, 0), (float3)(0, 0, -1)};
  for (int a = 0; a < 6; ++a) {
    if (d[a] >= p->h) continue;
    rho += wall_lookup(p, p->wall_density_table, d[a]);
    g -= wall_lookup(p, p->wall_gradient_table, d[a]) * normal[a];
    for (int b = a + 1; b < 6; ++b) {
      if (b == a + 3 || d[b] >= p->h) continue;  /* opposite walls share nothing */
      rho -= wall_pair_lookup(p, p->wall_pair_density_table, d[a], d[b]);
      g += wall_pair_lookup(p, p->wall_pair_gradient_table, d[a], d[b]) * normal[a] +
           wall_pair_lookup(p, p->wall_pair_gradient_table, d[b], d[a]) * normal[b];
    }
  }
  *gradient = g;
  return rho;
}

/* Folds a solid at distance d (unit normal n pointing into the fluid) into the running product
 * open = prod_k (1 - f_k) of the rest neighborhood NOT inside any solid, f_k = B(d_k) / rho_0,
 * and into slope = sum_k grad(B_k) / (1 - f_k). Combining solids this way (inclusion-exclusion
 * for independent half-spaces) keeps edges and corners from being counted twice. */
static inline void add_half_space(Params p, float d, float3 n, float* open, float3* slope) {
  if (d >= p->h) return;
  const float share = wall_lookup(p, p->wall_density_table, d) * p->inv_rest_density;
  *open *= 1.0f - share;
  *slope -= (wall_lookup(p, p->wall_gradient_table, d) / (1.0f - share)) * n;
}

/* Density the solids (domain walls at box_min/box_max, colliders) add at x, and its gradient:
 * the walls exactly as a rest lattice (domain_wall_density), colliders folded in as independent
 * half-spaces. */
static inline float boundary_density(Params p, float3 x, float4 box_min, float4 box_max, float3* gradient) {
  float3 wall_gradient;
  const float walls = domain_wall_density(p, x, box_min, box_max, &wall_gradient);
  float open = 1.0f;
  float3 slope = (float3)(0.0f);
  for (uint c = 0; c < p->num_colliders; ++c) {
    __constant const PbfCollider* col = &p->colliders[c];
    const float3 a = (float3)(col->a[0], col->a[1], col->a[2]);
    float3 away;
    float dist;
    if (col->type == PBF_COLLIDER_SPHERE) {
      away = x - a;
      const float len = length(away);
      dist = len - col->b[0];
      away = len > 0.0f ? away / len : (float3)(0, 1, 0);
    } else {
      const float3 b = (float3)(col->b[0], col->b[1], col->b[2]);
      away = x - clamp(x, a, b);
      dist = length(away);
      if (dist <= 0.0f) continue; /* inside: the collision step projects it out */
      away /= dist;
    }
    add_half_space(p, dist, away, &open, &slope);
  }
  /* with W = 1 - walls / rho_0: density = rho_0 (1 - W open), gradient = open grad(walls) + W open slope */
  const float w = 1.0f - walls * p->inv_rest_density;
  *gradient = open * wall_gradient + (w * open) * slope;
  return p->rest_density * (1.0f - w * open);
}

/* Projects a position out of the colliders and into the (possibly animated) domain box, keeping
 * contact_margin (half a spacing) from every solid surface, where particles of the rest lattice
 * sit: a particle pressed onto a solid then feels the solid's full density and push. */
static inline float3 collide(Params p, float3 x, float4 box_min, float4 box_max) {
  const float m = p->contact_margin;
  for (uint c = 0; c < p->num_colliders; ++c) {
    __constant const PbfCollider* col = &p->colliders[c];
    const float3 a = (float3)(col->a[0], col->a[1], col->a[2]);
    if (col->type == PBF_COLLIDER_SPHERE) {
      const float3 r = x - a;
      const float len = length(r), reach = col->b[0] + m;
      if (len < reach) x = a + (len > 0.0f ? r / len : (float3)(0, 1, 0)) * reach;
    } else {
      const float3 lo = a - m, hi = (float3)(col->b[0], col->b[1], col->b[2]) + m;
      if (all(isgreater(x, lo)) && all(isless(x, hi))) {
        /* Leave through the nearest face. */
        const float3 to_min = x - lo, to_max = hi - x;
        float best = to_min.x;
        int face = 0;
        if (to_max.x < best) best = to_max.x, face = 1;
        if (to_min.y < best) best = to_min.y, face = 2;
        if (to_max.y < best) best = to_max.y, face = 3;
        if (to_min.z < best) best = to_min.z, face = 4;
        if (to_max.z < best) best = to_max.z, face = 5;
        if (face == 0) x.x = lo.x;
        if (face == 1) x.x = hi.x;
        if (face == 2) x.y = lo.y;
        if (face == 3) x.y = hi.y;
        if (face == 4) x.z = lo.z;
        if (face == 5) x.z = hi.z;
      }
    }
  }
  return clamp(x, box_min.xyz + m, box_max.xyz - m);
}

#endif /* PBF_SPH_H */
