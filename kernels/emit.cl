/* Emitters and sinks: the particle count changes on the device, without a host round trip.
 * The live count is PbfParams.num_particles itself: every kernel already stops there. The host
 * copies a new count into the params buffer (clEnqueueCopyBuffer, on the device) after an
 * injection (set_live_count) and after a grid build that removed particles (cell_start[num_cells]).
 * Kernels are launched over the host's upper bound of the count and return past the live one. */
#include "sph.h"

/* Writes `count` particles of an emitter's batch into the slots after the live ones (and after
 * the `offset` slots this step's earlier batches took): positions points[first_point + k] + shift,
 * the emitter's velocity, ids first_id + k. */
__kernel void emit_particles(Params p, __global const float4* points, uint first_point, uint count, uint offset,
                             float4 shift, float4 velocity, uint first_id, __global float4* position,
                             __global float4* velocities, __global uint* ids) {
  const uint k = get_global_id(0);
  if (k >= count) return;
  const uint slot = p->num_particles + offset + k;
  position[slot] = (float4)(points[first_point + k].xyz + shift.xyz, 0.0f);
  velocities[slot] = (float4)(velocity.xyz, 0.0f);
  ids[slot] = first_id + k;
}

/* live[0] = the count after this step's injections; copied into PbfParams.num_particles next. */
__kernel void set_live_count(Params p, uint added, __global uint* live) {
  if (get_global_id(0) == 0) live[0] = p->num_particles + added;
}

static inline bool inside_sink(__global const PbfSink* s, float3 x) {
  if (s->type == PBF_COLLIDER_SPHERE) {
    const float3 d = x - (float3)(s->a[0], s->a[1], s->a[2]);
    return dot(d, d) < s->b[0] * s->b[0];
  }
  return x.x > s->a[0] && x.y > s->a[1] && x.z > s->a[2] && x.x < s->b[0] && x.y < s->b[1] && x.z < s->b[2];
}

/* Flags (predicted.w = 1) each particle whose predicted position is inside a sink: the grid
 * build's count sorts flagged particles past the last cell, and the reorder leaves them out. */
__kernel void mark_sunk_particles(Params p, __global float4* predicted, __global const PbfSink* sinks,
                                  uint num_sinks) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const float3 x = predicted[i].xyz;
  for (uint k = 0; k < num_sinks; ++k)
    if (inside_sink(&sinks[k], x)) {
      predicted[i].w = 1.0f;
      return;
    }
}
