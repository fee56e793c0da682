# Two engineers add files here at once: sources and tests are globbed so that neither edits
# this file. Tests: seismic/tests/*_test.cpp, label unit.
file(GLOB EMBANK_SEISMIC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(EMBANK_SEISMIC_SOURCES)
  add_library(embank_seismic ${EMBANK_SEISMIC_SOURCES})
  target_include_directories(embank_seismic PUBLIC include)
  target_link_libraries(embank_seismic PUBLIC embank_core nlohmann_json::nlohmann_json
    PRIVATE GSL::gsl Eigen3::Eigen embank_warnings)
  file(GLOB EMBANK_SEISMIC_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
  if(EMBANK_SEISMIC_TESTS)
    embank_add_test(seismic_tests SOURCES ${EMBANK_SEISMIC_TESTS} LIBS embank_seismic LABELS unit)
    target_compile_definitions(seismic_tests PRIVATE EMBANK_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endif()
endif()
