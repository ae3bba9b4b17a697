# Writes OUT (a header naming the build: git describe and build type) when its content changes,
# so that a build records exactly which source it came from without recompiling more than one
# file. Run at every build: cmake -DSRC=... -DOUT=... -DBUILD_TYPE=... -DVERSION=... -P build_info.cmake
execute_process(COMMAND git -C "${SRC}" describe --always --dirty --tags
                OUTPUT_VARIABLE describe ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR describe STREQUAL "")
  set(describe "unknown")
endif()
set(content "#pragma once\n#define GRANSEG_GIT_DESCRIBE \"${describe}\"\n#define GRANSEG_BUILD_TYPE \"${BUILD_TYPE}\"\n")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL content)
  file(WRITE "${OUT}" "${content}")
endif()
