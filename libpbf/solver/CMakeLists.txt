add_library(pbf_solver STATIC
  parameters.cpp
  solver.cpp
  device_arrays.cpp
  neighbor_grid.cpp
  sources.cpp
  density_solve.cpp
  time_step.cpp
  surface_tension.cpp
  whitewater.cpp
  kernel_args.cpp
  prefix_sum.cpp
  decomposition.cpp  # slabs across MPI ranks: migration, halos
  bench_scenes.cpp  # the benchmarks' block in a tank
)
target_include_directories(pbf_solver PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include ${PROJECT_SOURCE_DIR}/kernels)
target_link_libraries(pbf_solver PUBLIC pbf_scene pbf_cl pbf_mpi)
