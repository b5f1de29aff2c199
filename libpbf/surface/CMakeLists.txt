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
  particle_kernels.cpp # per-particle kernels: own densities, Yu & Turk ellipsoids (host neighbor grid)
  rasterize.cpp     # kernels -> field (+ velocity) on a sparse grid, parallel over leaf nodes
  level_set.cpp     # density -> re-distanced narrow-band level set, smoothing
  vdb_file.cpp      # grids -> .vdb, atomic and byte-for-byte deterministic
  mesh.cpp          # level set -> triangle mesh, PLY / VTP / OBJ writers
  surface.cpp       # scene settings, build_surface, write_surface(_outputs)
)
target_include_directories(pbf_surface PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include)
target_compile_definitions(pbf_surface PUBLIC PBF_WITH_OPENVDB=1)
target_link_libraries(pbf_surface PUBLIC OpenVDB::openvdb TBB::tbb pbf_io pbf_scene PRIVATE pbf_util)

# The version goes into every .vdb's file metadata.
set_source_files_properties(surface.cpp PROPERTIES COMPILE_DEFINITIONS PBF_VERSION="${PROJECT_VERSION}")
