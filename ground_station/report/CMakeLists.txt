# hil_report: self-contained HTML report pages (inline SVG plots) for fault-drill runs. Pure.
add_library(hil_report src/html.cpp src/events.cpp)
target_include_directories(hil_report PUBLIC include)
target_link_libraries(hil_report PRIVATE hil_warnings)

add_executable(test_report_html tests/test_html.cpp tests/test_events.cpp)
target_link_libraries(test_report_html PRIVATE hil_report hil_warnings GTest::gtest_main)
hil_gtest(test_report_html quick report)
