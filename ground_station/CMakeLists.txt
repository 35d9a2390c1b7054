# The ground station process' logic (the main() is in nodes/).
add_library(hil_ground_station src/ground_station.cpp)
target_include_directories(hil_ground_station PUBLIC include)
target_link_libraries(hil_ground_station PUBLIC hil_config PRIVATE hil_dds hil_logs hil_warnings)
target_compile_definitions(hil_ground_station PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
