# libFuzzer targets for the readers of user files (motion files, observation JSON, camera JSON,
# model files); configured by the top-level CMakeLists when -DPRIORTRACK_BUILD_FUZZERS=ON, with
# clang (scripts/fuzz.sh builds them and runs each for a fixed number of executions):
#
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DPRIORTRACK_BUILD_FUZZERS=ON \
#       -DBUILD_TESTING=OFF -DBUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
#   cmake --build build-fuzz --target fuzz_bvh fuzz_asf_amc
#   build-fuzz/fuzz/fuzz_bvh -max_total_time=60 -dict=fuzz/bvh.dict corpus_bvh tests/fixtures/bvh
#
# The readers and everything they depend on (core, body, motion, io, and the observation and
# model-file readers of track and gp) are compiled again here with coverage instrumentation and
# AddressSanitizer/UBSan, so the fuzzers see inside them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PRIORTRACK_BUILD_FUZZERS needs clang (CC=clang CXX=clang++), found ${CMAKE_CXX_COMPILER_ID}")
endif()

set(PRIORTRACK_FUZZ_SANITIZERS address,undefined)
set(PRIORTRACK_FUZZ_COMPAT "")
if(CMAKE_CXX_COMPILER_VERSION VERSION_LESS 15)
  # clang 14 + libstdc++ has no std::source_location (needed by core/error.h).
  set(PRIORTRACK_FUZZ_COMPAT -include ${CMAKE_CURRENT_SOURCE_DIR}/source_location_compat.h)
endif()
file(GLOB fuzz_library_sources CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/src/core/*.cpp
  ${PROJECT_SOURCE_DIR}/src/body/*.cpp
  ${PROJECT_SOURCE_DIR}/src/motion/*.cpp
  ${PROJECT_SOURCE_DIR}/src/io/*.cpp)
# body/calibration.cpp (Pose2Sim TOML, OpenCV YAML) captures structured bindings in lambdas,
# which clang 14 (Debian 12) cannot compile; no fuzz target needs it yet.
list(FILTER fuzz_library_sources EXCLUDE REGEX "/src/body/calibration\\.cpp$")
list(APPEND fuzz_library_sources
  ${PROJECT_SOURCE_DIR}/src/track/observations.cpp
  ${PROJECT_SOURCE_DIR}/src/gp/model_file.cpp
  ${PROJECT_SOURCE_DIR}/src/gp/payload.cpp)
add_library(priortrack_fuzz_io STATIC ${fuzz_library_sources})
target_include_directories(priortrack_fuzz_io PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_features(priortrack_fuzz_io PUBLIC cxx_std_20)
target_link_libraries(priortrack_fuzz_io
  PUBLIC Eigen3::Eigen
  PRIVATE Ceres::ceres nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
target_compile_options(priortrack_fuzz_io PUBLIC ${PRIORTRACK_FUZZ_COMPAT} PRIVATE
  -fsanitize=fuzzer-no-link,${PRIORTRACK_FUZZ_SANITIZERS} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)

set(PRIORTRACK_FUZZ_TARGETS fuzz_bvh fuzz_asf_amc fuzz_observations fuzz_camera fuzz_model_file)
foreach(name IN LISTS PRIORTRACK_FUZZ_TARGETS)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
  target_link_libraries(${name} PRIVATE priortrack_fuzz_io nlohmann_json::nlohmann_json)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${name} PRIVATE
    -fsanitize=fuzzer,${PRIORTRACK_FUZZ_SANITIZERS} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${PRIORTRACK_FUZZ_SANITIZERS})
endforeach()
