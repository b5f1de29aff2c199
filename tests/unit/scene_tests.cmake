# scene tests: YAML loading, validation messages (tests/data/broken), round trip through to_yaml
pbf_add_test(test_scene LABEL unit SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_scene.cpp LIBS pbf_scene)
pbf_add_test(test_animation LABEL unit SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_animation.cpp LIBS pbf_scene)
pbf_add_test(test_key_location LABEL unit SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_key_location.cpp LIBS pbf_scene)
pbf_add_test(test_geometry LABEL unit SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_geometry.cpp LIBS pbf_scene OpenVDB::openvdb TBB::tbb)
