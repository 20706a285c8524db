# Python package `priortrack` (pybind11 module priortrack._priortrack + python/priortrack/*.py).
# Built with the normal build when pybind11 is found (Debian: python3-pybind11, python3-dev);
# PRIORTRACK_PYTHON is ON by default then. The package is assembled in <build>/python/priortrack,
# so PYTHONPATH=<build>/python imports it from the build tree; `cmake --install` puts it into
# the interpreter's site-packages (PRIORTRACK_PYTHON_INSTALL_DIR, relative to the prefix).
# The interpreter is /usr/bin/python3 when present (Debian's, which the python3-* packages
# serve), else the first python3 on PATH; override with -DPython3_EXECUTABLE=...
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the priortrack module")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
set(_python_default OFF)
# In a sanitizer build the tests preload the sanitizer runtimes into the interpreter
# (tests/python/CMakeLists.txt).
if(Python3_FOUND AND pybind11_FOUND)
  set(_python_default ON)
endif()
option(PRIORTRACK_PYTHON "Build the Python package priortrack (needs pybind11 and Python 3 headers)" ${_python_default})
if(NOT PRIORTRACK_PYTHON)
  message(STATUS "priortrack Python package: off (pybind11 ${pybind11_FOUND}, Python3 ${Python3_FOUND})")
  return()
endif()
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "PRIORTRACK_PYTHON is ON but pybind11 was not found (Debian: apt-get install python3-pybind11 python3-dev)")
endif()
message(STATUS "priortrack Python package: ${Python3_EXECUTABLE} (Python ${Python3_VERSION}), pybind11 ${pybind11_VERSION}")

set(PRIORTRACK_PYTHON_PACKAGE_DIR "${PROJECT_BINARY_DIR}/python/priortrack" CACHE INTERNAL "")
pybind11_add_module(priortrack_python MODULE src/module.cpp)
set_target_properties(priortrack_python PROPERTIES OUTPUT_NAME _priortrack
  LIBRARY_OUTPUT_DIRECTORY "${PRIORTRACK_PYTHON_PACKAGE_DIR}")
target_link_libraries(priortrack_python PRIVATE priortrack nlohmann_json::nlohmann_json)
target_include_directories(priortrack_python PRIVATE ${PROJECT_SOURCE_DIR}/src)
# The pure-Python part of the package next to the module.
file(GLOB _py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/priortrack/*.py)
set(_py_outputs "")
foreach(src IN LISTS _py_sources)
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${PRIORTRACK_PYTHON_PACKAGE_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${PRIORTRACK_PYTHON_PACKAGE_DIR}/${name}
    DEPENDS ${src} COMMENT "priortrack python: ${name}")
  list(APPEND _py_outputs ${PRIORTRACK_PYTHON_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(priortrack_python_files ALL DEPENDS ${_py_outputs})
add_dependencies(priortrack_python priortrack_python_files)

set(PRIORTRACK_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages" CACHE STRING
    "site-packages folder of the Python package, relative to CMAKE_INSTALL_PREFIX (Debian: /usr/local/lib/python3.X/dist-packages)")
install(TARGETS priortrack_python LIBRARY DESTINATION ${PRIORTRACK_PYTHON_INSTALL_DIR}/priortrack COMPONENT python)
install(FILES ${_py_sources} DESTINATION ${PRIORTRACK_PYTHON_INSTALL_DIR}/priortrack COMPONENT python)
