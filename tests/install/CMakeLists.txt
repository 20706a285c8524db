# A downstream project: find_package(priortrack) on an installed tree, one executable that
# loads a BVH file, runs forward kinematics and a GP kernel (so every area library links).
cmake_minimum_required(VERSION 3.25)
project(priortrack_consumer LANGUAGES CXX)
find_package(priortrack 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE priortrack::priortrack)
