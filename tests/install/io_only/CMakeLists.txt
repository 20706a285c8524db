# A downstream project that needs only the file readers and the body: find_package(priortrack
# COMPONENTS io) must work without Ceres, OpenCV and OpenMP (check_install.cmake configures it
# with CMAKE_DISABLE_FIND_PACKAGE_Ceres / _OpenCV / _OpenMP).
cmake_minimum_required(VERSION 3.25)
project(priortrack_io_consumer LANGUAGES CXX)
find_package(priortrack 0.1 REQUIRED COMPONENTS io)
if(TARGET Ceres::ceres OR TARGET opencv_core)
  message(FATAL_ERROR "priortrack COMPONENTS io found Ceres or OpenCV")
endif()
add_executable(io_consumer io_consumer.cpp)
target_link_libraries(io_consumer PRIVATE priortrack::io)
