# Physics validation at production resolution: prints figures, asserts nothing (see scripts/validate_physics.sh).
add_executable(pbf-physics physics.cpp)
target_link_libraries(pbf-physics PRIVATE pbf_solver)
