/* Reports sizeof and field offsets of the shared structs as the device compiler lays them out;
 * the "shared struct layout" test in tests/unit/test_kernels.cpp compares them with the host's. */
#include "pbf_shared.h"

__kernel void report_shared_layout(__global const PbfParams* s, __global uint* out) {
  if (get_global_id(0) != 0) return;
  uint n = 0;
  out[n++] = sizeof(PbfParams);
  out[n++] = sizeof(PbfCollider);
  out[n++] = sizeof(PbfCounters);
  out[n++] = sizeof(PbfPose);
  /* A macro, as PBF_PARAMS_FIELDS passes it field names; it writes through this kernel's s, out, n. */
#define PBF_REPORT_OFFSET(field) out[n++] = (uint)((__global const char*)&s->field - (__global const char*)s);
  PBF_PARAMS_FIELDS(PBF_REPORT_OFFSET)
#undef PBF_REPORT_OFFSET
  out[n++] = sizeof(PbfSink);
  __global const PbfSink* k = (__global const PbfSink*)s;  /* for its offsets only */
  out[n++] = (uint)((__global const char*)&k->type - (__global const char*)k);
  out[n++] = sizeof(PbfWhitewater);
  __global const PbfWhitewater* w = (__global const PbfWhitewater*)s;
  out[n++] = (uint)((__global const char*)&w->lifetime - (__global const char*)w);
  out[n++] = (uint)((__global const char*)&w->capacity - (__global const char*)w);
  out[n++] = (uint)((__global const char*)&w->bubble_above - (__global const char*)w);
}
