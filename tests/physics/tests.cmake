# The flow is water: small versions of the cases scripts/validate_physics.sh runs at scale.
pbf_add_test(test_physics LABEL physics SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_physics.cpp LIBS pbf_validation)
