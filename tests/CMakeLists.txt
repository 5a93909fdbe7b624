find_package(Catch2 2 REQUIRED)
include(Catch)

# One test executable for the core; the test tree mirrors include/real/. Sources are globbed so
# that each module adds its tests by adding files.
add_library(real_catch_main OBJECT catch_main.cpp)
target_link_libraries(real_catch_main PUBLIC Catch2::Catch2)

file(GLOB_RECURSE REAL_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(FILTER REAL_TEST_SOURCES EXCLUDE REGEX "/tests/(sim|tools)/|catch_main.cpp$")
if(NOT TARGET real::baselines)  # built with the simulator only
  list(FILTER REAL_TEST_SOURCES EXCLUDE REGEX "/tests/baselines/|test_baseline_options_yaml.cpp$|test_to_string.cpp$")
endif()
add_executable(real_tests ${REAL_TEST_SOURCES})
target_link_libraries(real_tests PRIVATE real::real real::yaml real_catch_main)
if(TARGET real::baselines)
  target_link_libraries(real_tests PRIVATE real::baselines)
endif()
target_compile_definitions(real_tests PRIVATE
  REAL_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  REAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
real_set_warnings(real_tests)
catch_discover_tests(real_tests)

# Every header under include/real compiles on its own as C++17 with our warnings (each one
# includes what it uses), twice in one translation unit (include guards). A build-only check:
# a header that is not self-contained fails the build of real_header_check.
file(GLOB_RECURSE REAL_PUBLIC_HEADERS CONFIGURE_DEPENDS RELATIVE "${PROJECT_SOURCE_DIR}/include"
  "${PROJECT_SOURCE_DIR}/include/real/*.hpp")
if(NOT TARGET real::sim)
  list(FILTER REAL_PUBLIC_HEADERS EXCLUDE REGEX "^real/(sim|baselines)/")
endif()
set(REAL_HEADER_CHECK_SOURCES)
foreach(header IN LISTS REAL_PUBLIC_HEADERS)
  string(MAKE_C_IDENTIFIER "${header}" stem)
  set(source "${CMAKE_CURRENT_BINARY_DIR}/header_check/${stem}.cpp")
  file(CONFIGURE OUTPUT "${source}" CONTENT "#include <${header}>\n#include <${header}>\n")
  list(APPEND REAL_HEADER_CHECK_SOURCES "${source}")
endforeach()
add_library(real_header_check OBJECT ${REAL_HEADER_CHECK_SOURCES})
set_target_properties(real_header_check PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_link_libraries(real_header_check PRIVATE real::real real::yaml)
if(TARGET real::sim)
  target_link_libraries(real_header_check PRIVATE real::sim real::baselines)
endif()
real_set_warnings(real_header_check)

if(REAL_BUILD_SIM AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/sim")
  add_subdirectory(sim)
endif()
if(REAL_BUILD_SIM AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt")
  add_subdirectory(tools)
endif()

# A separate project finds the *installed* package and links real::real (docs/embedding.md),
# then the same program is built a second way, with the flags `pkg-config real` gives.
find_program(REAL_PKG_CONFIG pkg-config REQUIRED)
add_test(NAME install.consumer_project
  COMMAND ${CMAKE_COMMAND}
    -DREAL_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DREAL_PKG_CONFIG=${REAL_PKG_CONFIG}
    -DREAL_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DREAL_CONSUMER_SOURCE=${PROJECT_SOURCE_DIR}/examples/consumer
    -DREAL_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
    -DREAL_CXX_FLAGS=${CMAKE_CXX_FLAGS}
    -DREAL_EXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.cmake)
set_tests_properties(install.consumer_project PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
