# pbf_surface: particle frames -> OpenVDB narrow-band level sets (issue: OpenVDB surfaces).
# Without OpenVDB it stays an interface target: pbf/surface.hpp then declares only
# surface_available() (false) and a write_surface() that throws, and `pbf surface` says so.
if(NOT PBF_WITH_OPENVDB)
  add_library(pbf_surface INTERFACE)
  target_include_directories(pbf_surface INTERFACE ${PROJECT_SOURCE_DIR}/libpbf/include)
  target_compile_definitions(pbf_surface INTERFACE PBF_WITH_OPENVDB=0)
  return()
endif()

add_library(pbf_surface STATIC
  rasterize.cpp     # particles -> normalised SPH density (+ velocity), parallel over leaf nodes
  level_set.cpp     # density -> re-distanced narrow-band level set, smoothing
  vdb_file.cpp      # grids -> .vdb, atomic and byte-for-byte deterministic
  surface.cpp       # scene settings, build_surface, write_surface
)
target_include_directories(pbf_surface PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include)
target_compile_definitions(pbf_surface PUBLIC PBF_WITH_OPENVDB=1)
target_link_libraries(pbf_surface PUBLIC OpenVDB::openvdb TBB::tbb pbf_io pbf_scene)

# Benchmark against OpenVDB's own tools on the same particles (scripts/bench_surface.sh).
add_executable(pbf-bench-surface ${PROJECT_SOURCE_DIR}/apps/bench_surface.cpp)
target_link_libraries(pbf-bench-surface PRIVATE pbf_surface)
set_target_properties(pbf-bench-surface PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/apps)
# The version goes into every .vdb's file metadata.
set_source_files_properties(surface.cpp PROPERTIES COMPILE_DEFINITIONS PBF_VERSION="${PROJECT_VERSION}")
