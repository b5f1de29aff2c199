find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(pbf_test_main STATIC test_main.cpp)
target_link_libraries(pbf_test_main PUBLIC Catch2::Catch2)
target_compile_definitions(pbf_test_main PUBLIC
  PBF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PBF_BINARY="$<TARGET_FILE:pbf>")

# pbf_add_test(NAME LABEL label SOURCES ... LIBS ...): one CTest entry per Catch2 test case. Tests
# include the helpers they share as "support/<name>.hpp" (header-only) through tests/ itself.
function(pbf_add_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE pbf_test_main ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/kernels)
  catch_discover_tests(${name} TEST_PREFIX "${ARG_LABEL}: " PROPERTIES LABELS ${ARG_LABEL}
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

# One folder per label, each listing its own tests.
include(unit/tests.cmake)
include(scene/tests.cmake)
include(cli/tests.cmake)
include(farm/tests.cmake)
include(mpi/tests.cmake)
include(physics/tests.cmake)
include(dcc/tests.cmake)
