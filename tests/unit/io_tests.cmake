# io tests: atomic writes, frame names, VTU/PVD read back with VTK's own readers, stats.csv.
pbf_add_test(test_io LABEL unit SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_io.cpp LIBS pbf_io VTK::IOXML VTK::IOPLY)
