/* The solids (domain walls, colliders) as the fluid's boundary, for the solver's kernels (device only).
 * A solid stands for fluid at rest continuing the particle lattice past its surface: its density
 * and that density's gradient come from the tabulated wall sums at the signed distance to it
 * (boundary_density), its term of the XSPH sum from the same tables (solid_drag). collide keeps
 * positions out of the solids; apply_friction slows the tangential motion of particles in contact;
 * solid_adhesion pulls the fluid onto solids that it wets. */
#ifndef PBF_SOLID_BOUNDARY_H
#define PBF_SOLID_BOUNDARY_H

#include "pbf_shared.h"

/* The solids of a step: the domain box (its walls possibly animated) and the colliders where
 * they are at the step's end (poses), with the SDF colliders' grids. */
typedef struct Solids {
  float4 box_min, box_max;
  __global const PbfPose* poses;
  __global const float* sdf;
} Solids;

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
      if (b == a + 3 || d[b] >= p->h) continue;  /* nothing lies beyond two opposite walls */
      rho -= wall_pair_lookup(p, p->wall_pair_density_table, d[a], d[b]);
      g += wall_pair_lookup(p, p->wall_pair_gradient_table, d[a], d[b]) * normal[a] +
           wall_pair_lookup(p, p->wall_pair_gradient_table, d[b], d[a]) * normal[b];
    }
  }
  *gradient = g;
  return rho;
}

/* Folds a solid at distance d (unit normal n pointing into the fluid) into the running product
 * open = prod_k (1 - f_k) of the rest neighborhood NOT inside any solid, f_k = B(d_k) / rho_0
 * the fraction solid k covers, and into slope = sum_k grad(B_k) / (1 - f_k). Combining solids
 * this way (inclusion-exclusion for independent half-spaces) keeps edges and corners from being
 * counted twice. */
static inline void add_half_space(Params p, float d, float3 n, float* open, float3* slope) {
  if (d >= p->h) return;
  const float covered = wall_lookup(p, p->wall_density_table, d) * p->inv_rest_density;
  *open *= 1.0f - covered;
  *slope -= (wall_lookup(p, p->wall_gradient_table, d) / (1.0f - covered)) * n;
}

static inline float3 pose_row(__global const PbfPose* q, int r) {
  return (float3)(q->rotation[4 * r], q->rotation[4 * r + 1], q->rotation[4 * r + 2]);
}

/* World -> the collider's rest frame: R^T (x - origin) + pivot. */
static inline float3 to_rest(__global const PbfPose* q, float3 x) {
  const float3 d = x - (float3)(q->origin[0], q->origin[1], q->origin[2]);
  return pose_row(q, 0) * d.x + pose_row(q, 1) * d.y + pose_row(q, 2) * d.z +
         (float3)(q->pivot[0], q->pivot[1], q->pivot[2]);
}

/* A rest-frame direction in the world: R n. */
static inline float3 to_world_direction(__global const PbfPose* q, float3 n) {
  return (float3)(dot(pose_row(q, 0), n), dot(pose_row(q, 1), n), dot(pose_row(q, 2), n));
}

/* Velocity of the solid's material at world position x. */
static inline float3 solid_velocity(__global const PbfPose* q, float3 x) {
  const float3 w = (float3)(q->spin[0], q->spin[1], q->spin[2]);
  return (float3)(q->velocity[0], q->velocity[1], q->velocity[2]) +
         cross(w, x - (float3)(q->origin[0], q->origin[1], q->origin[2]));
}

/* Trilinear sample of an SDF collider's grid at rest-frame position x, and its gradient.
 * Beyond the grid (which reaches a kernel radius and more past the surface) the solid is far. */
static inline float sdf_distance(Params p, __constant const PbfCollider* c, __global const float* sdf, float3 x,
                                 float3* gradient) {
  const float voxel = c->a[3];
  const float3 u = (x - (float3)(c->a[0], c->a[1], c->a[2])) / voxel;
  const int nx = c->dims[0], ny = c->dims[1], nz = c->dims[2];
  if (!(u.x >= 0.0f && u.y >= 0.0f && u.z >= 0.0f && u.x <= nx - 1 && u.y <= ny - 1 && u.z <= nz - 1)) {
    *gradient = (float3)(0.0f, 1.0f, 0.0f);
    return 2.0f * p->h;
  }
  const int i = min((int)u.x, nx - 2), j = min((int)u.y, ny - 2), k = min((int)u.z, nz - 2);
  const float3 t = u - (float3)((float)i, (float)j, (float)k);
  __global const float* v = sdf + c->dims[3] + ((size_t)k * ny + j) * nx + i;
  const size_t sy = (size_t)nx, sz = (size_t)nx * ny;
  const float c000 = v[0], c100 = v[1], c010 = v[sy], c110 = v[sy + 1];
  const float c001 = v[sz], c101 = v[sz + 1], c011 = v[sz + sy], c111 = v[sz + sy + 1];
  const float x00 = mix(c000, c100, t.x), x10 = mix(c010, c110, t.x);
  const float x01 = mix(c001, c101, t.x), x11 = mix(c011, c111, t.x);
  const float y0 = mix(x00, x10, t.y), y1 = mix(x01, x11, t.y);
  const float gx = mix(mix(c100 - c000, c110 - c010, t.y), mix(c101 - c001, c111 - c011, t.y), t.z);
  const float gy = mix(x10 - x00, x11 - x01, t.z);
  const float gz = y1 - y0;
  const float3 g = (float3)(gx, gy, gz);
  const float len = length(g);
  *gradient = len > 0.0f ? g / len : (float3)(0.0f, 1.0f, 0.0f);
  return mix(y0, y1, t.z);
}

/* Signed distance from world position x to collider c (negative inside) and the world unit
 * normal pointing out of it. */
static inline float collider_distance(Params p, const Solids* s, uint c, float3 x, float3* normal) {
  __constant const PbfCollider* col = &p->colliders[c];
  __global const PbfPose* q = s->poses + c;
  const float3 y = to_rest(q, x);
  const float3 a = (float3)(col->a[0], col->a[1], col->a[2]);
  float3 n;
  float dist;
  if (col->type == PBF_COLLIDER_SPHERE) {
    const float3 r = y - a;
    const float len = length(r);
    dist = len - col->b[0];
    n = len > 0.0f ? r / len : (float3)(0, 1, 0);
  } else if (col->type == PBF_COLLIDER_BOX) {
    const float3 extent = (float3)(col->b[0], col->b[1], col->b[2]);
    const float3 r = y - a, outside = fabs(r) - extent;
    const float3 beyond = fmax(outside, 0.0f);
    const float out_len = length(beyond);
    if (out_len > 0.0f) {
      dist = out_len;
      n = copysign(beyond, r) / out_len;
    } else {  /* inside: the nearest face */
      const float m = fmax(outside.x, fmax(outside.y, outside.z));
      dist = m;
      n = m == outside.x ? (float3)(copysign(1.0f, r.x), 0, 0)
        : m == outside.y ? (float3)(0, copysign(1.0f, r.y), 0) : (float3)(0, 0, copysign(1.0f, r.z));
    }
  } else {
    dist = sdf_distance(p, col, s->sdf, y, &n);
  }
  *normal = to_world_direction(q, n);
  return dist;
}

/* Density the solids (domain walls at box_min/box_max, colliders) add at x, and its gradient:
 * the walls exactly as a rest lattice (domain_wall_density), colliders folded in as independent
 * half-spaces. */
static inline float boundary_density(Params p, const Solids* s, float3 x, float3* gradient) {
  float3 wall_gradient;
  const float walls = domain_wall_density(p, x, s->box_min, s->box_max, &wall_gradient);
  float open = 1.0f;
  float3 slope = (float3)(0.0f);
  for (uint c = 0; c < p->num_colliders; ++c) {
    float3 away;
    const float dist = collider_distance(p, s, c, x, &away);
    if (dist <= 0.0f) continue; /* inside: the collision step projects it out */
    add_half_space(p, dist, away, &open, &slope);
  }
  /* with W = 1 - walls / rho_0: density = rho_0 (1 - W open), gradient = open grad(walls) + W open slope */
  const float w = 1.0f - walls * p->inv_rest_density;
  *gradient = open * wall_gradient + (w * open) * slope;
  return p->rest_density * (1.0f - w * open);
}

/* The solids' term of the XSPH sum for a particle at x moving at v, as the fluid at rest they
 * stand for, moving with them: sum_k (rho_k / rho_0) (v_k - v), rho_k / rho_0 the fraction of the
 * rest neighborhood solid k covers. A free-slip collider drags only across its surface. */
static inline float3 solid_drag(Params p, const Solids* s, float3 x, float3 v) {
  float3 unused;
  const float walls = domain_wall_density(p, x, s->box_min, s->box_max, &unused) * p->inv_rest_density;
  float3 drag = -walls * v;
  for (uint c = 0; c < p->num_colliders; ++c) {
    float3 n;
    const float dist = collider_distance(p, s, c, x, &n);
    if (dist >= p->h) continue;
    const float covered = wall_lookup(p, p->wall_density_table, fmax(dist, 0.0f)) * p->inv_rest_density;
    const float3 relative = solid_velocity(s->poses + c, x) - v;
    drag += covered * (p->colliders[c].no_slip ? relative : dot(relative, n) * n);
  }
  return drag;
}

/* Friction of particles in contact with a collider (within the contact margin and a little): the
 * velocity relative to the solid loses `friction` of its tangential part per 1/60 s of contact,
 * the same at any time step. */
static inline float3 apply_friction(Params p, const Solids* s, float3 x, float3 v) {
  for (uint c = 0; c < p->num_colliders; ++c) {
    const float friction = p->colliders[c].friction;
    if (friction <= 0.0f) continue;
    float3 n;
    const float dist = collider_distance(p, s, c, x, &n);
    if (dist > 1.5f * p->contact_margin) continue;
    const float3 vs = solid_velocity(s->poses + c, x), relative = v - vs;
    const float3 normal_part = dot(relative, n) * n;
    const float keep = friction >= 1.0f ? 0.0f : pow(1.0f - friction, 60.0f * p->dt);
    v = vs + normal_part + keep * (relative - normal_part);
  }
  return v;
}

/* Adhesion (Akinci et al. 2013): each solid with a pull pulls a particle within h of it towards
 * itself by its coefficient times the adhesion kernel summed over the solid (adhesion_table at the
 * distance), as fluid would that wets it. Returns the acceleration. */
static inline float3 solid_adhesion(Params p, const Solids* s, float3 x) {
  float3 a = (float3)(0.0f);
  if (p->wall_adhesion > 0.0f) {
    const float lo[3] = {x.x - s->box_min.x, x.y - s->box_min.y, x.z - s->box_min.z};
    const float hi[3] = {s->box_max.x - x.x, s->box_max.y - x.y, s->box_max.z - x.z};
    float pull[3];
    for (int k = 0; k < 3; ++k)
      pull[k] = wall_lookup(p, p->adhesion_table, hi[k]) - wall_lookup(p, p->adhesion_table, lo[k]);
    a += p->wall_adhesion * (float3)(pull[0], pull[1], pull[2]);
  }
  for (uint c = 0; c < p->num_colliders; ++c) {
    const float strength = p->colliders[c].adhesion;
    if (strength <= 0.0f) continue;
    float3 n;
    const float dist = collider_distance(p, s, c, x, &n);
    if (dist < p->h) a -= (strength * wall_lookup(p, p->adhesion_table, fmax(dist, 0.0f))) * n;
  }
  return a;
}

/* Projects a position out of the colliders and into the (possibly animated) domain box, keeping
 * contact_margin (half a spacing) from every solid surface, where particles of the rest lattice
 * sit: a particle pressed onto a solid then feels the solid's full density and push. */
static inline float3 collide(Params p, const Solids* s, float3 x) {
  const float m = p->contact_margin;
  for (uint c = 0; c < p->num_colliders; ++c) {
    float3 n;
    const float dist = collider_distance(p, s, c, x, &n);
    if (dist < m) x += (m - dist) * n;
  }
  return clamp(x, s->box_min.xyz + m, s->box_max.xyz - m);
}

#endif /* PBF_SOLID_BOUNDARY_H */
