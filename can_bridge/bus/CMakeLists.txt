# hil_can_bus: the CanBus interface (one frame type, hil::can::Frame, from the codec to the
# bus), the in-memory bus for in-process tests, and the CAN fault link of the drills.
add_library(hil_can_bus src/can_bus.cpp src/memory_can_bus.cpp src/can_fault_link.cpp)
target_include_directories(hil_can_bus PUBLIC include)
target_link_libraries(hil_can_bus PUBLIC hil_can_codec PRIVATE hil_warnings)

add_executable(test_can_bus tests/test_memory_can_bus.cpp tests/test_can_fault_link.cpp)
target_link_libraries(test_can_bus PRIVATE hil_can_bus hil_warnings GTest::gtest_main)
hil_gtest(test_can_bus quick can)
