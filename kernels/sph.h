/* SPH kernels of the solver (device only), from Mueller et al. 2003: spiky for the density and
 * its gradient for the constraint's (one kernel for both, so the constraint gradient is the
 * density's own), poly6 for smoothing. */
#ifndef PBF_SPH_H
#define PBF_SPH_H

#include "pbf_shared.h"

static inline float poly6(Params p, float r2) {
  const float d = p->h2 - r2;
  return d > 0.0f ? p->poly6 * d * d * d : 0.0f;
}

/* The spiky kernel W(r) and, in *gradient, its gradient with respect to x_i, r = x_i - x_j,
 * r2 = |r|^2; 0 at and beyond h. One rsqrt gives both |r| and 1/|r|: cheaper than a sqrt and a
 * division. */
static inline float spiky_and_gradient(Params p, float3 r, float r2, float3* gradient) {
  if (r2 >= p->h2) {
    *gradient = (float3)(0.0f);
    return 0.0f;
  }
  if (r2 <= 1e-24f) {
    *gradient = (float3)(0.0f);
    return p->spiky * p->h * p->h * p->h;
  }
  const float inv_len = rsqrt(r2);
  const float d = p->h - r2 * inv_len;
  *gradient = (p->spiky_grad * d * d * inv_len) * r;
  return p->spiky * d * d * d;
}

/* spiky_and_gradient for eight pairs off the coincident case (r2 above 1e-24): W, and in
 * *gradient_over_r the factor g with grad W = g r; both 0 in lanes that are not `inside`. */
static inline float8 spiky_and_gradient8(Params p, float8 r2, int8 inside, float8* gradient_over_r) {
  const float8 inv_len = rsqrt(r2);
  const float8 d = p->h - r2 * inv_len;
  *gradient_over_r = select((float8)(0.0f), p->spiky_grad * d * d * inv_len, inside);
  return select((float8)(0.0f), p->spiky * d * d * d, inside);
}

/* The gradient alone (the compiler drops the unused value). */
static inline float3 spiky_gradient(Params p, float3 r, float r2) {
  float3 gradient;
  spiky_and_gradient(p, r, r2, &gradient);
  return gradient;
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

/* The spiky W and grad W of the pair (i, j), r = x_i - x_j, as the density constraint uses them:
 * coincident_gradient's direction where the two are (almost) on one point (their ids are read
 * only then). compute_lambda and compute_delta_p both take a pair's terms from here. */
static inline float pair_spiky(Params p, float3 r, float r2, __global const uint* ids, uint i, uint j, float3* gradient) {
  const float w = spiky_and_gradient(p, r, r2, gradient);
  if (r2 <= p->coincident_r2) *gradient = coincident_gradient(p, ids[i], ids[j]);
  return w;
}

#endif /* PBF_SPH_H */
