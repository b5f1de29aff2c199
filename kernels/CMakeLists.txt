# Kernels stay plain .cl files; this embeds them (and the shared header) into the binary.
pbf_embed_kernels(TARGET pbf_kernels SOURCES
  pbf_shared.h
  sph.h
  solid_boundary.h
  grid.cl
  prefix_sum.cl
  solver.cl
  surface_tension.cl
  emit.cl
  layout.cl
  whitewater.cl
)
