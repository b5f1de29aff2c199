/* Emitters and sinks: the particle count changes on the device, without a host round trip.
 * The live count is PbfParams.num_particles itself: every kernel already stops there. The host
 * copies a new count into the params buffer (clEnqueueCopyBuffer, on the device) after an
 * injection (set_live_count) and after a grid build that removed particles (cell_start[num_cells]).
 * Kernels are launched over the host's upper bound of the count and return past the live one. */
#include "pbf_shared.h"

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

