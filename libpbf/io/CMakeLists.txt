add_library(pbf_io STATIC
  atomic_file.cpp
  frame_files.cpp
  vtu.cpp
  ply.cpp           # particles for Blender and Houdini
  pvd.cpp
  stats_csv.cpp
  checkpoint.cpp
  output_folder.cpp
)
target_include_directories(pbf_io PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include)
# CommonExecutionModel: vtkExecutive (error observer on the pipeline);
# CommonMisc: vtkErrorCode (names of writer/reader error codes); IOCore: vtkDataCompressor.
target_link_libraries(pbf_io PUBLIC pbf_scene VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel
                                    VTK::CommonMisc VTK::IOCore VTK::IOXML
                             PRIVATE pbf_util)
