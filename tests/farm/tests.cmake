# Farm behaviour: ranges, chunks and resume equal to one long run, checkpoints that are refused,
# the output folder's ownership and integrity, stops and signals, and the Slurm recipe.
pbf_add_test(test_resume LABEL farm SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_resume.cpp LIBS pbf_run)
add_dependencies(test_resume pbf)
pbf_add_test(test_farm_hardening LABEL farm SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_farm_hardening.cpp LIBS pbf_run)
add_dependencies(test_farm_hardening pbf)
# The Slurm recipe against a real single-node Slurm (skipped where slurm-wlm or root is missing).
add_test(NAME farm_slurm_recipe
         COMMAND ${CMAKE_CURRENT_LIST_DIR}/slurm_test.sh $<TARGET_FILE:pbf> ${PROJECT_SOURCE_DIR})
set_tests_properties(farm_slurm_recipe PROPERTIES
                     LABELS farm SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
