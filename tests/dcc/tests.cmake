# DCC tests: the outputs loaded by the tools artists use (Blender headless; ParaView's pvbatch).
# Each skips (CTest SKIP_RETURN_CODE 77) with a message where its tool is not installed.
if(NOT PBF_WITH_OPENVDB)
  return()  # both check the surface too
endif()
add_executable(pbf-vdb-measure ${CMAKE_CURRENT_LIST_DIR}/vdb_measure.cpp)
target_link_libraries(pbf-vdb-measure PRIVATE OpenVDB::openvdb)
add_test(NAME dcc:blender_importer
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/blender_test.sh $<TARGET_FILE:pbf> ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:pbf-vdb-measure>)
set_tests_properties(dcc:blender_importer PROPERTIES
                     SKIP_RETURN_CODE 77 LABELS dcc TIMEOUT 300)
add_test(NAME dcc:paraview_script
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/paraview_test.sh $<TARGET_FILE:pbf> ${PROJECT_SOURCE_DIR})
set_tests_properties(dcc:paraview_script PROPERTIES
                     SKIP_RETURN_CODE 77 LABELS dcc TIMEOUT 300)
