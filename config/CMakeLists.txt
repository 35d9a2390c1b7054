# hil_config: YAML configuration files -> validated core structs.
add_library(hil_config src/airframe_file.cpp src/run_config.cpp src/drill_file.cpp src/campaign_file.cpp src/controller_command.cpp src/loaded_run.cpp)
target_include_directories(hil_config PUBLIC include)
target_link_libraries(hil_config PUBLIC hil_core PRIVATE yaml-cpp hil_warnings)

add_executable(test_config tests/test_airframe_file.cpp tests/test_run_config.cpp tests/test_controller_command.cpp
                           tests/test_drill_file.cpp)
target_link_libraries(test_config PRIVATE hil_config hil_warnings GTest::gtest_main)
target_compile_definitions(test_config PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
hil_gtest(test_config quick config)
