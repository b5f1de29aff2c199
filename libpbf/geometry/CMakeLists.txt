# pbf_geometry: mesh (Assimp) and level-set (OpenVDB) files -> placed triangles + signed distance.
# Without either library it still builds: geometry_available() is false and loading refuses.
find_package(assimp QUIET)
add_library(pbf_geometry STATIC geometry.cpp)
target_include_directories(pbf_geometry PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include)
if(PBF_WITH_OPENVDB AND assimp_FOUND)
  target_compile_definitions(pbf_geometry PRIVATE PBF_GEOMETRY_AVAILABLE=1)
  target_link_libraries(pbf_geometry PRIVATE OpenVDB::openvdb TBB::tbb assimp::assimp)
else()
  message(WARNING "OpenVDB or Assimp not found: building without mesh and level-set shapes")
  target_compile_definitions(pbf_geometry PRIVATE PBF_GEOMETRY_AVAILABLE=0)
endif()
