# hil_dds: loopback-only participants, typed readers/writers, topic names and QoS, and the
# DDS Security files of a participant (security.hpp).
add_library(hil_dds src/dds.cpp src/latency.cpp src/raw_writer.cpp src/security.cpp src/thread_id_cache.cpp)
target_include_directories(hil_dds PUBLIC include)
find_package(OpenSSL REQUIRED)
target_link_libraries(hil_dds PUBLIC hil_idl fastrtps PRIVATE OpenSSL::Crypto ${CMAKE_DL_LIBS} hil_warnings)
target_compile_definitions(hil_dds PRIVATE HIL_DDS_PROFILE="${CMAKE_CURRENT_SOURCE_DIR}/loopback_profile.xml")

add_executable(test_dds tests/test_dds.cpp)
target_link_libraries(test_dds PRIVATE hil_dds hil_warnings GTest::gtest_main)
hil_gtest(test_dds quick dds)
