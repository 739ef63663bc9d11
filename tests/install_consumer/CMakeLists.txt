# A consumer project: proves that an installed plcrt is usable through find_package(plcrt).
cmake_minimum_required(VERSION 3.25)
project(plcrt_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(plcrt REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE plcrt::blocks plcrt::runtime)
