# python/: hil_log, the Python reader of run logs (pip install ./python). Its tests run with
# build/pyenv (HIL_PYTHON, numpy: tests/python-requirements.txt), which `./hil test` makes.
#   python_hil_log_basics          errors naming the file, `pip install` (label quick)
#   python_hil_log_against_export  a SIL drill's log read by hil_log and by `hil log export`,
#                                  in formats 1.2, 1.1, 1.0 and damaged (label sim: ~1 min)
set(env HIL_BINARY=$<TARGET_FILE:hil> HIL_LOG_RELAYOUT=$<TARGET_FILE:log_relayout>
        HIL_PYTHON_SOURCE=${CMAKE_CURRENT_SOURCE_DIR} PYTHONDONTWRITEBYTECODE=1)
foreach(suite basics against_export)
  if(suite STREQUAL "basics")
    set(cls Basics)
    set(labels "quick;logs;python")
    set(serial FALSE)
  else()
    set(cls AgainstExport)
    set(labels "sim;logs;python")
    set(serial TRUE)
  endif()
  add_test(NAME python_hil_log_${suite}
           COMMAND ${HIL_PYTHON} -m unittest -v test_hil_log.${cls}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_hil_log_${suite} PROPERTIES LABELS "${labels}" TIMEOUT 900 RUN_SERIAL ${serial}
                       ENVIRONMENT "${env}")
endforeach()
