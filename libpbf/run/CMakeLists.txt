add_library(pbf_run STATIC
  frame_checks.cpp      # what a run refuses: outputs, --frames, diverged frames
  run_notes.cpp         # notes about the scene and the solve
  folder_ownership.cpp  # taking over the output folder
  resume.cpp            # resume planning; checkpoints found, written, pruned
  sequence_files.cpp    # frame files, scene.yaml, colliders.csv, PVD, stats.csv
  frame_stats.cpp       # a frame's stats.csv row
  runner.cpp            # run_scene(): the frame loop
)
target_include_directories(pbf_run PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include)
target_link_libraries(pbf_run PUBLIC pbf_solver pbf_io pbf_surface pbf_preview PRIVATE pbf_util)
