embank_add_test(postproc_tests SOURCES results_writer_test.cpp LIBS embank_postproc hdf5::hdf5 LABELS unit)
embank_add_test(stability_tests SOURCES stability_test.cpp LIBS embank_stability
  LABELS unit)
target_compile_definitions(stability_tests PRIVATE EMBANK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
embank_add_test(analysis_tests SOURCES failure_surface_test.cpp residual_test.cpp LIBS embank_analysis embank_postproc LABELS unit)
