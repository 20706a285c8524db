# The 3D viewer page in headless Chromium (label viewer): pytest with /usr/bin/python3.
find_program(PRIORTRACK_PYTEST_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(PRIORTRACK_PYTEST_PYTHON)
  add_test(NAME viewer.browser
    COMMAND ${PRIORTRACK_PYTEST_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(viewer.browser PROPERTIES LABELS viewer TIMEOUT 400
    ENVIRONMENT "PRIORTRACK_CLI=$<TARGET_FILE:priortrack_cli>")
endif()
