embank_add_test(solver_tests SOURCES operator_test.cpp neighbors_test.cpp simulation_test.cpp drucker_prager_test.cpp plasticity_test.cpp LIBS embank_solver LABELS unit)
