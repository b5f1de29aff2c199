# Physics validation: the cases (a library the scene tests assert on) and pbf-physics, which
# prints their figures at any size (scripts/dev/validate_physics.sh).
add_library(pbf_validation STATIC physics_cases.cpp drop_cases.cpp)
target_include_directories(pbf_validation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pbf_validation PUBLIC pbf_solver)
add_executable(pbf-physics physics.cpp)
target_link_libraries(pbf-physics PRIVATE pbf_validation)
