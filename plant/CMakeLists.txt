# hil_plant: the Bullet physics plant (double-precision Bullet, kept out of the public header).
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)

add_library(hil_plant src/bullet_plant.cpp)
target_include_directories(hil_plant PUBLIC include)
target_link_libraries(hil_plant PUBLIC hil_core PRIVATE PkgConfig::BULLET hil_warnings)

add_executable(test_plant tests/test_bullet_plant.cpp)
target_link_libraries(test_plant PRIVATE hil_plant hil_core hil_warnings GTest::gtest_main)
hil_gtest(test_plant quick plant)

# The plant process' logic (the main() is in nodes/).
add_library(hil_plant_node node/plant_node.cpp node/rotor_actuation.cpp)
target_include_directories(hil_plant_node PUBLIC node/include)
target_link_libraries(hil_plant_node PUBLIC hil_config hil_node hil_plant hil_motor_wiring hil_core PRIVATE nlohmann_json::nlohmann_json hil_warnings)

# The HIL motor wiring: virtual ESC -> plant, the propeller's speed at every physics substep.
add_library(hil_motor_wiring wiring/src/motor_wiring.cpp)
target_include_directories(hil_motor_wiring PUBLIC wiring/include)
target_link_libraries(hil_motor_wiring PRIVATE hil_warnings)

add_executable(test_motor_wiring wiring/tests/test_motor_wiring.cpp)
target_link_libraries(test_motor_wiring PRIVATE hil_motor_wiring hil_warnings GTest::gtest_main)
hil_gtest(test_motor_wiring quick plant)
