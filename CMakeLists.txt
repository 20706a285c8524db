cmake_minimum_required(VERSION 3.25)
project(priortrack VERSION 0.1.0 LANGUAGES CXX)

# priortrack: statistical priors of human pose and motion for monocular 3D tracking
# (after R. Urtasun, "Motion Models for Robust 3D Human Body Tracking", EPFL 2006).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUILD_TESTING "Build the GoogleTest suite" ON)
option(BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(PRIORTRACK_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Threads REQUIRED)

# ---- library -------------------------------------------------------------
file(GLOB_RECURSE PRIORTRACK_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(priortrack ${PRIORTRACK_SOURCES})
add_library(priortrack::priortrack ALIAS priortrack)
target_include_directories(priortrack
  PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_features(priortrack PUBLIC cxx_std_20)
target_link_libraries(priortrack
  PUBLIC Eigen3::Eigen
  PRIVATE Ceres::ceres nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
target_compile_options(priortrack PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter -Wno-restrict>)
set_target_properties(priortrack PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME priortrack)

# ---- command-line tool ---------------------------------------------------
file(GLOB PRIORTRACK_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/*.cpp)
add_executable(priortrack_cli ${PRIORTRACK_CLI_SOURCES})
set_target_properties(priortrack_cli PROPERTIES OUTPUT_NAME priortrack)
target_link_libraries(priortrack_cli PRIVATE priortrack CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(priortrack_cli PRIVATE ${PROJECT_SOURCE_DIR}/tools ${PROJECT_SOURCE_DIR}/src)

# ---- install / package config ---------------------------------------------
install(TARGETS priortrack EXPORT priortrackTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS priortrack_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/priortrack DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT priortrackTargets NAMESPACE priortrack::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/priortrack)
configure_package_config_file(cmake/priortrackConfig.cmake.in
  ${PROJECT_BINARY_DIR}/priortrackConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/priortrack)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/priortrackConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/priortrackConfig.cmake ${PROJECT_BINARY_DIR}/priortrackConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/priortrack)

# ---- tests -----------------------------------------------------------------
include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(PRIORTRACK_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
