embank_add_test(core_tests SOURCES scene_test.cpp LIBS embank_core LABELS unit)
