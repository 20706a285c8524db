# CTest script: installs the build tree into a scratch prefix, builds tests/install as a
# downstream project with find_package(priortrack), and runs it on a fixture.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -P check_install.cmake
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check_install.cmake: -D${var}=... is required")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install test: '${ARGN}' failed (${rc}):\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(f lib/cmake/priortrack/priortrackConfig.cmake include/priortrack/track/tracker.h bin/priortrack)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "install test: ${prefix}/${f} was not installed")
  endif()
endforeach()
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/install" -B "${WORK_DIR}/consumer" -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_PREFIX_PATH=${prefix}")
run(${CMAKE_COMMAND} --build "${WORK_DIR}/consumer")
run("${WORK_DIR}/consumer/consumer" "${SOURCE_DIR}/tests/fixtures/bvh/daz_style_crlf.bvh")
if(NOT last_output MATCHES "joints 24 frames 3 observed 3")
  message(FATAL_ERROR "install test: unexpected consumer output '${last_output}'")
endif()
message(STATUS "install test: ${last_output}")
# The readers alone, on a machine as if Ceres, OpenCV and OpenMP were absent (issue 12: a user
# of the body and file areas does not need the solver nor the image libraries).
run(${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/install/io_only" -B "${WORK_DIR}/io_consumer" -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON -DCMAKE_DISABLE_FIND_PACKAGE_OpenCV=ON
    -DCMAKE_DISABLE_FIND_PACKAGE_OpenMP=ON)
run(${CMAKE_COMMAND} --build "${WORK_DIR}/io_consumer")
run("${WORK_DIR}/io_consumer/io_consumer" "${SOURCE_DIR}/tests/fixtures/bvh/daz_style_crlf.bvh")
if(NOT last_output MATCHES "io only: joints 24 frames 3")
  message(FATAL_ERROR "install test: unexpected io consumer output '${last_output}'")
endif()
message(STATUS "install test: ${last_output}")
