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
# Release builds compile at -O2, except the GP learning kernels (src/gp/dense_core_*.cpp), which
# stay at -O3. Measured on the demo (2 cores): -O3 everywhere costs about 10% more compile time
# and gives the tracker nothing (234 frames/s either way); only the kernels gain from it
# (learning 1.43 s at -O3, 1.66 s at -O2).
option(PRIORTRACK_RELEASE_O2 "Compile Release code at -O2 (the GP learning kernels at -O3)" ON)
if(PRIORTRACK_RELEASE_O2)
  string(REPLACE "-O3" "-O2" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")
endif()
option(PRIORTRACK_NATIVE "Compile for this machine's CPU (-march=native: AVX2/AVX-512 and FMA for Eigen); the binaries then run only on CPUs like it" OFF)
if(PRIORTRACK_NATIVE AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-march=native)
endif()
# Unity builds: each area's sources and tests compile as a few combined translation units
# (batches of 8; the CLI's in batches of 16, tests/CMakeLists.txt for the tests), so the Eigen,
# Ceres, OpenCV and JSON headers are parsed and their templates instantiated once per batch
# instead of once per file: the CLI and its libraries build in about half the time. Sources with their own compile options (the GP kernels per instruction set) stay
# separate. OFF for quicker incremental rebuilds of single files while editing.
option(PRIORTRACK_UNITY_BUILD "Compile the libraries, the CLI and the tests as unity (combined) translation units" ON)
option(PRIORTRACK_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer (tests, CLI, benches); any UB report aborts" OFF)
if(PRIORTRACK_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    message(FATAL_ERROR "PRIORTRACK_SANITIZE needs GCC or clang, found ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio video calib3d tracking)
find_package(Threads REQUIRED)

# ---- libraries ---------------------------------------------------------------
# One static library per area (src/<area>/*.cpp) on the areas it includes (PRIORTRACK_DEPS_*)
#   core <- body <- motion <- io;  core <- gp;  body <- calibration;  gp, io, calibration <- track
#   track <- pca <- video;  track <- render
# and one umbrella target priortrack::priortrack that links them all. Each area links exactly
# the third-party libraries its sources include (PRIORTRACK_LIBS_*; Eigen, in the public headers,
# for all), so a user of priortrack::body needs neither Ceres nor OpenCV (cmake/priortrackConfig.cmake.in
# finds per requested component only what the components need).
set(PRIORTRACK_AREAS core body motion io gp calibration track render pca video)
set(PRIORTRACK_DEPS_core "")
set(PRIORTRACK_DEPS_body core)
set(PRIORTRACK_DEPS_motion body)
set(PRIORTRACK_DEPS_io motion)
set(PRIORTRACK_DEPS_gp core)
set(PRIORTRACK_DEPS_calibration body)
set(PRIORTRACK_DEPS_track gp io calibration)
set(PRIORTRACK_DEPS_render track)
set(PRIORTRACK_DEPS_pca track)
set(PRIORTRACK_DEPS_video pca)
set(PRIORTRACK_JSON nlohmann_json::nlohmann_json)
set(PRIORTRACK_LIBS_core ${PRIORTRACK_JSON})
set(PRIORTRACK_LIBS_body ${PRIORTRACK_JSON})
set(PRIORTRACK_LIBS_motion ${PRIORTRACK_JSON})
set(PRIORTRACK_LIBS_io ${PRIORTRACK_JSON})
set(PRIORTRACK_LIBS_gp Ceres::ceres ${PRIORTRACK_JSON} opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
set(PRIORTRACK_LIBS_calibration ${PRIORTRACK_JSON} opencv_core)
set(PRIORTRACK_LIBS_track Ceres::ceres ${PRIORTRACK_JSON} opencv_core opencv_imgproc opencv_imgcodecs opencv_video Threads::Threads)
set(PRIORTRACK_LIBS_render ${PRIORTRACK_JSON} opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
set(PRIORTRACK_LIBS_pca Ceres::ceres ${PRIORTRACK_JSON} opencv_core opencv_imgproc opencv_imgcodecs)
set(PRIORTRACK_LIBS_video ${PRIORTRACK_JSON} opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_video
    opencv_calib3d opencv_tracking Threads::Threads)
set(PRIORTRACK_AREA_TARGETS "")
foreach(area IN LISTS PRIORTRACK_AREAS)
  file(GLOB area_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${area}/*.cpp)
  if(NOT area_sources)
    continue()
  endif()
  set(target priortrack_${area})
  add_library(${target} STATIC ${area_sources})
  target_include_directories(${target}
    PUBLIC
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_link_libraries(${target} PUBLIC Eigen3::Eigen PRIVATE ${PRIORTRACK_LIBS_${area}})
  foreach(dep IN LISTS PRIORTRACK_DEPS_${area})
    # walk down the chain to the nearest area that has sources
    set(d ${dep})
    while(d AND NOT TARGET priortrack_${d})
      set(d ${PRIORTRACK_DEPS_${d}})
    endwhile()
    if(d)
      target_link_libraries(${target} PUBLIC priortrack_${d})
    endif()
  endforeach()
  target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wno-unused-parameter -Wno-restrict>)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${area})
  if(PRIORTRACK_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
  if(PRIORTRACK_SANITIZE)
    # Consumers of an installed sanitizer build (tests/install) are instrumented and link the
    # runtimes too (mixing instrumented and plain code that share inline functions is not a
    # configuration the sanitizers support).
    target_compile_options(${target} INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=undefined
                                               -fno-omit-frame-pointer)
    target_link_options(${target} INTERFACE -fsanitize=address,undefined)
  endif()
  add_library(priortrack::${area} ALIAS ${target})
  list(APPEND PRIORTRACK_AREA_TARGETS ${target})
endforeach()
# gp: OpenMP threads for learning (Eigen's own OpenMP products stay off, so every area compiles
# the same Eigen code), and the learning kernels built once per instruction set, chosen at run
# time (src/gp/dense_core.h).
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(priortrack_gp PRIVATE OpenMP::OpenMP_CXX)
target_compile_definitions(priortrack_gp PRIVATE EIGEN_DONT_PARALLELIZE)
set(PRIORTRACK_KERNEL_OPT "")
if(PRIORTRACK_RELEASE_O2 AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(PRIORTRACK_KERNEL_OPT "$<$<CONFIG:Release>:-O3>")
  set_source_files_properties(src/gp/dense_core_sse2.cpp PROPERTIES COMPILE_OPTIONS "${PRIORTRACK_KERNEL_OPT}")
endif()
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/gp/dense_core_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;${PRIORTRACK_KERNEL_OPT}")
  set_source_files_properties(src/gp/dense_core_avx512.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl;-mavx512bw;-mavx2;-mfma;-Wno-maybe-uninitialized;${PRIORTRACK_KERNEL_OPT}")
  set_source_files_properties(src/gp/dense_core.cpp PROPERTIES COMPILE_DEFINITIONS PRIORTRACK_GP_DISPATCH_X86=1)
endif()

# (track links OpenCV's video module for the Lucas-Kanade correspondences of the flow term,
# track/flow_matching.h; render videoio for the mp4 writer; video decoding (videoio), the
# point tracker (video: Lucas-Kanade; tracking, of opencv-contrib: CSRT) and stereo matching (calib3d).)
if(TARGET priortrack_video)
  target_compile_definitions(priortrack_video PRIVATE PRIORTRACK_DETECTOR_SOURCE_DIR="${PROJECT_SOURCE_DIR}/detector")
endif()
add_library(priortrack INTERFACE)
add_library(priortrack::priortrack ALIAS priortrack)
target_link_libraries(priortrack INTERFACE ${PRIORTRACK_AREA_TARGETS})
set_target_properties(priortrack PROPERTIES EXPORT_NAME priortrack)
# The 3D viewer page's assets (three.js from viewer/node_modules) compiled into priortrack_track.
include(cmake/priortrack_viewer.cmake)

# ---- command-line tool ---------------------------------------------------
file(GLOB PRIORTRACK_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/*.cpp)
add_executable(priortrack_cli ${PRIORTRACK_CLI_SOURCES})
set_target_properties(priortrack_cli PROPERTIES OUTPUT_NAME priortrack)
target_link_libraries(priortrack_cli PRIVATE priortrack CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(priortrack_cli PRIVATE ${PROJECT_SOURCE_DIR}/tools ${PROJECT_SOURCE_DIR}/src)
if(PRIORTRACK_UNITY_BUILD)
  set_target_properties(priortrack_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 16)
endif()

# ---- install / package config ---------------------------------------------
install(TARGETS priortrack ${PRIORTRACK_AREA_TARGETS} EXPORT priortrackTargets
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

# ---- Python package (python/: pybind11 module, PRIORTRACK_PYTHON) --------
add_subdirectory(python)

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
