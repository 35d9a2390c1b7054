# hil_postrun: what a finished run reports, from its run log and the nodes' stats: the run
# summary (summary.json), the drill's figures and verdict (report.json) and the self-contained
# HTML report page (report.html; html.hpp and events.hpp are pure), and a campaign's table of
# verdicts against the predictions (campaign.json, campaign.csv).
add_library(hil_postrun src/run_summary.cpp src/drill_report.cpp src/campaign_table.cpp src/html.cpp src/events.cpp src/fly_run.cpp src/run_dirs.cpp)
target_include_directories(hil_postrun PUBLIC include)
target_link_libraries(hil_postrun PUBLIC hil_config hil_launch nlohmann_json::nlohmann_json PRIVATE hil_in_process hil_core hil_logs hil_idl hil_dds yaml-cpp hil_warnings)

add_executable(test_postrun tests/test_html.cpp tests/test_events.cpp tests/test_drill_verdict.cpp tests/test_realtime_verdict.cpp tests/test_campaign_comparison.cpp tests/test_run_dirs.cpp)
target_link_libraries(test_postrun PRIVATE hil_postrun hil_warnings GTest::gtest_main)
hil_gtest(test_postrun quick postrun report)
