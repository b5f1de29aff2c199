/* The neighbor grid, rebuilt from scratch every step by counting sort (Hoetzlein 2013):
 * count particles per cell, exclusive prefix sum (prefix_sum.cl) -> cell start table,
 * scatter, canonical order inside each cell, reorder every particle array by cell,
 * then one neighbor list per particle (Algorithm 1, line 6). */
#include "pbf_shared.h"

static inline int3 cell_of_position(Params p, float3 x) {
  const float3 rel = (x - (float3)(p->grid_origin[0], p->grid_origin[1], p->grid_origin[2])) / p->cell_size;
  const int3 c = convert_int3_rtn(rel);
  return clamp(c, (int3)(0), (int3)(p->grid_dims[0] - 1, p->grid_dims[1] - 1, p->grid_dims[2] - 1));
}

static inline uint cell_index(Params p, int3 c) {
  return (uint)c.x + (uint)p->grid_dims[0] * ((uint)c.y + (uint)p->grid_dims[1] * (uint)c.z);
}

static inline bool inside_sink(__global const PbfSink* s, float3 x) {
  if (s->type == PBF_COLLIDER_SPHERE) {
    const float3 d = x - (float3)(s->a[0], s->a[1], s->a[2]);
    return dot(d, d) < s->b[0] * s->b[0];
  }
  return x.x > s->a[0] && x.y > s->a[1] && x.z > s->a[2] && x.x < s->b[0] && x.y < s->b[1] && x.z < s->b[2];
}

static inline bool inside_any_sink(__global const PbfSink* sinks, uint num_sinks, float3 x) {
  for (uint k = 0; k < num_sinks; ++k)
    if (inside_sink(&sinks[k], x)) return true;
  return false;
}

/* cell_start[] holds counts on exit (zeroed before); the prefix sum turns them into starts.
 * A particle whose predicted position is inside a sink goes to the extra cell num_cells, past
 * every real one: cell_start[num_cells] is then the count of particles that stay, and the
 * reorder leaves the others out. */
__kernel void count_particles_per_cell(Params p, __global const float4* predicted, __global const PbfSink* sinks,
                                       uint num_sinks, __global uint* particle_cell, __global uint* cell_start) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const float3 x = predicted[i].xyz;
  const bool sunk = inside_any_sink(sinks, num_sinks, x);
  const uint c = sunk ? p->num_cells : cell_index(p, cell_of_position(p, x));
  particle_cell[i] = c;
  atomic_inc(&cell_start[c]);
}

/* Runs across MPI ranks (solver/decomposition.cpp): the grid's z layer of each particle, the
 * slabs' unit, or `grid_dims[2]` for one inside a sink (which leaves the run), into bucket[],
 * counted per layer in layer_count[] (zeroed before). scatter_particles_to_cells then groups
 * the particles by layer. */
__kernel void count_particles_per_layer(Params p, __global const float4* predicted, __global const PbfSink* sinks,
                                        uint num_sinks, __global uint* bucket, __global uint* layer_count) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const float3 x = predicted[i].xyz;
  const bool sunk = inside_any_sink(sinks, num_sinks, x);
  const uint layer = sunk ? (uint)p->grid_dims[2] : (uint)cell_of_position(p, x).z;
  bucket[i] = layer;
  atomic_inc(&layer_count[layer]);
}

/* Places particle indices into their cell's slots; the order inside a cell is arbitrary here
 * and made canonical by sort_cells_by_id. */
__kernel void scatter_particles_to_cells(Params p, __global const uint* particle_cell,
                                         __global const uint* cell_start, __global uint* cell_fill,
                                         __global uint* sorted_index) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const uint c = particle_cell[i];
  sorted_index[cell_start[c] + atomic_inc(&cell_fill[c])] = i;
}

/* Sorts each cell's slots by particle id, so the sorted order, and with it every float sum over
 * neighbors, is the same in every run. Cells hold a handful of particles: insertion sort. */
__kernel void sort_cells_by_id(Params p, __global const uint* cell_start, __global const uint* ids,
                               __global uint* sorted_index) {
  const uint c = get_global_id(0);
  if (c >= p->num_cells) return;
  const uint begin = cell_start[c], end = cell_start[c + 1];
  for (uint k = begin + 1; k < end; ++k) {
    const uint moving = sorted_index[k];
    const uint moving_id = ids[moving];
    uint slot = k;
    while (slot > begin && ids[sorted_index[slot - 1]] > moving_id) {
      sorted_index[slot] = sorted_index[slot - 1];
      --slot;
    }
    sorted_index[slot] = moving;
  }
}

/* Gathers every particle array into cell order, for memory coherence in the neighbor loops. */
__kernel void reorder_particles(Params p, __global const uint* sorted_index,
                                __global const float4* position, __global const float4* velocity,
                                __global const float4* predicted, __global const uint* ids,
                                __global float4* position_out, __global float4* velocity_out,
                                __global float4* predicted_out, __global uint* ids_out) {
  const uint i = get_global_id(0);
  if (i >= p->num_particles) return;
  const uint from = sorted_index[i];
  position_out[i] = position[from];
  velocity_out[i] = velocity[from];
  predicted_out[i] = predicted[from];
  ids_out[i] = ids[from];
}

/* Neighbor list of each particle within the kernel radius, in canonical order (cells z, y, x,
 * then cell order: rising indices), encoded as pbf_shared.h's neighbor_walk reads it and laid
 * out by the strides in PbfParams. Lists longer than max_neighbors slots are truncated and
 * counted. */
__kernel void find_neighbors(Params p, __global const uint* cell_start, __global const float4* predicted,
                             __global uint2* neighbor_header, __global ushort* neighbors,
                             __global PbfCounters* counters) {
  const uint i = get_global_id(0);
  const uint n = p->num_particles;
  if (i >= n) return;
  const float3 xi = predicted[i].xyz;
  const int3 c = cell_of_position(p, xi);
  const int x_lo = max(c.x - 1, 0), x_hi = min(c.x + 1, p->grid_dims[0] - 1);
  const int y_lo = max(c.y - 1, 0), z_lo = max(c.z - 1, 0);
  /* Steps count from just before the first row's first particle, so the first is small too
   * (wrapping at 0: the step to particle 0 is still 1). */
  const uint before_first = cell_start[cell_index(p, (int3)(x_lo, y_lo, z_lo))] - 1u;
  uint slots = 0, found = 0, last = before_first;
  bool overflow = false;
  for (int z = z_lo; z <= min(c.z + 1, p->grid_dims[2] - 1); ++z) {
    for (int y = y_lo; y <= min(c.y + 1, p->grid_dims[1] - 1); ++y) {
      /* The cells x_lo..x_hi of one row are contiguous in sorted order: one range. */
      const uint begin = cell_start[cell_index(p, (int3)(x_lo, y, z))];
      const uint end = cell_start[cell_index(p, (int3)(x_hi, y, z)) + 1];
      for (uint j = begin; j < end; ++j) {
        if (j == i) continue;
        const float3 r = xi - predicted[j].xyz;
        if (dot(r, r) >= p->h2) continue;
        const uint step = j - last;
        if (step < 0x10000u) {
          if (slots >= p->max_neighbors) {
            overflow = true;
            continue;
          }
          neighbors[neighbor_slot(p, i, slots++)] = (ushort)step;
        } else {
          if (slots + 3u > p->max_neighbors) {
            overflow = true;
            continue;
          }
          neighbors[neighbor_slot(p, i, slots)] = 0;
          neighbors[neighbor_slot(p, i, slots + 1u)] = (ushort)(step >> 16);
          neighbors[neighbor_slot(p, i, slots + 2u)] = (ushort)(step & 0xFFFFu);
          slots += 3u;
        }
        ++found;
        last = j;
      }
    }
  }
  neighbor_header[i] = (uint2)(slots | found << 16, before_first);
  if (overflow) atomic_inc(&counters->neighbor_overflow);
}
