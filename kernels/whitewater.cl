/* Whitewater: spray, foam and bubbles (Ihmsen, Akinci, Gissler & Teschner 2012, "Unified spray,
 * foam and bubbles for particle-based fluids"). Diffuse particles that the fluid emits where it
 * traps air, breaks at a crest or moves fast, advected through the fluid without acting on it.
 * Runs after each step (velocity final, positions committed) where whitewater.enabled is set.
 * Per step, all on the device:
 *   1. whitewater_emission_counts: per fluid particle, the potentials and how many to emit;
 *   2. (prefix sum of the counts) emit_whitewater writes them after the live ones;
 *      finish_whitewater_emission moves the count and the next id on;
 *   3. advect_whitewater: classify by fluid neighbors, move, age; flag the ones that stay;
 *   4. (prefix sum of the flags) compact_whitewater keeps them in order; set_whitewater_count.
 * The step number and ids seed every random draw, and every sum runs in the grid's canonical
 * order, so a run is bitwise reproducible and a resumed one equals it. */
#include "pbf_shared.h"
#include "sph.h"
#include "solid_boundary.h"

typedef __constant const PbfWhitewater* Whitewater;

/* A uniform number in [0, 1) from (a, b, c): the same for the same triple in every run. */
static inline float whitewater_random(uint a, uint b, uint c) {
  uint h = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u) * 0x85EBCA77u ^ (c + 0x165667B1u) * 0xC2B2AE3Du;
  h ^= h >> 15; h *= 0x2C1B3C6Du; h ^= h >> 12; h *= 0x297A2D39u; h ^= h >> 15;
  return (float)(h >> 8) * (1.0f / 16777216.0f);
}

/* Ihmsen's clamp: 0 below lo, 1 above hi, linear between. */
static inline float potential_ramp(float value, float lo, float hi) {
  return clamp((value - lo) / (hi - lo), 0.0f, 1.0f);
}

/* Ihmsen's radially symmetric weight 1 - r / h. */
static inline float whitewater_weight(Params p, float r) { return max(1.0f - r / p->h, 0.0f); }

/* The outward unit normal from compute_surface_normals' (n, rho), which points into the fluid
 * and is long (about 1.5) at the surface, about 0 inside; 0 where it is shorter than a third of that. */
static inline float3 outward_normal(float4 n) {
  const float len = length(n.xyz);
  return len > 0.5f ? -n.xyz / len : (float3)(0.0f);
}

/* counts[i]: how many diffuse particles fluid particle i emits this step, from its potentials:
 * trapped air I_ta = sum_j |v_ij| (1 - v_ij.x_ij / |v_ij||x_ij|) W(r) (neighbors moving at each
 * other), wave crest I_wc = sum_j (1 - n_i.n_j) W(r) over the neighbors behind i's surface, where i
 * moves along its normal (v.n > 0.6 |v|), and the speed; n = ramp(speed) (k_ta ramp(I_ta) +
 * k_wc ramp(I_wc)) dt, rounded by a draw. Slots num_particles..length-1 get 0, for the scan. */
__kernel void whitewater_emission_counts(Params p, Whitewater w, __global const float4* position,
                                         __global const float4* velocity, __global const uint* ids,
                                         __global const uint2* neighbor_header, __global const ushort* neighbors,
                                         __global const float4* normal, uint step, uint slots,
                                         __global uint* counts) {
  const uint i = get_global_id(0);
  if (i >= slots) return;
  if (i >= p->num_particles) {
    counts[i] = 0;
    return;
  }
  const float3 xi = position[i].xyz, vi = velocity[i].xyz;
  const float speed = length(vi);
  const float kinetic = potential_ramp(speed, w->speed[0], w->speed[1]);
  uint emit = 0;
  if (kinetic > 0.0f) {
    const float3 ni = outward_normal(normal[i]);
    const bool crest = dot(ni, ni) > 0.0f && dot(vi, ni) >= 0.6f * speed;
    float trapped_air = 0.0f, curvature = 0.0f;
    NeighborWalk walk = neighbor_walk(neighbor_header, i);
    while (next_neighbor(p, neighbors, i, &walk)) {
      const uint j = walk.j;
      const float3 x_ij = xi - position[j].xyz;
      const float r = length(x_ij);
      if (r <= 0.0f) continue;
      const float weight = whitewater_weight(p, r);
      const float3 v_ij = vi - velocity[j].xyz;
      const float v = length(v_ij);
      if (v > 0.0f) trapped_air += v * (1.0f - dot(v_ij, x_ij) / (v * r)) * weight;
      if (crest && dot(x_ij, ni) > 0.0f) {  /* j lies behind i's surface */
        const float3 nj = outward_normal(normal[j]);
        if (dot(nj, nj) > 0.0f) curvature += (1.0f - dot(ni, nj)) * weight;
      }
    }
    const float rate = w->trapped_air[2] * potential_ramp(trapped_air, w->trapped_air[0], w->trapped_air[1]) +
                       w->wave_crest[2] * potential_ramp(curvature, w->wave_crest[0], w->wave_crest[1]);
    const float expected = kinetic * rate * p->dt;
    emit = (uint)min(floor(expected + whitewater_random(ids[i], step, 0u)), (float)PBF_WHITEWATER_MAX_EMIT);
  }
  counts[i] = emit;
}

/* Writes fluid particle i's diffuse particles (offsets: counts after its exclusive scan) after the
 * live ones: in a cylinder of radius spacing / 2 around it along its velocity, as long as a step's
 * travel, moving with it plus a spread away from the axis. Born as the fluid around it says: the
 * emitter's neighbors and the emitter itself, as advect_whitewater will count them. Those past the capacity are dropped. */
__kernel void emit_whitewater(Params p, Whitewater w, __global const float4* position, __global const float4* velocity,
                              __global const uint* ids, __global const uint2* neighbor_header,
                              __global const uint* offsets, uint step, __global const uint* state,
                              __global float4* white_position, __global float4* white_velocity,
                              __global uint* white_ids) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const uint begin = offsets[i], count = offsets[i + 1] - begin;
  if (count == 0) return;
  const float3 xi = position[i].xyz, vi = velocity[i].xyz;
  const float speed = length(vi);
  const float3 axis = speed > 0.0f ? vi / speed : (float3)(0.0f, 0.0f, 1.0f);
  const float3 helper = fabs(axis.x) < 0.9f ? (float3)(1.0f, 0.0f, 0.0f) : (float3)(0.0f, 1.0f, 0.0f);
  const float3 e1 = normalize(cross(axis, helper)), e2 = cross(axis, e1);
  const uint nb = neighbors_of(neighbor_header, i) + 1;  /* advect_whitewater counts the emitter among the fluid around */
  const float type = nb < w->spray_below ? 0.0f : nb > w->bubble_above ? 2.0f : 1.0f;
  for (uint k = 0; k < count; ++k) {
    const uint slot = state[0] + begin + k;
    if (slot >= w->capacity) return;
    const uint id = state[1] + begin + k;
    const float radius = w->emit_radius * sqrt(whitewater_random(ids[i], step, 3u * k + 1u));
    const float angle = 6.28318531f * whitewater_random(ids[i], step, 3u * k + 2u);
    const float along = speed * p->dt * whitewater_random(ids[i], step, 3u * k + 3u);
    const float3 radial = cos(angle) * e1 + sin(angle) * e2;
    white_position[slot] = (float4)(xi + radius * radial + along * axis, 0.0f);
    white_velocity[slot] = (float4)(vi + (w->spread * speed * radius / w->emit_radius) * radial, type);
    white_ids[slot] = id;
  }
}

/* state: [0] live count, [1] next id, [2] dropped at the cap (all time). */
__kernel void finish_whitewater_emission(Whitewater w, __global const uint* offsets, uint slots,
                                         __global uint* state) {
  if (get_global_id(0) != 0) return;
  const uint wanted = offsets[slots - 1], room = w->capacity - state[0];
  const uint stored = min(wanted, room);
  state[0] += stored;
  state[1] += wanted;
  state[2] += wanted - stored;
}

/* Moves each diffuse particle by what surrounds it (Ihmsen's classification by the fluid
 * neighbors within h): spray (fewer than spray_below) flies under gravity and air drag, foam
 * rides the fluid (the weighted mean of the neighbors' velocities), bubbles (more than
 * bubble_above) rise against gravity and are dragged towards the fluid's velocity. Each ages by
 * dt; foam dissolves after its lifetime (lifetime x 0.5..1.5, by id), any type after five, and
 * what leaves the domain is gone. The fluid is found through the step's grid, built on the
 * prediction, at its committed positions: a fluid particle the solve moved across a cell face
 * may be looked for one cell off (cells are h wide; the sums are smooth, the order fixed).
 * Colliders stop them: one that moved into a collider is put back on its surface (at the pose the
 * step ends with) without the velocity into it. alive[k]: 1 if it stays (0 past the count, for
 * the scan). */
__kernel void advect_whitewater(Params p, Whitewater w, __global const uint* cell_start,
                                __global const float4* position, __global const float4* velocity,
                                __global const uint* state, __global float4* white_position,
                                __global float4* white_velocity, __global const uint* white_ids, uint slots,
                                __global uint* alive, float4 box_min, float4 box_max,
                                __global const PbfPose* poses, __global const float* sdf) {
  const Solids solids = {box_min, box_max, poses, sdf};
  const uint k = get_global_id(0);
  if (k >= slots) return;
  if (k >= state[0]) {
    alive[k] = 0;
    return;
  }
  float3 x = white_position[k].xyz, v = white_velocity[k].xyz;
  float age = white_position[k].w;
  const int3 c = cell_of_position(p, x);
  uint neighbors = 0;
  float weights = 0.0f;
  float3 fluid_velocity = (float3)(0.0f);
  const int x_lo = max(c.x - 1, 0), x_hi = min(c.x + 1, p->grid_dims[0] - 1);
  for (int z = max(c.z - 1, 0); z <= min(c.z + 1, p->grid_dims[2] - 1); ++z) {
    for (int y = max(c.y - 1, 0); y <= min(c.y + 1, p->grid_dims[1] - 1); ++y) {
      const uint begin = cell_start[cell_index(p, (int3)(x_lo, y, z))];
      const uint end = cell_start[cell_index(p, (int3)(x_hi, y, z)) + 1];
      for (uint j = begin; j < end; ++j) {
        const float3 r = x - position[j].xyz;
        const float r2 = dot(r, r);
        if (r2 >= p->h2) continue;
        const float weight = whitewater_weight(p, sqrt(r2));
        ++neighbors;
        weights += weight;
        fluid_velocity += weight * velocity[j].xyz;
      }
    }
  }
  const float3 g = (float3)(p->gravity[0], p->gravity[1], p->gravity[2]);
  float type;
  if (neighbors < w->spray_below || weights <= 0.0f) {
    type = 0.0f;
    v += p->dt * (g - w->drag * v);
  } else if (neighbors > w->bubble_above) {
    type = 2.0f;
    fluid_velocity /= weights;
    v += -p->dt * w->buoyancy * g + w->bubble_drag * (fluid_velocity - v);
  } else {
    type = 1.0f;
    v = fluid_velocity / weights;
  }
  x += p->dt * v;
  /* Out of the colliders, onto their surface, losing the velocity into them (spray lands). */
  for (uint c = 0; c < p->num_colliders; ++c) {
    float3 n;
    const float dist = collider_distance(p, &solids, c, x, &n);
    if (dist < 0.0f) {
      x -= dist * n;
      v -= min(dot(v, n), 0.0f) * n;
    }
  }
  age += p->dt;
  const float life = w->lifetime * (0.5f + whitewater_random(white_ids[k], 0u, 7u));
  const bool inside = all(x > box_min.xyz) && all(x < box_max.xyz);
  const bool dissolved = (type == 1.0f && age > life) || age > 5.0f * w->lifetime;
  white_position[k] = (float4)(x, age);
  white_velocity[k] = (float4)(v, type);
  alive[k] = inside && !dissolved ? 1u : 0u;
}

/* Keeps the flagged particles, in order (offsets: alive after its exclusive scan, in place, so
 * particle k stays where offsets[k + 1] > offsets[k]). */
__kernel void compact_whitewater(__global const uint* state, __global const uint* offsets,
                                 __global const float4* white_position, __global const float4* white_velocity,
                                 __global const uint* white_ids, __global float4* position_out,
                                 __global float4* velocity_out, __global uint* ids_out) {
  const uint k = get_global_id(0);
  if (k >= state[0]) return;
  const uint to = offsets[k];
  if (offsets[k + 1] == to) return;
  position_out[to] = white_position[k];
  velocity_out[to] = white_velocity[k];
  ids_out[to] = white_ids[k];
}

__kernel void set_whitewater_count(__global const uint* offsets, uint slots, __global uint* state) {
  if (get_global_id(0) == 0) state[0] = offsets[slots - 1];
}
