find_package(benchmark REQUIRED)

# One executable, one source file per component (bench_<component>.cpp).
file(GLOB REAL_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
add_executable(real_benchmarks ${REAL_BENCH_SOURCES})
target_link_libraries(real_benchmarks PRIVATE real::real benchmark::benchmark_main)
target_compile_definitions(real_benchmarks PRIVATE REAL_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
real_set_warnings(real_benchmarks)
if(REAL_BUILD_TESTS)
  add_test(NAME benchmarks.list COMMAND real_benchmarks --benchmark_list_tests)
endif()
