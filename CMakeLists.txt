cmake_minimum_required(VERSION 3.25)
project(embank VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Portable by default: no -march=native, no -ffast-math. Benchmarks may turn this on.
option(EMBANK_NATIVE "Tune for this machine's CPU (-march=native); for benchmarks only" OFF)
option(EMBANK_WERROR "Treat warnings as errors" OFF)
# AddressSanitizer and UndefinedBehaviorSanitizer on every target (scripts/sanitize.sh):
# any report ends the process with a non-zero status, so a test that triggers one fails.
option(EMBANK_SANITIZE "Build with -fsanitize=address,undefined (tests only)" OFF)
if(EMBANK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# libFuzzer instrumentation with AddressSanitizer and UndefinedBehaviorSanitizer on every
# target, and the fuzz targets fuzz_<name> (tests/fuzz; scripts/fuzz.sh). Needs clang.
option(EMBANK_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(EMBANK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "EMBANK_FUZZ needs clang: CC=clang CXX=clang++ cmake -DEMBANK_FUZZ=ON (scripts/fuzz.sh)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(tomlplusplus REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(GTest REQUIRED CONFIG)
find_package(benchmark CONFIG)
find_package(GSL REQUIRED)
find_package(Ceres 2.1 REQUIRED CONFIG)  # Ceres::ceres: calibration and circle fits
# gmsh ships no CMake config and no .pc file (../shared/docs/dependencies.md).
find_path(GMSH_INCLUDE_DIR NAMES gmsh.h REQUIRED)
find_library(GMSH_LIBRARY NAMES gmsh REQUIRED)
add_library(gmsh::gmsh UNKNOWN IMPORTED)
set_target_properties(gmsh::gmsh PROPERTIES IMPORTED_LOCATION "${GMSH_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${GMSH_INCLUDE_DIR}")

add_library(embank_warnings INTERFACE)
target_compile_options(embank_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wconversion-null $<$<BOOL:${EMBANK_WERROR}>:-Werror>)
add_library(embank_tuning INTERFACE)
if(EMBANK_NATIVE)
  target_compile_options(embank_tuning INTERFACE -march=native)
endif()

enable_testing()
include(GoogleTest)

# embank_add_test(NAME target SOURCES ... LIBS ... LABELS ...)
function(embank_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main embank_warnings)
  gtest_discover_tests(${name}
    PROPERTIES LABELS "${T_LABELS}"
    ENVIRONMENT "OMP_NUM_THREADS=1;EMBANK_SHARED=${EMBANK_SHARED_DIR}"
    DISCOVERY_TIMEOUT 30)
endfunction()

set(EMBANK_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Shared data folder (EMBANK_SHARED)")

foreach(dir core geometry seismic solver postproc calibration apps tests)
  add_subdirectory(${dir})
endforeach()
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()
