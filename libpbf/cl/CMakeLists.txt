add_library(pbf_cl STATIC
  context.cpp
  error_names.cpp
  program.cpp
  profiler.cpp
  work_group.cpp
)
target_include_directories(pbf_cl PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include)
target_compile_definitions(pbf_cl PUBLIC CL_HPP_TARGET_OPENCL_VERSION=120 CL_HPP_MINIMUM_OPENCL_VERSION=120
                                         CL_HPP_ENABLE_EXCEPTIONS CL_TARGET_OPENCL_VERSION=120)
target_link_libraries(pbf_cl PUBLIC OpenCL::OpenCL pbf_kernels)
