cmake_minimum_required(VERSION 3.21)  # PROJECT_IS_TOP_LEVEL
project(real VERSION 0.1.0
        DESCRIPTION "Rapid Exploration with Active Loop-Closing for UAVs, as an embeddable C++ library"
        LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(REAL_BUILD_TESTS "Build the Catch2 test suite" ${PROJECT_IS_TOP_LEVEL})
option(REAL_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(REAL_BUILD_BENCHMARKS "Build the Google Benchmark executable real_benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(REAL_BUILD_SIM "Build the headless simulator real::sim and the real-explore tool" ${PROJECT_IS_TOP_LEVEL})
option(REAL_WARNINGS_AS_ERRORS "Treat warnings in real's own targets as errors (CI)" OFF)
option(REAL_BUILD_FUZZERS "Build the libFuzzer targets under fuzz/ (clang only; the asan preset)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(RealWarnings)

# Public dependencies of the core library (also listed in cmake/realConfig.cmake.in).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(octomap REQUIRED)

configure_file(cmake/version.hpp.in "${PROJECT_BINARY_DIR}/include/real/version.hpp" @ONLY)

# The core library. Algorithms live in headers; src/ holds only what hides a heavy dependency
# (OctoMap) or keeps build times sane. src/sim belongs to real::sim below.
file(GLOB_RECURSE REAL_CORE_SOURCES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/*.cpp")
list(FILTER REAL_CORE_SOURCES EXCLUDE REGEX "/src/(sim|io|baselines)/")
add_library(real ${REAL_CORE_SOURCES})
add_library(real::real ALIAS real)
target_compile_features(real PUBLIC cxx_std_17)
set_target_properties(real PROPERTIES
  CXX_EXTENSIONS OFF
  POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  EXPORT_NAME real)
target_include_directories(real PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(real PUBLIC Eigen3::Eigen octomap octomath)
real_set_warnings(real)

# real::yaml — ExplorerOptions from and to YAML, kept apart so embedding the core needs no YAML.
find_package(yaml-cpp REQUIRED)
add_library(real_yaml src/io/options_yaml.cpp)
add_library(real::yaml ALIAS real_yaml)
set_target_properties(real_yaml PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON EXPORT_NAME yaml)
target_link_libraries(real_yaml PUBLIC real PRIVATE yaml-cpp)
real_set_warnings(real_yaml)

if(REAL_BUILD_SIM AND EXISTS "${PROJECT_SOURCE_DIR}/src/sim/CMakeLists.txt")
  add_subdirectory(src/sim)
  add_subdirectory(src/baselines)
endif()
if(REAL_BUILD_SIM AND EXISTS "${PROJECT_SOURCE_DIR}/tools/CMakeLists.txt")
  add_subdirectory(tools)
endif()

if(REAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(REAL_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(REAL_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(REAL_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# ---- Installation and the CMake package -------------------------------------------------
install(TARGETS real real_yaml EXPORT realTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/real DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  PATTERN "sim" EXCLUDE
  PATTERN "baselines" EXCLUDE)
install(FILES "${PROJECT_BINARY_DIR}/include/real/version.hpp"
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/real)

set(REAL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/real)
install(EXPORT realTargets NAMESPACE real:: DESTINATION ${REAL_CMAKE_DIR})
configure_package_config_file(cmake/realConfig.cmake.in
  "${PROJECT_BINARY_DIR}/realConfig.cmake" INSTALL_DESTINATION ${REAL_CMAKE_DIR})
write_basic_package_version_file("${PROJECT_BINARY_DIR}/realConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/realConfig.cmake" "${PROJECT_BINARY_DIR}/realConfigVersion.cmake"
  DESTINATION ${REAL_CMAKE_DIR})

# The .pc file finds its prefix relative to itself (${pcfiledir}), so a relocated install works.
file(RELATIVE_PATH REAL_PC_TO_PREFIX
  "${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig" "${CMAKE_INSTALL_PREFIX}")
string(REGEX REPLACE "/$" "" REAL_PC_TO_PREFIX "${REAL_PC_TO_PREFIX}")
configure_file(cmake/real.pc.in "${PROJECT_BINARY_DIR}/real.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/real.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/real)
