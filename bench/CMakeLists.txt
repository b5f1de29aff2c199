# Benchmark programs (scripts/dev/bench_*.sh drive them); built into build/bench/, never installed.
# Each needs the optional part it measures.
if(PBF_WITH_OPENVDB)
  # Seconds per frame and peak memory of each surfacing method (scripts/dev/bench_surface.sh).
  add_executable(pbf-bench-surface bench_surface.cpp)
  target_link_libraries(pbf-bench-surface PRIVATE pbf_surface)
endif()

if(PBF_WITH_OSMESA)
  # Seconds per frame at 1280x720 for synthetic frames (scripts/dev/bench_preview.sh).
  add_executable(pbf-bench-preview bench_preview.cpp)
  target_link_libraries(pbf-bench-preview PRIVATE pbf_preview)
endif()

# Steps per second with and without emitters and sinks, and their device time per step
# (scripts/dev/bench_emitters.sh).
add_executable(pbf-bench-emitters bench_emitters.cpp)
target_link_libraries(pbf-bench-emitters PRIVATE pbf_solver pbf_scene pbf_cl)

# The device's peak fp32 rate and streaming bandwidth, and each solver kernel's achieved rates
# against them (docs/performance.md's roofline table).
add_executable(pbf-bench-roofline bench_roofline.cpp)
target_link_libraries(pbf-bench-roofline PRIVATE pbf_solver pbf_scene pbf_cl)
