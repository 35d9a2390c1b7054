# hil_launch: starting a run's processes and supervising them (process.hpp, session.hpp), the
# CAN segment in the vcan sandbox and its agent (can_segment.hpp), the
# drill's process-fault schedule (fault_scheduler.hpp, pure), DDS domain claims and stale
# shared memory (domain.hpp), the checks before a run (prepare.hpp) and a campaign's matrix
# of drills (campaign.hpp), the DDS Security directory (security_dir.hpp).
add_library(hil_launch src/process.cpp src/domain.cpp src/fault_scheduler.cpp src/session.cpp src/prepare.cpp src/campaign.cpp
  src/can_segment.cpp src/segment_agent.cpp src/security_dir.cpp)
target_include_directories(hil_launch PUBLIC include)
target_link_libraries(hil_launch PUBLIC hil_config hil_node PRIVATE hil_core hil_dds hil_socketcan hil_warnings)
target_compile_definitions(hil_launch PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")

# The in-process lane (--in-process): the node libraries themselves, not their processes.
add_library(hil_in_process src/in_process.cpp)
target_include_directories(hil_in_process PUBLIC include)
target_link_libraries(hil_in_process PUBLIC hil_launch hil_config PRIVATE hil_node hil_plant_node hil_controller_node hil_ground_station
                      hil_warnings)

add_executable(test_launch tests/test_fault_scheduler.cpp tests/test_can_segment.cpp tests/test_security_dir.cpp tests/test_placement.cpp)
target_link_libraries(test_launch PRIVATE hil_launch hil_dds hil_idl hil_warnings GTest::gtest_main)
hil_gtest(test_launch quick launch)
