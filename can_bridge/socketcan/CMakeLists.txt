# hil_socketcan: non-blocking raw SocketCAN endpoint, a CanBus (classic CAN frames, 29- and 11-bit ids).
add_library(hil_socketcan src/socketcan.cpp)
target_include_directories(hil_socketcan PUBLIC include)
target_compile_features(hil_socketcan PUBLIC cxx_std_20)
target_link_libraries(hil_socketcan PUBLIC hil_can_bus PRIVATE hil_warnings)

find_package(Threads REQUIRED)
add_executable(test_socketcan tests/test_socketcan.cpp)
target_link_libraries(test_socketcan PRIVATE hil_socketcan hil_warnings Threads::Threads GTest::gtest_main)
# Bus tests skip on a kernel without SocketCAN; sandbox.socketcan below runs them for real.
hil_gtest(test_socketcan quick can)

# The same GoogleTest inside the user-mode-Linux vcan sandbox, plus candump/cansend, the
# sandbox's exit status, environment, output and timeout (about 4 sandbox boots, ~40 s); it
# prints what a system call costs in there (bench_syscall, sandbox/CMakeLists.txt).
if(NOT DEFINED HIL_VCAN_SANDBOX)
  cmake_path(ABSOLUTE_PATH CMAKE_CURRENT_SOURCE_DIR OUTPUT_VARIABLE _hil_here)
  cmake_path(APPEND _hil_here ../../sandbox/run-in-vcan-sandbox OUTPUT_VARIABLE HIL_VCAN_SANDBOX)
  cmake_path(NORMAL_PATH HIL_VCAN_SANDBOX)
endif()
cmake_path(GET HIL_VCAN_SANDBOX PARENT_PATH _hil_sandbox_dir)
add_test(NAME sandbox.socketcan
         COMMAND bash ${_hil_sandbox_dir}/tests/test-run-in-vcan-sandbox
                 --sandbox-script ${HIL_VCAN_SANDBOX} --gtest $<TARGET_FILE:test_socketcan>
                 --bench $<TARGET_FILE:bench_syscall>)
set_tests_properties(sandbox.socketcan PROPERTIES LABELS "sandbox;can" TIMEOUT 600 RUN_SERIAL TRUE
                     SKIP_RETURN_CODE 77)
