cmake_minimum_required(VERSION 3.22)
project(hil LANGUAGES CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Warnings are errors in our own code only (generated IDL code is exempt).
add_library(hil_warnings INTERFACE)
target_compile_options(hil_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)

find_package(PkgConfig REQUIRED)
pkg_check_modules(EIGEN3 REQUIRED IMPORTED_TARGET eigen3)
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(GTest REQUIRED)

enable_testing()
include(GoogleTest)
include(cmake/HilTest.cmake)

# Root of the shipped data (airframes/) for the CLI and the tests.
set(HIL_SOURCE_DIR ${CMAKE_SOURCE_DIR})
# The Python the tests run (pydronecan, the field's reference DroneCAN stack; numpy for
# python/hil_log: tests/python-requirements.txt), a virtual environment that ./hil makes
# (never at build time: no downloads in a build).
set(HIL_PYTHON ${CMAKE_BINARY_DIR}/pyenv/bin/python3)

add_subdirectory(core)
add_subdirectory(config)
add_subdirectory(analysis)
add_subdirectory(idl)
add_subdirectory(dds)
add_subdirectory(node)
add_subdirectory(logs)
add_subdirectory(plant)
add_subdirectory(can_bridge)
add_subdirectory(hardware)
add_subdirectory(controller)
add_subdirectory(ground_station)
add_subdirectory(nodes)
add_subdirectory(launch)
add_subdirectory(postrun)
add_subdirectory(reproduce)
add_subdirectory(replay)
add_subdirectory(view)
add_subdirectory(cli)
add_subdirectory(sandbox)
add_subdirectory(tests)
add_subdirectory(python)
