add_library(pbf_mpi STATIC
  ranks.cpp
)
target_include_directories(pbf_mpi PUBLIC ${PROJECT_SOURCE_DIR}/libpbf/include)
if(PBF_WITH_MPI)
  target_compile_definitions(pbf_mpi PRIVATE PBF_WITH_MPI)
  target_link_libraries(pbf_mpi PRIVATE MPI::MPI_CXX)
endif()
