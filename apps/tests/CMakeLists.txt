# cli_tests: the `embank record` and `embank newmark` command functions (embank_cli, without
# gmsh).
embank_add_test(cli_tests SOURCES records_commands_test.cpp screening_commands_test.cpp
  LIBS embank_cli LABELS unit)
target_compile_definitions(cli_tests PRIVATE EMBANK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# cli_section_tests: `embank section` (embank_cli with embank_geometry, so it loads gmsh).
embank_add_test(cli_section_tests SOURCES section_command_test.cpp LIBS embank_cli LABELS unit)
target_compile_definitions(cli_section_tests PRIVATE EMBANK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
