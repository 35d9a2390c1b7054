# The ground station node (the main() is in nodes/).
add_library(hil_ground_station src/ground_station.cpp)
target_include_directories(hil_ground_station PUBLIC include)
target_link_libraries(hil_ground_station PUBLIC hil_config hil_node hil_logs PRIVATE hil_dds hil_warnings)
target_compile_definitions(hil_ground_station PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")

add_executable(test_ground_station tests/test_ground_station.cpp)
target_link_libraries(test_ground_station PRIVATE hil_ground_station hil_node hil_logs hil_warnings GTest::gtest_main)
hil_gtest(test_ground_station quick ground_station)
