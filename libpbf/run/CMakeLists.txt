add_library(pbf_run STATIC
  runner.cpp
)
target_include_directories(pbf_run PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include)
target_link_libraries(pbf_run PUBLIC pbf_solver pbf_io pbf_surface pbf_preview PRIVATE pbf_util)
