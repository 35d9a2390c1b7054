# hil_reproduce: the seed papers' results recomputed beside the papers' values (`hil reproduce`,
# docs/reproduce.md): the rows, their computations (fast: analysis and equations; flight: drills
# and manoeuvres on the lockstep SIL lane) and the report (reproduce.json, reproduce.html).
add_library(hil_reproduce src/analysis_rows.cpp src/seed003_rows.cpp src/flight_rows.cpp src/report.cpp)
target_include_directories(hil_reproduce PUBLIC include)
target_link_libraries(hil_reproduce PUBLIC hil_postrun nlohmann_json::nlohmann_json PRIVATE hil_core hil_config hil_launch hil_logs hil_idl hil_dds hil_warnings)

add_executable(test_reproduce tests/test_reproduce.cpp)
target_link_libraries(test_reproduce PRIVATE hil_reproduce hil_warnings GTest::gtest_main)
target_compile_definitions(test_reproduce PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
hil_gtest(test_reproduce quick reproduce)
