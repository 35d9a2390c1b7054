# The virtual ESC (docs/dronecan.md): its logic (frames in, frames out; hil_virtual_esc) and
# its process' loop over a CanBus and the motor wiring (hil_esc_node; main in nodes/).
add_library(hil_virtual_esc src/virtual_esc.cpp)
target_include_directories(hil_virtual_esc PUBLIC include)
target_link_libraries(hil_virtual_esc PUBLIC hil_can_codec hil_core PRIVATE hil_warnings)

add_executable(test_virtual_esc tests/test_virtual_esc.cpp tests/test_esc_errors.cpp tests/test_esc_services.cpp)
target_link_libraries(test_virtual_esc PRIVATE hil_virtual_esc hil_warnings GTest::gtest_main)
target_include_directories(test_virtual_esc PRIVATE ${PROJECT_SOURCE_DIR}/core/tests)  # tilt_hex_rotor.hpp
hil_gtest(test_virtual_esc quick can)

add_library(hil_esc_node src/esc_node.cpp)
target_include_directories(hil_esc_node PUBLIC include)
target_link_libraries(hil_esc_node PUBLIC hil_config hil_node hil_virtual_esc hil_motor_wiring hil_can_bus PRIVATE hil_socketcan hil_core nlohmann_json::nlohmann_json hil_warnings)
# GetNodeInfo's software_version: the program's.
target_compile_definitions(hil_esc_node PRIVATE HIL_VERSION_MAJOR=${PROJECT_VERSION_MAJOR} HIL_VERSION_MINOR=${PROJECT_VERSION_MINOR})
