add_library(embank_postproc src/results_writer.cpp)
target_include_directories(embank_postproc PUBLIC include)
target_link_libraries(embank_postproc PUBLIC embank_core PRIVATE hdf5::hdf5 embank_warnings)
add_subdirectory(tests)
