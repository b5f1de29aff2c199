add_executable(pbf
  main.cpp
  frame_range.cpp
  frame_folder.cpp
  progress.cpp
  cmd_run.cpp
  cmd_validate.cpp
  cmd_devices.cpp
  cmd_bench.cpp
  cmd_surface.cpp
  cmd_preview.cpp
)
target_link_libraries(pbf PRIVATE pbf_run CLI11::CLI11)
target_compile_definitions(pbf PRIVATE PBF_VERSION="${PROJECT_VERSION}" PBF_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
install(TARGETS pbf RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
