embank_add_test(postproc_tests SOURCES results_writer_test.cpp LIBS embank_postproc hdf5::hdf5 LABELS unit)
