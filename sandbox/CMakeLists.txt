# libhil_uml_clock.so: a TSC clock preloaded into processes inside the UML vcan sandbox
# (sandbox/run-in-vcan-sandbox), where every kernel clock read costs ~40 us. x86-64 only.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_library(hil_uml_clock SHARED uml_clock/uml_clock.cpp)
  target_link_libraries(hil_uml_clock PRIVATE hil_warnings)
  set_target_properties(hil_uml_clock PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

  find_package(Threads REQUIRED)
  add_executable(test_uml_clock uml_clock/test_uml_clock.cpp)
  target_link_libraries(test_uml_clock PRIVATE hil_uml_clock hil_warnings Threads::Threads ${CMAKE_DL_LIBS} GTest::gtest_main)
  hil_gtest(test_uml_clock quick)
endif()

# bench_syscall: the cost of a system call and of a clock read (Google Benchmark; not a test,
# run by hand on the host or inside the sandbox).
find_package(benchmark REQUIRED)
add_executable(bench_syscall bench/bench_syscall.cpp)
target_link_libraries(bench_syscall PRIVATE benchmark::benchmark hil_warnings)
