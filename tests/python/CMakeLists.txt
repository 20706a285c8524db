# The Python package's tests (label python): pytest with the module's interpreter, the package
# from the build tree, the CLI beside it for the learn + track comparison.
# In a sanitizer build (PRIORTRACK_SANITIZE) the interpreter itself is not instrumented: the
# ASan and UBSan runtimes are preloaded for the module, and leak detection is off (the
# interpreter keeps its own allocations to the end).
set(PRIORTRACK_PYTHON_SANITIZER_ENV "")
if(PRIORTRACK_SANITIZE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan_runtime
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so OUTPUT_VARIABLE ubsan_runtime
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(PRIORTRACK_PYTHON_SANITIZER_ENV ";LD_PRELOAD=${asan_runtime}:${ubsan_runtime};ASAN_OPTIONS=detect_leaks=0")
endif()
if(TARGET priortrack_python)
  add_test(NAME python.api
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.api PROPERTIES LABELS python TIMEOUT 400
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PRIORTRACK_CLI=$<TARGET_FILE:priortrack_cli>${PRIORTRACK_PYTHON_SANITIZER_ENV}")
endif()
# The notebook-style example (learn, track, plot; the plot only where matplotlib is installed).
if(TARGET priortrack_python)
  add_test(NAME python.example
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/learn_track_plot.py ${CMAKE_CURRENT_BINARY_DIR}/example)
  set_tests_properties(python.example PROPERTIES LABELS python TIMEOUT 400 SKIP_RETURN_CODE 77
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python${PRIORTRACK_PYTHON_SANITIZER_ENV}")
endif()
