# Google Benchmark of the kernels; whole-run scenes are in bench/scenes (see README.md).
add_executable(embank_bench bench_kernels.cpp)
target_link_libraries(embank_bench PRIVATE embank_solver benchmark::benchmark embank_warnings embank_tuning)
