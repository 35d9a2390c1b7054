# idl/: the DDS topic types of the testbed (module hil::msg).
#
# C++ is generated at build time by fastddsgen into ${CMAKE_CURRENT_BINARY_DIR}/idl_gen
# (never into the source tree, never committed). Targets:
#   hil_idl   library of the generated types + PubSubTypes (include "RotorCommandPubSubTypes.h", ...)
#   test_idl  CDR round-trip and type-name tests (ctest label: quick)

include(${CMAKE_CURRENT_LIST_DIR}/../cmake/FastDDSGen.cmake)

set(HIL_IDL_FILES
  Common.idl
  RotorCommand.idl
  EscTelemetry.idl
  VehicleState.idl
  StateMeasurement.idl
  ControllerStatus.idl
  RunEvent.idl
  CanFrames.idl
  NodeState.idl
)
# Absolute paths of the IDL sources, e.g. for the run log's schema records.
list(TRANSFORM HIL_IDL_FILES PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/" OUTPUT_VARIABLE HIL_IDL_PATHS)
set(HIL_IDL_PATHS ${HIL_IDL_PATHS} CACHE INTERNAL "IDL files of the hil DDS topic types")

set(HIL_IDL_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/idl_gen)
hil_fastddsgen(hil_idl_generated
  OUTPUT_DIR ${HIL_IDL_GEN_DIR}
  IDL_FILES ${HIL_IDL_FILES})

# The replay clock (hil replay, docs/replay.md) is generated on its own: adding it to the
# list above would regenerate, and so recompile, every user of the other types.
hil_fastddsgen(hil_idl_clock_generated
  OUTPUT_DIR ${HIL_IDL_GEN_DIR}
  IDL_FILES Clock.idl)

add_library(hil_idl STATIC ${hil_idl_generated} ${hil_idl_clock_generated})
# SYSTEM: consumers compiled with hil_warnings (-Werror) are not held
# responsible for warnings in generated headers.
target_include_directories(hil_idl SYSTEM PUBLIC ${HIL_IDL_GEN_DIR})
target_link_libraries(hil_idl PUBLIC fastcdr fastrtps)
set_target_properties(hil_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Generated code: no -Werror (hil_warnings is NOT linked), warnings silenced.
target_compile_options(hil_idl PRIVATE -w)

add_executable(test_idl test_idl.cpp)
target_link_libraries(test_idl PRIVATE hil_idl hil_warnings GTest::gtest_main)
hil_gtest(test_idl quick)
