# Runs across MPI ranks (mpirun on this machine's cores): the same bytes as one process, resumes
# on another number of ranks, a killed rank, too many ranks (skipped without MPI).
add_test(NAME mpi_ranks_equal_one_process COMMAND ${CMAKE_CURRENT_LIST_DIR}/mpi_test.sh $<TARGET_FILE:pbf>)
set_tests_properties(mpi_ranks_equal_one_process PROPERTIES
                     LABELS mpi SKIP_RETURN_CODE 77 TIMEOUT 900 RUN_SERIAL TRUE)
# libpbf/mpi as a build without MPI compiles it.
add_library(pbf_mpi_absent STATIC ${PROJECT_SOURCE_DIR}/libpbf/mpi/ranks.cpp)
target_include_directories(pbf_mpi_absent PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include)
pbf_add_test(test_ranks_without_mpi LABEL mpi SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_ranks_without_mpi.cpp
             LIBS pbf_mpi_absent)
