# can_bridge/: the flight side of DroneCAN over SocketCAN (docs/dronecan.md). The virtual
# ESCs it drives, the emulated hardware, are in hardware/virtual_esc/.
#   codec/      DroneCAN (UAVCAN v0) encode/decode and transfer reassembly, no I/O
#   bus/        the CanBus interface, the in-memory bus (tests), the drills' CAN fault link
#   socketcan/  raw CAN sockets (a CanBus)
#   bridge/     the bridge's logic and its process' loop
add_subdirectory(codec)
add_subdirectory(bus)
add_subdirectory(socketcan)

add_library(hil_can_bridge_core bridge/src/bridge.cpp bridge/src/bus_record.cpp)
target_include_directories(hil_can_bridge_core PUBLIC bridge/include)
target_link_libraries(hil_can_bridge_core PUBLIC hil_can_codec PRIVATE hil_core hil_warnings)

# The bridge against the virtual ESCs (hardware/virtual_esc) in one process.
add_executable(test_can_bridge bridge/tests/test_bridge.cpp bridge/tests/test_bridge_on_bus.cpp)
target_link_libraries(test_can_bridge PRIVATE hil_can_bridge_core hil_can_bus hil_virtual_esc hil_warnings GTest::gtest_main)
target_include_directories(test_can_bridge PRIVATE ${PROJECT_SOURCE_DIR}/core/tests)  # tilt_hex_rotor.hpp
hil_gtest(test_can_bridge quick can)

# The node process' logic (main in nodes/).
add_library(hil_bridge_node bridge/src/bridge_node.cpp)
target_include_directories(hil_bridge_node PUBLIC bridge/include)
# The program's version, in the bridge's GetNodeInfo answer.
target_compile_definitions(hil_bridge_node PRIVATE HIL_VERSION_MAJOR=${PROJECT_VERSION_MAJOR} HIL_VERSION_MINOR=${PROJECT_VERSION_MINOR})
target_link_libraries(hil_bridge_node PUBLIC hil_config hil_node hil_can_bridge_core hil_can_bus PRIVATE hil_socketcan hil_dds nlohmann_json::nlohmann_json hil_warnings)

# The bridge node and six virtual ESC nodes in one process (framework ports and clock in
# memory, the in-memory CAN bus): the lockstep cases of the sandbox, in milliseconds.
add_executable(test_bridge_node bridge/tests/test_bridge_node.cpp)
target_compile_definitions(test_bridge_node PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
target_link_libraries(test_bridge_node PRIVATE hil_bridge_node hil_esc_node hil_warnings GTest::gtest_main)
hil_gtest(test_bridge_node quick can)
