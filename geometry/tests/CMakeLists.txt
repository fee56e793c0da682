embank_add_test(geometry_tests SOURCES lattice_test.cpp LIBS embank_lattice LABELS unit)
