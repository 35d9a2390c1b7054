# Run at every build (ground_station/CMakeLists.txt): writes OUT, a header defining
# HIL_GIT_DESCRIBE as `git describe --always --dirty` of SRC, and rewrites it only when that
# changed, so that a log's `version` attachment names the commit the program was built from
# (not the one CMake was configured at) and a build at the same commit recompiles nothing.
execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${SRC} OUTPUT_VARIABLE describe
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT describe)
  set(describe "unknown")
endif()
set(text "// Written by cmake/GitVersion.cmake at build time.\n#pragma once\n#define HIL_GIT_DESCRIBE \"${describe}\"\n")
set(old "")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUT} "${text}")
endif()
