# geometry_tests: the lattice, filling, outlines and ids, without gmsh (embank_lattice).
embank_add_test(geometry_tests SOURCES lattice_test.cpp fill_test.cpp LIBS embank_lattice LABELS unit)

# geometry_gmsh_tests: gmsh models, whole scenes and the example scenes (also in the solver)
# (embank_geometry, so it loads gmsh; embank_seismic resolves their motions for the solver).
embank_add_test(geometry_gmsh_tests SOURCES gmsh_model_test.cpp build_test.cpp
  LIBS embank_geometry embank_solver embank_seismic OpenMP::OpenMP_CXX LABELS unit)
target_compile_definitions(geometry_gmsh_tests PRIVATE EMBANK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
