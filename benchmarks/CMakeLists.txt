find_package(benchmark REQUIRED)

# One executable, one source file per component (bench_<component>.cpp).
# Simulator benchmarks (bench_sim_*.cpp) are included when real::sim is built.
file(GLOB REAL_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
if(NOT TARGET real::sim)
  list(FILTER REAL_BENCH_SOURCES EXCLUDE REGEX "/bench_sim_[^/]*$")
endif()
add_executable(real_benchmarks ${REAL_BENCH_SOURCES})
find_package(nanoflann REQUIRED)
target_link_libraries(real_benchmarks PRIVATE real::real nanoflann::nanoflann benchmark::benchmark_main)
if(TARGET real::sim)
  target_link_libraries(real_benchmarks PRIVATE real::sim)
endif()
target_compile_definitions(real_benchmarks PRIVATE REAL_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
real_set_warnings(real_benchmarks)
if(REAL_BUILD_TESTS)
  add_test(NAME benchmarks.list COMMAND real_benchmarks --benchmark_list_tests)
endif()
