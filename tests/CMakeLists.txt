find_package(GTest REQUIRED)
include(GoogleTest)
# One test executable per area keeps incremental builds cheap on small machines.
set(PRIORTRACK_TEST_AREAS core body io motion gp pca track render video data cli)
foreach(area IN LISTS PRIORTRACK_TEST_AREAS)
  file(GLOB area_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(PRIORTRACK_SANITIZE)
    # It interposes malloc to count allocations, which AddressSanitizer does itself.
    list(FILTER area_sources EXCLUDE REGEX "/test_allocation_free\\.cpp$")
  endif()
  if(area_sources)
    add_executable(test_${area} ${area_sources} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp ${CMAKE_CURRENT_SOURCE_DIR}/support/cost_jacobians.cpp)
    # Link only the area's own library (and what it depends on), so a half-finished file in
    # another area never breaks this area's tests; the cli tests use everything.
    if(area IN_LIST PRIORTRACK_AREAS AND TARGET priortrack_${area})
      set(area_lib priortrack_${area})
    else()
      set(area_lib priortrack)
    endif()
    target_link_libraries(test_${area} PRIVATE ${area_lib} GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json Ceres::ceres)
    target_include_directories(test_${area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
    target_compile_definitions(test_${area} PRIVATE
      PRIORTRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      PRIORTRACK_CLI_PATH="$<TARGET_FILE:priortrack_cli>")
    if(area STREQUAL "cli")
      add_dependencies(test_${area} priortrack_cli)
    endif()
    if(PRIORTRACK_UNITY_BUILD)
      set_target_properties(test_${area} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
    endif()
    gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${area})
  endif()
endforeach()

# The renderer's tests read its PNGs and videos back.
if(TARGET test_render)
  target_link_libraries(test_render PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
endif()

# find_package(priortrack) from an installed tree, by a downstream project (tests/install).
add_test(NAME install.find_package_consumer
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${PROJECT_BINARY_DIR}/install-test -P ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.cmake)
set_tests_properties(install.find_package_consumer PROPERTIES LABELS install TIMEOUT 300)

# The Python package (pytest, label python) and the viewer page in headless Chromium (label viewer).
add_subdirectory(python)
add_subdirectory(viewer)
