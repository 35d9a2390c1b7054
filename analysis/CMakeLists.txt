# hil_analysis: the actuation analysis as a report (JSON) and generator sweeps, for the CLI,
# the campaign and the reproduction; the analysis itself is in core/.
add_library(hil_analysis src/analysis_json.cpp src/sweep.cpp)
target_include_directories(hil_analysis PUBLIC include)
target_link_libraries(hil_analysis PUBLIC hil_config hil_core nlohmann_json::nlohmann_json PRIVATE hil_warnings)
