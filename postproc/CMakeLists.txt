add_library(embank_postproc src/results_writer.cpp)
target_include_directories(embank_postproc PUBLIC include)
target_link_libraries(embank_postproc PUBLIC embank_core PRIVATE hdf5::hdf5 embank_warnings)

# embank_stability: limit equilibrium (Bishop) on a scene's section; needs the section
# outline (embank_lattice, no gmsh) but not HDF5.
add_library(embank_stability src/stability.cpp)
target_include_directories(embank_stability PUBLIC include)
target_link_libraries(embank_stability PUBLIC embank_core PRIVATE embank_lattice embank_warnings)
add_subdirectory(tests)
