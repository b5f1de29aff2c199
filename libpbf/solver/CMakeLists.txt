add_library(pbf_solver STATIC
  parameters.cpp
  solver.cpp
  prefix_sum.cpp
  kernel_args.cpp
)
target_include_directories(pbf_solver PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include ${PROJECT_SOURCE_DIR}/kernels)
target_link_libraries(pbf_solver PUBLIC pbf_scene pbf_cl)
