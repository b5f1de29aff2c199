cmake_minimum_required(VERSION 3.18)
project(pbf VERSION 0.1.0 LANGUAGES C CXX)

# Position Based Fluids (Macklin & Mueller 2013) on OpenCL, with VTK / OpenVDB / PNG output.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(PBF_BUILD_TESTS "Build the Catch2 unit and scene tests" ON)
option(PBF_WITH_OSMESA "Build off-screen preview rendering (OSMesa + libpng)" ON)
option(PBF_WITH_OPENVDB "Build OpenVDB surface output" ON)
option(PBF_BUILD_BENCH "Build the benchmark programs in bench/ (scripts/dev/bench_*.sh)" ON)
option(PBF_BUILD_VALIDATION "Build the physics validation (pbf-physics; the physics tests need it)" ON)
option(PBF_WITH_MPI "Build runs across MPI ranks (mpirun -np N pbf run ...)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)

find_package(OpenCL REQUIRED)
find_package(yaml-cpp REQUIRED)  # writing scenes (scene.yaml in each output folder)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBYAML REQUIRED IMPORTED_TARGET yaml-0.1)  # reading them: libyaml's event parser
find_package(CLI11 REQUIRED)
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel CommonExecutionModel CommonMisc IOCore IOXML IOXMLParser
                                     IOPLY IOGeometry)  # the last two: tests read meshes back
find_package(Threads REQUIRED)

if(PBF_WITH_OPENVDB)
  list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
  find_package(OpenVDB QUIET)
  find_package(TBB QUIET)
  if(NOT OpenVDB_FOUND OR NOT TBB_FOUND)
    message(WARNING "OpenVDB or TBB not found: building without surface output")
    set(PBF_WITH_OPENVDB OFF)
  endif()
endif()

if(PBF_WITH_OSMESA)
  pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
  find_package(PNG QUIET)
  if(NOT OSMESA_FOUND OR NOT PNG_FOUND)
    message(WARNING "OSMesa or libpng not found: building without preview rendering")
    set(PBF_WITH_OSMESA OFF)
  endif()
endif()

if(PBF_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(WARNING "MPI not found: building without runs across ranks")
    set(PBF_WITH_MPI OFF)
  endif()
endif()

include(EmbedKernels)

add_subdirectory(kernels)
add_subdirectory(libpbf)
add_subdirectory(apps)
if(PBF_BUILD_VALIDATION)
  add_subdirectory(validation)
endif()
if(PBF_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(PBF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# What a user installs (cmake --install build --prefix ~/.local): the binary, and under
# share/pbf/ the Blender importer, the ParaView script, the Slurm recipe and the example scenes.
install(PROGRAMS scripts/blender/pbf_import.py DESTINATION ${CMAKE_INSTALL_DATADIR}/pbf/blender)
install(PROGRAMS scripts/paraview/pbf_paraview.py DESTINATION ${CMAKE_INSTALL_DATADIR}/pbf/paraview)
install(PROGRAMS scripts/farm/slurm_submit.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/pbf/farm)
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pbf/scenes)

message(STATUS "pbf ${PROJECT_VERSION}: surface=${PBF_WITH_OPENVDB} preview=${PBF_WITH_OSMESA} tests=${PBF_BUILD_TESTS} "
               "bench=${PBF_BUILD_BENCH} validation=${PBF_BUILD_VALIDATION}")
