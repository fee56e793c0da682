configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)
add_library(embank_core
  src/error.cpp
  src/scene.cpp
  src/schema.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
target_include_directories(embank_core PUBLIC include)
target_link_libraries(embank_core
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus embank_warnings)
add_subdirectory(tests)
