add_library(pbf_util STATIC
  hash.cpp
)
target_include_directories(pbf_util PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include)
