# logs/: the run log, an append-only binary file per run (format: FORMAT.md). Targets:
#   hil_logs         writer, reader, summary (no DDS: zlib's crc32, libzstd for format 1.2 chunks)
#   hil_logs_export  CDR decoders by type (hil_idl) and CSV export
#   test_logs        unit tests (ctest labels: quick, logs)
#   bench_run_log    write/read throughput (not a test; run by hand)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)  # Debian: libzstd-dev

add_library(hil_logs
  src/record_codec.cpp
  src/run_log_writer.cpp
  src/run_log_reader.cpp
  src/summary.cpp)
target_include_directories(hil_logs PUBLIC include PRIVATE src)
target_link_libraries(hil_logs PUBLIC Threads::Threads PRIVATE ZLIB::ZLIB PkgConfig::ZSTD hil_warnings)

add_library(hil_logs_export
  src/decoders.cpp
  src/csv_export.cpp
  src/can_frames.cpp)
target_link_libraries(hil_logs_export PUBLIC hil_logs hil_idl PRIVATE hil_warnings)

add_executable(test_logs
  tests/test_run_log.cpp
  tests/test_damage.cpp
  tests/test_crash_append.cpp
  tests/test_export.cpp
  tests/test_can_frames.cpp
  tests/test_attachments.cpp
  tests/test_chunks.cpp
  tests/test_fields.cpp)
# src/: the tests also poke at the byte-level format.
target_include_directories(test_logs PRIVATE src)
# hil_log_command (cli/): two of these tests also check what `hil log info` prints.
target_link_libraries(test_logs PRIVATE hil_log_command hil_logs_export ZLIB::ZLIB PkgConfig::ZSTD hil_warnings GTest::gtest_main)
# The field tables are checked against the IDL files.
target_compile_definitions(test_logs PRIVATE HIL_SOURCE_DIR="${HIL_SOURCE_DIR}")
hil_gtest(test_logs quick logs)  # cmake/HilTest.cmake

add_executable(bench_run_log bench/bench_run_log.cpp)
target_link_libraries(bench_run_log PRIVATE hil_logs_export hil_warnings)

# A test tool: a log written again in the layout of format 1.0, 1.1 or 1.2 (python/tests).
add_executable(log_relayout tests/log_relayout.cpp)
target_link_libraries(log_relayout PRIVATE hil_logs ZLIB::ZLIB hil_warnings)
