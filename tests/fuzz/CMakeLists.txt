# Fuzz targets of the inputs a user hands us: scene files, ground-motion records, gmsh
# .geo/.msh files (docs/robustness.md). Every build makes a replay program per target that
# runs it once on each file of its seed corpus (tests/data/fuzz/<target>): ctest's smoke
# test. With -DEMBANK_FUZZ=ON and clang (scripts/fuzz.sh) the same sources also link
# against libFuzzer as fuzz_<target>.
set(EMBANK_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/../data/fuzz)
set(fuzz_libs_scene embank_core embank_geometry embank_seismic embank_solver embank_water)
set(fuzz_libs_record embank_seismic)
set(fuzz_libs_geometry embank_geometry gmsh::gmsh)
foreach(t scene record geometry)
  add_executable(fuzz_${t}_replay fuzz_${t}.cpp replay_main.cpp)
  target_link_libraries(fuzz_${t}_replay PRIVATE ${fuzz_libs_${t}} embank_warnings)
  add_test(NAME fuzz.${t}_corpus COMMAND fuzz_${t}_replay ${EMBANK_FUZZ_CORPUS}/${t})
  set_tests_properties(fuzz.${t}_corpus PROPERTIES LABELS unit ENVIRONMENT "OMP_NUM_THREADS=1" TIMEOUT 300)
  if(EMBANK_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_libraries(fuzz_${t} PRIVATE ${fuzz_libs_${t}} embank_warnings)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
