# The `hil` command-line tool: parses options, calls the libraries (launch/, postrun/, core/,
# logs/) and prints.
add_executable(hil main.cpp analyze_command.cpp fly_command.cpp bench_command.cpp drill_command.cpp campaign_command.cpp
               replay_command.cpp view_command.cpp security_command.cpp
               node_command.cpp runs_command.cpp)
target_link_libraries(hil PRIVATE hil_config hil_core hil_dds hil_node hil_log_command hil_launch hil_in_process hil_postrun hil_replay hil_view CLI11::CLI11 yaml-cpp
                      nlohmann_json::nlohmann_json hil_warnings)
target_compile_definitions(hil PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}" HIL_VERSION="${PROJECT_VERSION}")
# The node binaries sit beside `hil`; building hil builds them.
add_dependencies(hil hil-plant hil-controller hil-ground-station hil-can-bridge hil-virtual-esc hil-segment-agent)
