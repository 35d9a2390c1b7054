# can_bridge/: DroneCAN over SocketCAN (docs/dronecan.md).
#   codec/      DroneCAN (UAVCAN v0) encode/decode and transfer reassembly, no I/O
#   socketcan/  raw CAN sockets
#   esc/        the virtual ESC's logic (frames in, frames out)
add_subdirectory(codec)
add_subdirectory(socketcan)

add_library(hil_can_io INTERFACE)
target_include_directories(hil_can_io INTERFACE io/include)
target_link_libraries(hil_can_io INTERFACE hil_can_codec hil_socketcan)

add_library(hil_virtual_esc esc/src/virtual_esc.cpp)
target_include_directories(hil_virtual_esc PUBLIC esc/include)
target_link_libraries(hil_virtual_esc PUBLIC hil_can_codec hil_core PRIVATE hil_warnings)

add_executable(test_virtual_esc esc/tests/test_virtual_esc.cpp esc/tests/test_esc_errors.cpp)
target_link_libraries(test_virtual_esc PRIVATE hil_virtual_esc hil_warnings GTest::gtest_main)
hil_gtest(test_virtual_esc quick can)

add_library(hil_can_bridge_core bridge/src/bridge.cpp bridge/src/bus_record.cpp)
target_include_directories(hil_can_bridge_core PUBLIC bridge/include)
target_link_libraries(hil_can_bridge_core PUBLIC hil_can_codec PRIVATE hil_warnings)

add_executable(test_can_bridge bridge/tests/test_bridge.cpp)
target_link_libraries(test_can_bridge PRIVATE hil_can_bridge_core hil_virtual_esc hil_warnings GTest::gtest_main)
hil_gtest(test_can_bridge quick can)

# The node processes' logic (mains in nodes/).
add_library(hil_esc_node esc/src/esc_node.cpp)
target_include_directories(hil_esc_node PUBLIC esc/include)
target_link_libraries(hil_esc_node PUBLIC hil_config PRIVATE hil_virtual_esc hil_motor_wiring hil_can_io hil_core nlohmann_json::nlohmann_json hil_warnings)

add_library(hil_bridge_node bridge/src/bridge_node.cpp)
target_include_directories(hil_bridge_node PUBLIC bridge/include)
target_link_libraries(hil_bridge_node PUBLIC hil_config PRIVATE hil_can_bridge_core hil_can_io hil_dds nlohmann_json::nlohmann_json hil_warnings)
