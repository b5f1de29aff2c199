# One static library per stage of the data flow, so each stage (and its tests) builds on its own.
add_subdirectory(util)      # pbf_util:    FNV-1a, the hash io and run write into files
add_subdirectory(geometry)  # pbf_geometry: mesh / level-set files -> triangles + signed distance
add_subdirectory(scene)     # pbf_scene:   YAML -> Scene, validation with file:line:col
add_subdirectory(mpi)       # pbf_mpi:     the ranks of a run (MPI collectives, or one rank)
add_subdirectory(cl)        # pbf_cl:      OpenCL context, program builds, error names, profiling
add_subdirectory(solver)    # pbf_solver:  PBF step on the device, neighbor grid
add_subdirectory(io)        # pbf_io:      atomic files, VTU/PVD, stats.csv
add_subdirectory(surface)   # pbf_surface: OpenVDB level sets (PBF_WITH_OPENVDB)
add_subdirectory(preview)   # pbf_preview: OSMesa PNG previews (PBF_WITH_OSMESA)
add_subdirectory(run)       # pbf_run:     the frame loop tying the stages together
