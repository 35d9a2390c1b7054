# The controller process' logic (the main() is in nodes/).
add_library(hil_controller_node src/controller_node.cpp)
target_include_directories(hil_controller_node PUBLIC include)
target_link_libraries(hil_controller_node PUBLIC hil_config hil_core hil_node PRIVATE nlohmann_json::nlohmann_json hil_warnings)
