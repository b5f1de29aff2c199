/* Structs and constants shared by the host (C++) and the device (OpenCL C).
 * Both sides compile this file, so the layouts cannot drift; tests/unit/test_kernels.cpp
 * has a kernel report every offset and compares it with the host's.
 * Only 4-byte scalars and arrays of them: no float3 (16 bytes in OpenCL), bool, size_t
 * or pointers. */
#ifndef PBF_SHARED_H
#define PBF_SHARED_H

#ifdef __OPENCL_VERSION__
typedef float pbf_float;
typedef int pbf_int;
typedef uint pbf_uint;
#else
#include <stdint.h>
typedef float pbf_float;
typedef int32_t pbf_int;
typedef uint32_t pbf_uint;
#endif

#define PBF_MAX_COLLIDERS 32
#define PBF_MAX_NEIGHBORS 4096  /* neighbor lists grow up to this many slots per particle */

/* The solve's mean compression is summed in fixed point, 2^-20 a unit, each particle's
 * compression capped at 15 (far past any flow that has not diverged): a work-group of 256 sums
 * below 2^32 in 32-bit integers, and the host adds the groups in 64 bits (reduce_solver_error). */
#define PBF_COMPRESSION_SCALE 1048576.0f
#define PBF_MAX_COMPRESSION 15.0f

/* Solids' density and its gradient are tabulated against the distance to the solid, at
 * PBF_WALL_SAMPLES + 1 points over [0, h]. */
#define PBF_WALL_SAMPLES 256
/* Two walls meeting at an edge: what lies beyond both, on a grid of (PBF_WALL_PAIR_SAMPLES + 1)^2
 * distance pairs over [0, h]^2, subtracted so edges and corners are not counted twice. */
#define PBF_WALL_PAIR_SAMPLES 64

#define PBF_COLLIDER_BOX 0
#define PBF_COLLIDER_SPHERE 1
#define PBF_COLLIDER_SDF 2  /* a mesh or VDB level set, sampled into a dense signed-distance grid */

/* A solid inside the domain, in its rest frame (where the scene places it at time 0).
 * Box: a = centre, b = half extents. Sphere: a = centre, b[0] = radius.
 * SDF: a = centre of voxel (0,0,0), a[3] = voxel size; dims = voxels along x, y, z and, in
 * dims[3], the grid's first value in the solver's SDF buffer (x fastest, then y, then z). */
typedef struct PbfCollider {
  pbf_float a[4];
  pbf_float b[4];
  pbf_int dims[4];
  pbf_int type;
  pbf_float friction;  /* fraction of the tangential velocity (relative to the solid) lost per 1/60 s of contact */
  pbf_int no_slip;     /* 1: XSPH drags the fluid along with the solid; 0: only across its surface */
  pbf_float adhesion;  /* pull towards the solid, m/s^2 per unit of PbfParams.adhesion_table (0: none) */
} PbfCollider;

/* Where a collider is at the end of a step, and how fast it moves: world = R (rest - pivot) + origin,
 * the velocity of a solid point x is velocity + spin x (x - origin). Static colliders carry the
 * identity. One per collider, written by the host before each step. */
typedef struct PbfPose {
  pbf_float rotation[12];  /* rows of R, each padded to four floats */
  pbf_float origin[4];     /* world position of the pivot */
  pbf_float pivot[4];      /* the pivot in rest coordinates (the collider's centre at rest) */
  pbf_float velocity[4];   /* of the pivot, m/s */
  pbf_float spin[4];       /* angular velocity, rad/s */
} PbfPose;

/* Everything the kernels need that stays fixed for a run. Uploaded once to a __constant buffer;
 * only the (animated) domain walls change per step and travel as kernel arguments. */
typedef struct PbfParams {
  pbf_uint num_particles;
  pbf_uint max_neighbors;     /* neighbor list capacity per particle */
  /* Slot k (16 bits) of particle i's neighbor list is at i * neighbor_stride_i + k * neighbor_stride_k:
   * particle-major (stride_i = max_neighbors, stride_k = 1) keeps one work-item's list in two
   * cache lines on CPUs, neighbor-major (1, capacity) coalesces adjacent work-items on GPUs. */
  pbf_uint neighbor_stride_i;
  pbf_uint neighbor_stride_k;
  pbf_uint num_cells;
  pbf_uint num_colliders;
  pbf_int grid_dims[4];       /* cells along x, y, z (w unused) */
  pbf_float grid_origin[4];   /* world position of cell (0,0,0)'s min corner */
  pbf_float cell_size;        /* = kernel radius h */
  pbf_float h;
  pbf_float h2;
  pbf_float mass;             /* per particle: rest density / lattice kernel sum */
  pbf_float rest_density;
  pbf_float inv_rest_density;
  pbf_float poly6;            /* 315 / (64 pi h^9): smoothing weights (XSPH, s_corr) */
  pbf_float spiky;            /* 15 / (pi h^6): the density kernel, consistent with spiky_grad */
  pbf_float spiky_grad;       /* -45 / (pi h^6) */
  /* A solid is fluid at rest continuing the particle lattice beyond its surface: at distance d
   * it adds wall_density_table(d) and a gradient of magnitude wall_gradient_table(d) (spiky,
   * along the surface normal), so the rest lattice next to a wall is exactly at rest density. */
  pbf_float wall_density_table[PBF_WALL_SAMPLES + 1];
  pbf_float wall_gradient_table[PBF_WALL_SAMPLES + 1];
  /* [i][j]: beyond two perpendicular walls at distances (i, j) h / PBF_WALL_PAIR_SAMPLES: density,
   * and the gradient's component along the first wall's normal (the second's: swap i and j). */
  pbf_float wall_pair_density_table[(PBF_WALL_PAIR_SAMPLES + 1) * (PBF_WALL_PAIR_SAMPLES + 1)];
  pbf_float wall_pair_gradient_table[(PBF_WALL_PAIR_SAMPLES + 1) * (PBF_WALL_PAIR_SAMPLES + 1)];
  pbf_float relaxation;       /* epsilon of the lambda denominator, 1/m^2 */
  pbf_float jacobi_weight;    /* damping of the Jacobi step (parameters.cpp: fastest_jacobi_mode) */
  pbf_float compression_damping; /* d: lambda gets 1 / (1 + d C) more damping (fixed counts: 1, auto: 0) */
  pbf_float scorr_k;          /* artificial pressure strength, already scaled by the constraint scale */
  pbf_int scorr_n;            /* integer exponent, so s_corr raises to it by multiplication (solver.cl: power) */
  pbf_float scorr_w_rest;     /* W(s): pairs at or beyond the rest spacing get no s_corr */
  pbf_float scorr_inv_w_dq;   /* 1 / (W(dq h) - W(s)) */
  pbf_float vorticity;        /* confinement epsilon */
  pbf_float viscosity;        /* XSPH c */
  /* Surface tension (Akinci et al. 2013; kernels/surface_tension.cl), 0 where solver.surface_tension is:
   * cohesion = gamma m 32 / (pi h^9), curvature = gamma, gamma from sigma (solver/surface_tension.cpp). */
  pbf_float cohesion;
  pbf_float curvature;
  pbf_float wall_adhesion;    /* the domain walls' pull, m/s^2 per unit of adhesion_table */
  /* Akinci's adhesion kernel summed over a solid half-space at distance d: its pull along the normal,
   * at PBF_WALL_SAMPLES + 1 distances over [0, h] (dimensionless). */
  pbf_float adhesion_table[PBF_WALL_SAMPLES + 1];
  pbf_float contact_margin;   /* particles keep this distance (half a spacing) from every solid */
  pbf_float coincident_r2;    /* below this squared distance a pair's direction comes from ids */
  pbf_float dt;
  pbf_float inv_dt;
  /* kappa, 1/m: in a fixed count's solve a particle's inverse mass is scaled by exp(kappa height),
   * so a correction moves the particle above more than the one below (parameters.cpp:
   * mass_scaling_rate). Set with dt, per step; 0 where the count holds the fluid unscaled. */
  pbf_float mass_scaling_rate;
  pbf_float gravity[4];
  pbf_float up[4];            /* unit vector against gravity (0 without gravity) */
  PbfCollider colliders[PBF_MAX_COLLIDERS];
} PbfParams;

/* Sinks: volumes that remove the particles entering them (kernels/emit.cl). Box: a = min,
 * b = max. Sphere: a = centre, b[0] = radius. Types as PBF_COLLIDER_BOX / _SPHERE. */
#define PBF_MAX_SINKS 32
typedef struct PbfSink {
  pbf_float a[4];
  pbf_float b[4];
  pbf_int type;
  pbf_int pad[3];
} PbfSink;

/* Whitewater (kernels/whitewater.cl), from the scene's whitewater section (solver/whitewater.cpp). */
#define PBF_WHITEWATER_MAX_EMIT 16  /* diffuse particles one fluid particle emits in one step, at most */
typedef struct PbfWhitewater {
  pbf_float trapped_air[4];  /* ramp from, to; emission rate per second at full potential; unused */
  pbf_float wave_crest[4];
  pbf_float speed[4];        /* ramp from, to (m/s); unused x 2 */
  pbf_float lifetime;        /* s, of foam (x 0.5..1.5 per particle) */
  pbf_float drag;            /* of air on spray, 1/s */
  pbf_float buoyancy;        /* bubbles rise at buoyancy x g */
  pbf_float bubble_drag;     /* share of the fluid's relative velocity a bubble takes on per step */
  pbf_float emit_radius;     /* m: half a particle spacing */
  pbf_float spread;          /* radial velocity at the rim, a share of the emitter's speed */
  pbf_uint capacity;         /* diffuse particles at most */
  pbf_uint spray_below;      /* fluid neighbors within h: fewer is spray */
  pbf_uint bubble_above;     /* more is a bubble; between, foam */
  pbf_uint pad[3];
} PbfWhitewater;

/* Counters the device raises when something needs the host's attention. */
typedef struct PbfCounters {
  pbf_uint neighbor_overflow;  /* particles whose neighbor list was truncated */
  pbf_uint pad[3];
} PbfCounters;

/* X-macro list of PbfParams fields checked by the layout test. */
#define PBF_PARAMS_FIELDS(X) \
  X(num_particles) X(max_neighbors) X(neighbor_stride_i) X(neighbor_stride_k) X(num_cells) X(num_colliders) X(grid_dims) X(grid_origin) \
  X(cell_size) X(h) X(h2) X(mass) X(rest_density) X(inv_rest_density) X(poly6) X(spiky) X(spiky_grad) \
  X(wall_density_table) X(wall_gradient_table) X(wall_pair_density_table) X(wall_pair_gradient_table) X(relaxation) X(jacobi_weight) X(compression_damping) X(scorr_k) X(scorr_n) X(scorr_w_rest) X(scorr_inv_w_dq) X(vorticity) \
  X(viscosity) X(cohesion) X(curvature) X(wall_adhesion) X(adhesion_table) X(contact_margin) X(coincident_r2) X(dt) X(inv_dt) X(mass_scaling_rate) X(gravity) X(up) X(colliders)

#ifdef __OPENCL_VERSION__
/* The kernels' view of the run's PbfParams (a __constant buffer), their first argument. */
typedef __constant const PbfParams* Params;

/* Slot k of particle i's neighbor list, as the strides in PbfParams lay it out. 32-bit: the host
 * keeps particles x max_neighbors below 2^32 (parameters.cpp). */
static inline uint neighbor_slot(Params p, uint i, uint k) {
  return i * p->neighbor_stride_i + k * p->neighbor_stride_k;
}

/* Particle i's neighbors, as find_neighbors lists them: a header per particle, (the slots used |
 * the neighbors << 16, the index just before the first neighbor), and per neighbor the step from
 * the index before it, in 16 bits. The list rises (find_neighbors visits the rows of cells in
 * sorted order), so the steps are small but for the jumps between rows; a step of 2^16 or more
 * takes three slots: 0, then its high and low halves. Walked as
 *   NeighborWalk walk = neighbor_walk(neighbor_header, i);
 *   while (next_neighbor(p, neighbors, i, &walk)) { const uint j = walk.j; ... } */
typedef struct {
  uint slot, slots, j;
} NeighborWalk;

static inline NeighborWalk neighbor_walk(__global const uint2* neighbor_header, uint i) {
  const uint2 header = neighbor_header[i];
  const NeighborWalk walk = {0u, header.x & 0xFFFFu, header.y};
  return walk;
}

static inline uint neighbors_of(__global const uint2* neighbor_header, uint i) {
  return neighbor_header[i].x >> 16;
}

static inline bool next_neighbor(Params p, __global const ushort* neighbors, uint i, NeighborWalk* walk) {
  if (walk->slot >= walk->slots) return false;
  uint step = neighbors[neighbor_slot(p, i, walk->slot++)];
  if (step == 0u) {
    step = (uint)neighbors[neighbor_slot(p, i, walk->slot)] << 16 | neighbors[neighbor_slot(p, i, walk->slot + 1u)];
    walk->slot += 2u;
  }
  walk->j += step;
  return true;
}

/* The next (up to) eight of particle i's neighbors, for kernels that take eight pairs at once in
 * float8 lanes (an AVX register on CPUs; GPUs scalarise them). Lanes 0 .. count - 1 hold the
 * neighbors in list order; the others repeat the last and are off in `valid` (-1: on). Walked as
 *   NeighborChunk chunk;
 *   while (next_neighbor_chunk(p, neighbors, i, &walk, &chunk)) { ... chunk.j[k], chunk.valid ... } */
typedef struct {
  uint j[8];
  uint count;
  int8 valid;
} NeighborChunk;

static inline bool next_neighbor_chunk(Params p, __global const ushort* neighbors, uint i, NeighborWalk* walk,
                                       NeighborChunk* chunk) {
  if (walk->slot >= walk->slots) return false;
  const uint remaining = walk->slots - walk->slot;
  chunk->count = min(remaining, 8u);
  chunk->valid = (int8)(0, 1, 2, 3, 4, 5, 6, 7) < (int)chunk->count;
  /* Particle-major lists hold the eight slots side by side: one load, and the indices are the
   * running sum of the steps (three shifted adds), unless a long step's escape is among them. */
  if (p->neighbor_stride_k == 1u && walk->slot + 8u <= p->max_neighbors) {
    const uint8 steps = convert_uint8(vload8(0, neighbors + neighbor_slot(p, i, walk->slot))) & as_uint8(chunk->valid);
    if (!any((steps == 0u) & (chunk->valid != 0))) {
      uint8 sum = steps;
      sum += (uint8)(0u, sum.s0, sum.s1, sum.s2, sum.s3, sum.s4, sum.s5, sum.s6);
      sum += (uint8)(0u, 0u, sum.s0, sum.s1, sum.s2, sum.s3, sum.s4, sum.s5);
      sum += (uint8)(0u, 0u, 0u, 0u, sum.s0, sum.s1, sum.s2, sum.s3);
      const uint8 j = walk->j + sum;
      vstore8(j, 0, chunk->j);
      walk->j = j.s7;
      walk->slot += chunk->count;
      return true;
    }
  }
  uint count = 0;
  for (uint k = 0; k < 8u; ++k) {
    if (next_neighbor(p, neighbors, i, walk)) ++count;
    chunk->j[k] = walk->j;
  }
  chunk->count = count;
  chunk->valid = (int8)(0, 1, 2, 3, 4, 5, 6, 7) < (int)count;
  return count > 0u;
}

/* The chunk's neighbors' positions, one coordinate a vector. */
static inline void gather_positions(__global const float4* position, const NeighborChunk* chunk, float8* x, float8* y,
                                    float8* z) {
  float4 a[8];
  for (int k = 0; k < 8; ++k) a[k] = position[chunk->j[k]];
  *x = (float8)(a[0].x, a[1].x, a[2].x, a[3].x, a[4].x, a[5].x, a[6].x, a[7].x);
  *y = (float8)(a[0].y, a[1].y, a[2].y, a[3].y, a[4].y, a[5].y, a[6].y, a[7].y);
  *z = (float8)(a[0].z, a[1].z, a[2].z, a[3].z, a[4].z, a[5].z, a[6].z, a[7].z);
}

static inline float8 gather_float(__global const float* values, const NeighborChunk* chunk) {
  const uint* j = chunk->j;
  return (float8)(values[j[0]], values[j[1]], values[j[2]], values[j[3]], values[j[4]], values[j[5]], values[j[6]],
                  values[j[7]]);
}

/* The lanes' sum, in a fixed order. */
static inline float lane_sum(float8 v) {
  const float4 a = v.lo + v.hi;
  const float2 b = a.lo + a.hi;
  return b.x + b.y;
}
#endif

#endif /* PBF_SHARED_H */
