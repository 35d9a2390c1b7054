# The `hil` command-line tool: every subcommand (options, printing, exit codes, output
# directories) is here; the work is in the libraries (launch/, postrun/, core/, logs/, replay/).
# `hil log` and `hil replay --node` are libraries of their own so that tests call them in
# process (cli/tests, replay/tests).
add_library(hil_log_command log_command.cpp)
target_include_directories(hil_log_command PUBLIC .)
target_link_libraries(hil_log_command PUBLIC CLI11::CLI11 PRIVATE hil_logs_export hil_warnings)
add_library(hil_node_replay_command node_replay_command.cpp)
target_include_directories(hil_node_replay_command PUBLIC .)
target_link_libraries(hil_node_replay_command PUBLIC hil_replay PRIVATE hil_config hil_launch hil_warnings)

add_executable(hil main.cpp analyze_command.cpp fly_command.cpp bench_command.cpp drill_command.cpp campaign_command.cpp
               replay_command.cpp rerun_command.cpp bus_replay_command.cpp view_command.cpp security_command.cpp reproduce_command.cpp
               node_command.cpp runs_command.cpp)
target_link_libraries(hil PRIVATE hil_analysis hil_config hil_core hil_dds hil_node hil_log_command hil_node_replay_command hil_launch hil_in_process hil_postrun hil_reproduce hil_replay hil_view CLI11::CLI11 yaml-cpp
                      nlohmann_json::nlohmann_json hil_warnings)
target_compile_definitions(hil PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}" HIL_VERSION="${PROJECT_VERSION}")
# The node binaries sit beside `hil`; building hil builds them.
add_dependencies(hil hil-plant hil-controller hil-ground-station hil-can-bridge hil-virtual-esc hil-segment-agent)

# `hil log` as the CLI runs it: parsing, output, exit codes (run logs written in the test).
add_executable(test_log_command tests/test_log_command.cpp)
target_include_directories(test_log_command PRIVATE ${HIL_SOURCE_DIR}/logs/tests)
target_link_libraries(test_log_command PRIVATE hil_log_command hil_logs_export hil_warnings GTest::gtest_main)
hil_gtest(test_log_command quick logs)
