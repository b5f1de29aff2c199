add_library(pbf_scene STATIC
  scene_loader.cpp
  scene_writer.cpp
  domain.cpp
  lattice.cpp
  emission.cpp      # the emitters' batches and their schedule
  key_location.cpp
  memory.cpp        # host memory, and what the lattice fill, surfacing and previews need
)
target_include_directories(pbf_scene PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include PRIVATE ${PROJECT_SOURCE_DIR}/kernels)
target_link_libraries(pbf_scene PUBLIC yaml-cpp pbf_geometry)
