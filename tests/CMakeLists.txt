# Tests that run the real `hil` binary as a user would (multi-process and sandbox tests
# of later issues live here too).
add_executable(test_cli_analyze test_cli_analyze.cpp)
target_link_libraries(test_cli_analyze PRIVATE nlohmann_json::nlohmann_json hil_warnings GTest::gtest_main)
target_compile_definitions(test_cli_analyze PRIVATE HIL_BINARY="$<TARGET_FILE:hil>" HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
add_dependencies(test_cli_analyze hil)
hil_gtest(test_cli_analyze quick cli)

# Multi-process closed-loop runs (label "sim": minutes, not seconds).
add_executable(test_fly test_fly.cpp)
target_link_libraries(test_fly PRIVATE nlohmann_json::nlohmann_json hil_warnings GTest::gtest_main)
target_compile_definitions(test_fly PRIVATE HIL_BINARY="$<TARGET_FILE:hil>")
add_dependencies(test_fly hil)
hil_gtest(test_fly sim multiprocess)

# HIL over DroneCAN in the vcan sandbox (label "sandbox": about a minute, one UML boot per run).
add_executable(test_hil test_hil.cpp)
target_link_libraries(test_hil PRIVATE nlohmann_json::nlohmann_json hil_warnings GTest::gtest_main)
target_compile_definitions(test_hil PRIVATE HIL_BINARY="$<TARGET_FILE:hil>" HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
add_dependencies(test_hil hil)
hil_gtest(test_hil sim sandbox can)

# Fault drills and campaigns (SIL: label "sim").
add_executable(test_drill test_drill.cpp)
target_link_libraries(test_drill PRIVATE nlohmann_json::nlohmann_json hil_warnings GTest::gtest_main)
target_compile_definitions(test_drill PRIVATE HIL_BINARY="$<TARGET_FILE:hil>" HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
add_dependencies(test_drill hil)
hil_gtest(test_drill sim multiprocess drill)

# One machine shared by users and runs: a second user's drill after root's, nothing left in
# /tmp and /dev/shm after a drill or a SIGKILLed run (label "sim"; the checks need root).
add_executable(test_shared_machine test_shared_machine.cpp)
target_link_libraries(test_shared_machine PRIVATE nlohmann_json::nlohmann_json hil_warnings GTest::gtest_main)
target_compile_definitions(test_shared_machine PRIVATE HIL_BINARY="$<TARGET_FILE:hil>" HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
add_dependencies(test_shared_machine hil)
hil_gtest(test_shared_machine sim multiprocess cli)

# Real time that tells the truth: deadline misses, a CPU hog, the ground, the sandbox refusal.
add_executable(test_realtime test_realtime.cpp)
target_link_libraries(test_realtime PRIVATE nlohmann_json::nlohmann_json hil_warnings GTest::gtest_main)
target_compile_definitions(test_realtime PRIVATE HIL_BINARY="$<TARGET_FILE:hil>" HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
add_dependencies(test_realtime hil)
hil_gtest(test_realtime sim multiprocess)
