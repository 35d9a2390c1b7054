# The ground station node (the main() is in nodes/).
add_library(hil_ground_station src/ground_station.cpp)
target_include_directories(hil_ground_station PUBLIC include)
target_link_libraries(hil_ground_station PUBLIC hil_config hil_node hil_logs PRIVATE hil_dds hil_warnings)
# The program version the log's `version` attachment names: the project version, and the
# commit as `git describe` gives it at build time (cmake/GitVersion.cmake).
set(HIL_GIT_VERSION_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_target(hil_git_version
                  COMMAND ${CMAKE_COMMAND} -DSRC=${HIL_SOURCE_DIR} -DOUT=${HIL_GIT_VERSION_DIR}/hil_git_version.hpp -P
                          ${HIL_SOURCE_DIR}/cmake/GitVersion.cmake
                  BYPRODUCTS ${HIL_GIT_VERSION_DIR}/hil_git_version.hpp VERBATIM)
add_dependencies(hil_ground_station hil_git_version)
target_include_directories(hil_ground_station PRIVATE ${HIL_GIT_VERSION_DIR})
target_compile_definitions(hil_ground_station PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}" HIL_VERSION="${PROJECT_VERSION}")

add_executable(test_ground_station tests/test_ground_station.cpp)
target_link_libraries(test_ground_station PRIVATE hil_ground_station hil_node hil_logs hil_warnings GTest::gtest_main)
target_compile_definitions(test_ground_station PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
hil_gtest(test_ground_station quick ground_station)
