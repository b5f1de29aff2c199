# The pbf binary as a user meets it: exit codes and one-line messages, inputs that must not crash,
# hang or exhaust memory, and the particle formats it writes.
pbf_add_test(test_cli LABEL cli SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cli.cpp LIBS pbf_io)
add_dependencies(test_cli pbf)
pbf_add_test(test_input_limits LABEL cli SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_input_limits.cpp LIBS pbf_run)
add_dependencies(test_input_limits pbf)
pbf_add_test(test_formats LABEL cli SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_formats.cpp LIBS pbf_io)
add_dependencies(test_formats pbf)
