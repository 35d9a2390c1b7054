# hil_node: the node framework (typed ports on DDS or in memory, the wiring table, the
# lifecycle and the runner) that every node process is built on.
add_library(hil_node src/node.cpp src/wiring.cpp src/in_process.cpp src/progress.cpp)
target_include_directories(hil_node PUBLIC include)
target_link_libraries(hil_node PUBLIC hil_dds hil_idl hil_config nlohmann_json::nlohmann_json PRIVATE hil_warnings)

add_executable(test_node tests/test_node.cpp)
target_link_libraries(test_node PRIVATE hil_node hil_warnings GTest::gtest_main)
hil_gtest(test_node quick node)
