# Thin main()s of the node processes; the logic is in the libraries they link.
add_executable(hil-controller controller_main.cpp)
target_link_libraries(hil-controller PRIVATE hil_controller_node hil_config CLI11::CLI11 hil_warnings)

add_executable(hil-plant plant_main.cpp)
target_link_libraries(hil-plant PRIVATE hil_plant_node hil_config CLI11::CLI11 hil_warnings)

add_executable(hil-ground-station ground_station_main.cpp)
target_link_libraries(hil-ground-station PRIVATE hil_ground_station hil_config CLI11::CLI11 hil_warnings)

add_executable(hil-virtual-esc virtual_esc_main.cpp)
target_link_libraries(hil-virtual-esc PRIVATE hil_esc_node hil_config CLI11::CLI11 hil_warnings)

add_executable(hil-segment-agent segment_agent_main.cpp)
target_link_libraries(hil-segment-agent PRIVATE hil_launch CLI11::CLI11 hil_warnings)

add_executable(hil-can-bridge can_bridge_main.cpp)
target_link_libraries(hil-can-bridge PRIVATE hil_bridge_node hil_config CLI11::CLI11 hil_warnings)

# The node logic of plant and controller in one process (node framework, in-memory bus).
add_executable(test_node_logic tests/test_node_logic.cpp)
target_link_libraries(test_node_logic PRIVATE hil_plant_node hil_controller_node hil_warnings GTest::gtest_main)
target_compile_definitions(test_node_logic PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
hil_gtest(test_node_logic quick node)
