# Builds one of examples/ as a user would: its own CMake project, configured and built apart
# from the testbed's build (ctest fixture of tests/test_controller.cpp).
#   cmake -DSOURCE_DIR=<examples/x> -DBINARY_DIR=<dir> [-DLAUNCHER=ccache] -P build_example.cmake
if(NOT SOURCE_DIR OR NOT BINARY_DIR)
  message(FATAL_ERROR "build_example.cmake: give -DSOURCE_DIR=<example> and -DBINARY_DIR=<build dir>")
endif()
set(launcher "")
if(LAUNCHER)
  set(launcher "-DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER}")
endif()
execute_process(COMMAND "${CMAKE_COMMAND}" -S "${SOURCE_DIR}" -B "${BINARY_DIR}" -DCMAKE_BUILD_TYPE=RelWithDebInfo ${launcher}
                RESULT_VARIABLE configured)
if(NOT configured EQUAL 0)
  message(FATAL_ERROR "${SOURCE_DIR}: cmake configure failed (${configured})")
endif()
execute_process(COMMAND "${CMAKE_COMMAND}" --build "${BINARY_DIR}" -j 2 RESULT_VARIABLE built)
if(NOT built EQUAL 0)
  message(FATAL_ERROR "${SOURCE_DIR}: build failed (${built})")
endif()
