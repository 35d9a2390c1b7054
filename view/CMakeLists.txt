# hil_view: the live view of a run (docs/view.md): frames and events from the run log
# (frames.hpp pure, run_feed.hpp follows the log), a small HTTP server on 127.0.0.1 and the
# page in web/ (three.js and dygraphs from Debian's packages).
add_library(hil_view src/frames.cpp src/run_feed.cpp src/http_server.cpp src/view_server.cpp)
target_include_directories(hil_view PUBLIC include)
target_link_libraries(hil_view PUBLIC hil_config hil_logs hil_idl hil_core PRIVATE hil_dds hil_can_codec
                      nlohmann_json::nlohmann_json hil_warnings)
target_compile_definitions(hil_view PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")

# In process: frames from a log written here, the HTTP server over loopback.
add_executable(test_view_unit tests/test_frames.cpp tests/test_http_server.cpp)
target_include_directories(test_view_unit PRIVATE ${HIL_SOURCE_DIR}/tests)
target_link_libraries(test_view_unit PRIVATE hil_view hil_logs hil_idl hil_config nlohmann_json::nlohmann_json hil_warnings
                      GTest::gtest_main)
target_compile_definitions(test_view_unit PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
hil_gtest(test_view_unit quick view)
