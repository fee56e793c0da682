# Writes OUT (version.cpp) from IN with the current `git describe`, only when it changed,
# so that every build stamps the right code version without rebuilding needlessly.
execute_process(COMMAND git describe --always --dirty --abbrev=12
  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE EMBANK_GIT_DESCRIBE
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT EMBANK_GIT_DESCRIBE)
  set(EMBANK_GIT_DESCRIBE "unknown")
endif()
configure_file(${IN} ${OUT}.tmp @ONLY)
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT}.tmp ${OUT})
file(REMOVE ${OUT}.tmp)
