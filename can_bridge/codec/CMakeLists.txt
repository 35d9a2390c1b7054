# can_bridge/codec/: DroneCAN (UAVCAN v0) codec for classic CAN; pure C++20, no I/O, no
# allocation or exceptions on the encode/decode/receive path. Targets:
#   hil_can_codec        the library (include "hil/can/codec.hpp")
#   test_can_codec       unit, vector, round-trip and bounded fuzz tests (ctest labels: quick, can)
#   fuzz_can_receiver    libFuzzer target, only with -DHIL_FUZZ=ON and clang (not run in CI)
#   bench_can_receiver   frames/s through Receiver::accept (Google Benchmark; run by hand)
set(HIL_CAN_CODEC_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/bits.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/dsdl_types.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/transmit.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/receiver.cpp)

add_library(hil_can_codec ${HIL_CAN_CODEC_SOURCES})
target_include_directories(hil_can_codec PUBLIC include)
target_compile_features(hil_can_codec PUBLIC cxx_std_20)
target_link_libraries(hil_can_codec PRIVATE hil_warnings)
# Loops on 32-byte boundaries: the receive path's slot scan (receiver.cpp) otherwise runs a
# quarter slower or faster depending on where the code around it happens to land (measured with
# bench_can_receiver, SingleFrame).
set_source_files_properties(src/receiver.cpp PROPERTIES COMPILE_OPTIONS -falign-loops=32)

add_executable(test_can_codec
  tests/test_bits.cpp
  tests/test_crc_signature.cpp
  tests/test_vectors.cpp
  tests/test_roundtrip.cpp
  tests/test_receiver.cpp
  tests/test_fuzz.cpp
  tests/test_bus_load.cpp
  tests/test_reference_stack.cpp)
target_include_directories(test_can_codec PRIVATE fuzz)  # receiver_harness.hpp
# The DSDL files the signature test recomputes from (dsdl/: the DroneCAN definitions, MIT).
target_compile_definitions(test_can_codec PRIVATE HIL_DSDL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/dsdl")
# The reference stack the codec is compared with: pydronecan in the project's Python (./hil).
target_compile_definitions(test_can_codec PRIVATE HIL_PYTHON="${HIL_PYTHON}" HIL_CODEC_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tests")
target_link_libraries(test_can_codec PRIVATE hil_can_codec hil_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
hil_gtest(test_can_codec quick can)  # cmake/HilTest.cmake

find_package(benchmark REQUIRED)
add_executable(bench_can_receiver bench/bench_receiver.cpp)
target_link_libraries(bench_can_receiver PRIVATE hil_can_codec benchmark::benchmark hil_warnings)

option(HIL_FUZZ "Build the libFuzzer target for the CAN receiver (clang only)" OFF)
if(HIL_FUZZ)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # The library sources are compiled into the target so that libFuzzer instruments them.
    add_executable(fuzz_can_receiver fuzz/fuzz_receiver.cpp ${HIL_CAN_CODEC_SOURCES})
    target_include_directories(fuzz_can_receiver PRIVATE include fuzz)
    target_compile_options(fuzz_can_receiver PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined)
    target_link_options(fuzz_can_receiver PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_can_receiver PRIVATE hil_warnings)
  else()
    message(WARNING "HIL_FUZZ needs clang (-fsanitize=fuzzer); fuzz_can_receiver not built")
  endif()
endif()
