# embank_lattice: the lattice and the particles built from a scene, without gmsh, so that
# the solver and its tests do not load gmsh. Sections (gmsh) come in embank_geometry.
add_library(embank_lattice src/lattice.cpp src/particle_lattice.cpp)
target_include_directories(embank_lattice PUBLIC include)
target_link_libraries(embank_lattice PUBLIC embank_core PRIVATE embank_warnings)
add_subdirectory(tests)
