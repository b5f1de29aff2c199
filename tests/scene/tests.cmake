# Whole runs through the library: every scene against its golden statistics, determinism,
# analytic checks, colliders, motion, emitters and sinks.
pbf_add_test(test_run LABEL scene SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_run.cpp LIBS pbf_run)
pbf_add_test(test_motion LABEL scene SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_motion.cpp LIBS pbf_run)
pbf_add_test(test_colliders LABEL scene SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_colliders.cpp LIBS pbf_run)
# Emitters and sinks: injected volume, start/end windows and velocities of every shape, what each
# sink shape takes, counts and ids, determinism and resume, capacity refusals.
pbf_add_test(test_emitters LABEL scene SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_emitters.cpp LIBS pbf_run)
add_dependencies(test_emitters pbf)
# Writes tests/golden/ deliberately; not a test. tests/CMakeLists.txt include()s this file, so the
# executable lands in build/tests/, where scripts/dev/update-goldens.sh runs it.
add_executable(pbf-update-goldens ${CMAKE_CURRENT_LIST_DIR}/update_goldens.cpp)
target_link_libraries(pbf-update-goldens PRIVATE pbf_run)
target_include_directories(pbf-update-goldens PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The adaptive time step's substep limit: auto at fine spacings, chunked runs equal, the cap's note.
pbf_add_test(test_time_step LABEL scene SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_time_step.cpp LIBS pbf_run)
add_dependencies(test_time_step pbf)
# Whitewater: none from a still pool, spray, foam and bubbles from a dam break, the fluid unchanged,
# determinism and resume, the PLY, VTU and PVD read back.
pbf_add_test(test_whitewater LABEL scene SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_whitewater.cpp LIBS pbf_run VTK::IOXML)
