# embank_lattice: the lattice and the particles built from a scene's rectangles or from a
# section's geometry (fill, Morton order, the parametric outline), without gmsh, so that
# the solver and its tests do not load gmsh.
add_library(embank_lattice
  src/lattice.cpp
  src/particle_lattice.cpp
  src/morton.cpp
  src/fill.cpp
  src/section.cpp)
target_include_directories(embank_lattice PUBLIC include)
target_link_libraries(embank_lattice PUBLIC embank_core PRIVATE embank_warnings)

# embank_geometry: everything that needs gmsh (building and importing gmsh models) and the
# lattice of any scene (build.h). Only what builds sections links it: loading libgmsh costs
# about 0.1 s per process.
add_library(embank_geometry
  src/gmsh_model.cpp
  src/build.cpp)
target_include_directories(embank_geometry PUBLIC include)
target_link_libraries(embank_geometry
  PUBLIC embank_lattice
  PRIVATE gmsh::gmsh OpenMP::OpenMP_CXX embank_warnings)

add_subdirectory(tests)
