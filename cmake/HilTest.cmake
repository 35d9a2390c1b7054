# hil_gtest(<target> <label>...): register a GoogleTest executable's tests with ctest and
# give every discovered test all the labels. (CMake 3.25's gtest_discover_tests flattens a
# list passed through PROPERTIES, so the labels are set on the discovered test list.)
function(hil_gtest target)
  set(labels ${ARGN})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 30)
  # Multi-process flights and browser tests run alone: on 2 cores they must not compete.
  set(serial FALSE)
  if("sim" IN_LIST labels OR "browser" IN_LIST labels)
    set(serial TRUE)
  endif()
  set(file ${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake)
  file(WRITE ${file} "set_tests_properties(\${${target}_TESTS} PROPERTIES LABELS \"${labels}\" TIMEOUT 900 RUN_SERIAL ${serial})\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${file})
endfunction()
