# The ground station node (the main() is in nodes/).
add_library(hil_ground_station src/ground_station.cpp)
target_include_directories(hil_ground_station PUBLIC include)
target_link_libraries(hil_ground_station PUBLIC hil_config hil_node hil_logs PRIVATE hil_dds hil_warnings)
# The program version the log's `version` attachment names (git describe at configure time).
execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${HIL_SOURCE_DIR} OUTPUT_VARIABLE HIL_GIT_DESCRIBE
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT HIL_GIT_DESCRIBE)
  set(HIL_GIT_DESCRIBE "unknown")
endif()
target_compile_definitions(hil_ground_station PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}" HIL_VERSION="${PROJECT_VERSION}"
                                                      HIL_GIT_DESCRIBE="${HIL_GIT_DESCRIBE}")

add_executable(test_ground_station tests/test_ground_station.cpp)
target_link_libraries(test_ground_station PRIVATE hil_ground_station hil_node hil_logs hil_warnings GTest::gtest_main)
hil_gtest(test_ground_station quick ground_station)
