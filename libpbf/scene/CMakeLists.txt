add_library(pbf_scene STATIC
  scene_loader.cpp    # load_scene: the file's limits, then the sections in dependency order
  yaml_document.cpp   # the file's YAML as a compact tree (libyaml), within the format's bounds
  yaml_fields.cpp     # the typed field reader: file:line:col, types, ranges, known keys
  read_settings.cpp   # domain, solver, output
  read_shapes.cpp     # box, sphere, mesh and vdb shapes; the fluid list
  read_colliders.cpp  # colliders and their animation
  read_sources.cpp    # emitters and sinks
  scene_writer.cpp
  scene_diff.cpp      # the keys in which two scenes differ
  key_location.cpp    # key path -> file:line:col
  motion.cpp          # the domain wall and the colliders at time t
  lattice.cpp
  emission.cpp        # the emitters' batches and their schedule
  memory.cpp          # host memory, and what the lattice fill, surfacing and previews need
)
target_include_directories(pbf_scene PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include PRIVATE ${PROJECT_SOURCE_DIR}/kernels)
target_link_libraries(pbf_scene PUBLIC yaml-cpp pbf_geometry PRIVATE PkgConfig::LIBYAML)
