# Runs across MPI ranks (mpirun on this machine's cores): the same bytes as one process, resumes
# on another number of ranks, a killed rank, too many ranks (skipped without MPI).
add_test(NAME mpi_ranks_equal_one_process COMMAND ${CMAKE_CURRENT_LIST_DIR}/mpi_test.sh $<TARGET_FILE:pbf>)
set_tests_properties(mpi_ranks_equal_one_process PROPERTIES
                     LABELS mpi SKIP_RETURN_CODE 77 TIMEOUT 900 RUN_SERIAL TRUE)
