# A project outside real's tree that uses the installed package, as a host autopilot would.
cmake_minimum_required(VERSION 3.16)
project(real_consumer LANGUAGES CXX)

find_package(real 0.1 REQUIRED)

add_executable(real_consumer main.cpp)
target_link_libraries(real_consumer PRIVATE real::real)
