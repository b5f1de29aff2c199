# The flow is water: small versions of the cases scripts/dev/validate_physics.sh runs at scale.
# They assert on the validation's cases, so they need PBF_BUILD_VALIDATION.
if(TARGET pbf_validation)
  pbf_add_test(test_physics LABEL physics SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_physics.cpp
                ${CMAKE_CURRENT_LIST_DIR}/test_surface_tension.cpp LIBS pbf_validation)
endif()
