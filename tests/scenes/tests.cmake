# Whole runs: physics checks, determinism, goldens, and the pbf binary itself.
pbf_add_test(test_run LABEL scene SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_run.cpp LIBS pbf_run)
pbf_add_test(test_cli LABEL cli SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli.cpp LIBS pbf_io)
add_dependencies(test_cli pbf)
pbf_add_test(test_resume LABEL farm SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_resume.cpp LIBS pbf_run)
add_dependencies(test_resume pbf)
pbf_add_test(test_motion LABEL scene SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_motion.cpp LIBS pbf_run)
# Writes tests/golden/ deliberately (scripts/update-goldens.sh); not a test.
add_executable(pbf-update-goldens ${CMAKE_CURRENT_LIST_DIR}/update_goldens.cpp)
target_link_libraries(pbf-update-goldens PRIVATE pbf_run)
pbf_add_test(test_physics LABEL physics SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_physics.cpp LIBS pbf_validation)
# Inputs that once crashed, hung or exhausted memory, and the messages a user can act on.
pbf_add_test(test_input_limits LABEL cli SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_input_limits.cpp LIBS pbf_run)
add_dependencies(test_input_limits pbf)
pbf_add_test(test_farm_hardening LABEL farm SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_farm_hardening.cpp LIBS pbf_run)
add_dependencies(test_farm_hardening pbf)
pbf_add_test(test_formats LABEL cli SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_formats.cpp LIBS pbf_io)
add_dependencies(test_formats pbf)
pbf_add_test(test_colliders LABEL scene SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_colliders.cpp LIBS pbf_run)
# Emitters and sinks: injected volume, counts and ids, determinism and resume, capacity refusals.
pbf_add_test(test_emitters LABEL scene SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_emitters.cpp LIBS pbf_run)
add_dependencies(test_emitters pbf)
