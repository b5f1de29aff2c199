# Solver: kernels against the scalar reference, the neighbor grid against brute force.
pbf_add_test(test_kernels LABEL unit
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_kernels.cpp ${CMAKE_CURRENT_LIST_DIR}/reference.cpp
  LIBS pbf_solver)
pbf_add_test(test_cl LABEL unit SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cl.cpp LIBS pbf_solver)
# cl_harness.hpp launches through the solver's own kernel bindings (libpbf/solver/kernel_args.hpp).
target_include_directories(test_kernels PRIVATE ${PROJECT_SOURCE_DIR}/libpbf)
target_include_directories(test_cl PRIVATE ${PROJECT_SOURCE_DIR}/libpbf)
