# hil_replay: `hil replay RUN` (replay.hpp): play a recorded run back onto DDS, re-run it from
# what its log holds and compare (rerun.hpp), replay one node against its recorded inputs, put its CAN
# frames back on a bus. The log's attachments (run_source.hpp) make a lone run.hlog enough.
add_library(hil_replay src/run_source.cpp src/log_compare.cpp src/play.cpp src/rerun.cpp src/node_replay.cpp src/node_replay_report.cpp
            src/bus_replay.cpp)
target_include_directories(hil_replay PUBLIC include)
target_link_libraries(hil_replay PUBLIC hil_config hil_logs hil_socketcan nlohmann_json::nlohmann_json
                      PRIVATE hil_core hil_logs_export hil_idl hil_dds hil_node hil_launch hil_postrun
                      hil_controller_node hil_plant_node yaml-cpp hil_warnings)
target_compile_definitions(hil_replay PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}" HIL_VERSION="${PROJECT_VERSION}")

# Node replay in-process: a closed loop recorded on a MemoryBus, one node replayed against it
# (and the command, cli/node_replay_command, on a run directory).
add_executable(test_node_replay tests/test_node_replay.cpp)
target_link_libraries(test_node_replay PRIVATE hil_replay hil_node_replay_command hil_plant_node hil_controller_node hil_logs hil_idl hil_dds hil_node
                      hil_warnings GTest::gtest_main)
target_compile_definitions(test_node_replay PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
hil_gtest(test_node_replay quick replay)
# Node replay end to end: the SIL default drill flown by the real processes, then replayed.
add_executable(test_node_replay_cli tests/test_node_replay_cli.cpp)
target_include_directories(test_node_replay_cli PRIVATE ${HIL_SOURCE_DIR}/tests)
target_link_libraries(test_node_replay_cli PRIVATE hil_logs hil_idl hil_dds nlohmann_json::nlohmann_json hil_warnings GTest::gtest_main)
target_compile_definitions(test_node_replay_cli PRIVATE HIL_BINARY="$<TARGET_FILE:hil>" HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
add_dependencies(test_node_replay_cli hil)
hil_gtest(test_node_replay_cli sim multiprocess replay)

# Play and bus replay end to end, through the real `hil` binary (play: a ground station
# process records what is played; bus: candump in the vcan sandbox captures what is sent).
foreach(t test_replay_play test_replay_bus)
  add_executable(${t} tests/${t}.cpp)
  target_include_directories(${t} PRIVATE ${HIL_SOURCE_DIR}/tests)
  target_link_libraries(${t} PRIVATE hil_logs hil_idl hil_dds nlohmann_json::nlohmann_json hil_warnings GTest::gtest_main)
  target_compile_definitions(${t} PRIVATE HIL_BINARY="$<TARGET_FILE:hil>" HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
  add_dependencies(${t} hil)
endforeach()
hil_gtest(test_replay_play sim multiprocess replay)
hil_gtest(test_replay_bus sim sandbox can replay)

# Rerun pieces in process: the run source (attachments, --set), the log comparison, and the
# re-run's and the bus replay's library steps.
add_executable(test_rerun_unit tests/test_run_source.cpp tests/test_log_compare.cpp tests/test_rerun_bus_api.cpp)
target_link_libraries(test_rerun_unit PRIVATE hil_replay hil_config hil_logs hil_idl hil_warnings GTest::gtest_main)
target_compile_definitions(test_rerun_unit PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
hil_gtest(test_rerun_unit quick replay)
