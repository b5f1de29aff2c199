# surface tests: OpenVDB level sets read back with OpenVDB itself (only with PBF_WITH_OPENVDB).
if(PBF_WITH_OPENVDB)
  # Meshes are read back with VTK's PLY, OBJ and XML PolyData readers.
  pbf_add_test(test_surface LABEL unit SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_surface.cpp
               LIBS pbf_surface VTK::IOPLY VTK::IOGeometry VTK::IOXML)
endif()
if(PBF_WITH_OPENVDB)
  target_compile_definitions(test_surface PRIVATE PBF_VERSION="${PROJECT_VERSION}")
endif()
