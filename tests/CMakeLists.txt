# Tests that run the real `hil` binary as a user would: multi-process flights, drills, the
# vcan sandbox. hil_binary_test(<name> <label>...) builds tests/<name>.cpp against the built
# `hil` (HIL_BINARY) and the source tree (HIL_SOURCE_DIR), with the given ctest labels.
function(hil_binary_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json hil_warnings GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE HIL_BINARY="$<TARGET_FILE:hil>" HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
  add_dependencies(${name} hil)
  hil_gtest(${name} ${ARGN})
endfunction()

# `hil analyze` end to end (seconds).
hil_binary_test(test_cli_analyze quick cli)
# `hil reproduce` end to end on its fast rows (seconds).
hil_binary_test(test_cli_reproduce quick cli reproduce)
# Multi-process closed-loop runs (label "sim": minutes, not seconds).
hil_binary_test(test_fly sim multiprocess)
# HIL over DroneCAN in the vcan sandbox (label "sandbox": about a minute, one UML boot per run).
hil_binary_test(test_hil sim sandbox can)
# Its HilDrill.TheMinimalControllerHoversOverTheBus flies examples/minimal_controller (below).
set(HIL_MINIMAL_CONTROLLER_DIR ${CMAKE_BINARY_DIR}/examples/minimal_controller)
target_compile_definitions(test_hil PRIVATE MINIMAL_CONTROLLER="${HIL_MINIMAL_CONTROLLER_DIR}/minimal_controller")
# The field's DroneCAN tools on the bus (issue 27): a pydronecan master beside the virtual
# ESCs, pydronecan's node monitor on a lockstep HIL run (label "sandbox"; build/pyenv).
hil_binary_test(test_dronecan_tools sim sandbox can)
target_compile_definitions(test_dronecan_tools PRIVATE HIL_PYTHON="${HIL_PYTHON}")
add_dependencies(test_dronecan_tools hil-virtual-esc)
# Fault drills and campaigns (SIL: label "sim").
hil_binary_test(test_drill sim multiprocess drill)
# One machine shared by users and runs: a second user's drill after root's, nothing left in
# /tmp and /dev/shm after a drill or a SIGKILLed run (label "sim"; the checks need root).
hil_binary_test(test_shared_machine sim multiprocess cli)
# DDS Security (issue 16): secure runs with intruders on their domain, a capture of the traffic.
hil_binary_test(test_secure sim multiprocess security)
# Nodes spread over three network namespaces joined by veth pairs, started with `hil node`.
hil_binary_test(test_multihost sim multiprocess security)
# Real time that tells the truth: deadline misses, a CPU hog, the ground, the sandbox refusal.
hil_binary_test(test_realtime sim multiprocess)
# `hil replay --rerun`: recorded runs flown again from their logs and compared (label "sim").
hil_binary_test(test_replay sim multiprocess replay)
target_link_libraries(test_replay PRIVATE hil_logs)
# The same for a HIL drill, in the vcan sandbox (label "sandbox": two sandbox sessions, 3.4 min here).
hil_binary_test(test_replay_hil sim sandbox can replay)

# The WebDriver client for tests that look at a page (tests/webdriver.hpp: chromedriver and a
# headless Chromium, Debian's chromium and chromium-driver, which ./hil installs), and its own
# test against a page this test serves. Label "browser", run alone: each test starts Chromium.
add_library(hil_webdriver STATIC webdriver.cpp)
target_link_libraries(hil_webdriver PUBLIC nlohmann_json::nlohmann_json PRIVATE hil_warnings)
target_include_directories(hil_webdriver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(test_webdriver test_webdriver.cpp)
target_link_libraries(test_webdriver PRIVATE hil_webdriver hil_warnings GTest::gtest_main)
hil_gtest(test_webdriver browser)
# The live view in headless Chromium: a SIL drill watched live, a recorded run sought.
hil_binary_test(test_view sim browser view)
target_link_libraries(test_view PRIVATE hil_webdriver)

# Your controller in the loop (docs/controller.md): the examples are projects of their own,
# built apart from this build as a user would (tests/build_example.cmake, a ctest fixture),
# then flown through --controller and `controller:` (label "sim").
add_test(NAME examples.build_minimal_controller
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${HIL_SOURCE_DIR}/examples/minimal_controller
                 -DBINARY_DIR=${HIL_MINIMAL_CONTROLLER_DIR} -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/build_example.cmake)
set_tests_properties(examples.build_minimal_controller PROPERTIES FIXTURES_SETUP hil_examples LABELS "sim;examples" TIMEOUT 900)
hil_binary_test(test_controller sim multiprocess drill examples)
# A controller that writes a topic it does not own (Controller.AnIntruderIsNamedAndTheDrillLost).
add_executable(intruding_controller intruding_controller.cpp)
target_link_libraries(intruding_controller PRIVATE hil_idl hil_warnings)
add_dependencies(test_controller intruding_controller hil-controller)
target_compile_definitions(test_controller PRIVATE MINIMAL_CONTROLLER="${HIL_MINIMAL_CONTROLLER_DIR}/minimal_controller"
                                                  INTRUDING_CONTROLLER="$<TARGET_FILE:intruding_controller>")
# Its tests need the fixture (written after hil_gtest's own include file, which names them).
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_controller_fixture.cmake
     "set_tests_properties(\${test_controller_TESTS} PROPERTIES FIXTURES_REQUIRED hil_examples)\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/test_controller_fixture.cmake)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_hil_fixture.cmake
     "set_tests_properties(HilDrill.TheMinimalControllerHoversOverTheBus PROPERTIES FIXTURES_REQUIRED hil_examples)\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/test_hil_fixture.cmake)

# The in-process lane (--in-process) against the DDS lane: the same samples, byte for byte
# (label "sim"); its refusals.
hil_binary_test(test_in_process sim multiprocess drill)
target_link_libraries(test_in_process PRIVATE hil_logs hil_replay)
