# Farm behaviour: ranges, chunks and resume equal to one long run, checkpoints a resume must not
# trust, the output folder's ownership and integrity, stops and signals, and the Slurm recipe.
pbf_add_test(test_resume LABEL farm SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_resume.cpp LIBS pbf_run)
add_dependencies(test_resume pbf)
pbf_add_test(test_checkpoint_integrity LABEL farm SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_checkpoint_integrity.cpp LIBS pbf_run)
add_dependencies(test_checkpoint_integrity pbf)
pbf_add_test(test_folder_ownership LABEL farm SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_folder_ownership.cpp LIBS pbf_run)
add_dependencies(test_folder_ownership pbf)
pbf_add_test(test_folder_integrity LABEL farm SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_folder_integrity.cpp LIBS pbf_run)
add_dependencies(test_folder_integrity pbf)
pbf_add_test(test_interruptions LABEL farm SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_interruptions.cpp LIBS pbf_run)
add_dependencies(test_interruptions pbf)
# The Slurm recipe against a real single-node Slurm (skipped where slurm-wlm or root is missing).
add_test(NAME farm_slurm_recipe
         COMMAND ${CMAKE_CURRENT_LIST_DIR}/slurm_test.sh $<TARGET_FILE:pbf> ${PROJECT_SOURCE_DIR})
set_tests_properties(farm_slurm_recipe PROPERTIES
                     LABELS farm SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
# What pbf records about the files it writes (.pbf/run.txt, .pbf/files/) against what it wrote.
pbf_add_test(test_records LABEL farm SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_records.cpp LIBS pbf_run)
add_dependencies(test_records pbf)
