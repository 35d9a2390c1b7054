# hil_core: the pure math of the product (Eigen + the Clp LP solver; no I/O, no DDS).
add_library(hil_core
  src/geometry.cpp
  src/allocation.cpp
  src/analysis.cpp
  src/linear_program.cpp
  src/limit_allocator.cpp
  src/controller.cpp
  src/failsafe.cpp
  src/motor.cpp
  src/reported_motor.cpp
  src/sensor.cpp
  src/rigid_body.cpp)
target_include_directories(hil_core PUBLIC include PRIVATE src)
target_link_libraries(hil_core PUBLIC PkgConfig::EIGEN3 PRIVATE PkgConfig::CLP hil_warnings)

add_executable(test_core
  tests/test_geometry.cpp
  tests/test_analysis.cpp
  tests/test_paper_results.cpp
  tests/test_controller.cpp
  tests/test_failsafe.cpp
  tests/test_limit_allocator.cpp
  tests/test_motor.cpp
  tests/test_reported_motor.cpp
  tests/test_sensor.cpp
  tests/test_rigid_body.cpp)
target_link_libraries(test_core PRIVATE hil_core hil_warnings GTest::gtest_main)
# test_limit_allocator checks the allocator against Clp through the private LP front end.
target_include_directories(test_core PRIVATE src)
hil_gtest(test_core quick core)
