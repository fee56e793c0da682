# Google Benchmark of the kernels; whole-run scenes are in bench/scenes (see README.md).
add_executable(embank_bench bench_kernels.cpp)
target_link_libraries(embank_bench PRIVATE embank_solver benchmark::benchmark embank_warnings embank_tuning)

add_executable(embank_bench_screening bench_screening.cpp)
target_link_libraries(embank_bench_screening PRIVATE embank_seismic embank_cli benchmark::benchmark embank_warnings embank_tuning)
target_compile_definitions(embank_bench_screening PRIVATE EMBANK_SHARED_DIR="${EMBANK_SHARED_DIR}")

add_executable(embank_bench_records bench_records.cpp)
target_link_libraries(embank_bench_records PRIVATE embank_seismic benchmark::benchmark embank_warnings embank_tuning)

add_executable(embank_bench_geometry bench_geometry.cpp)
target_link_libraries(embank_bench_geometry PRIVATE embank_geometry benchmark::benchmark embank_warnings embank_tuning)

# Scenario benchmark of the system-level calibration (not Google Benchmark: one long run).
add_executable(embank_bench_calibration bench_calibration.cpp)
target_link_libraries(embank_bench_calibration PRIVATE embank_calibration embank_warnings embank_tuning)
target_compile_definitions(embank_bench_calibration PRIVATE EMBANK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
