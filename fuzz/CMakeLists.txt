# libFuzzer targets (docs/reliability.md), built in the `asan` preset's tree next to the tests:
# clang with -fsanitize=fuzzer-no-link,address,undefined on all of real's code (coverage
# feedback and the sanitizers), -fsanitize=fuzzer on the targets (libFuzzer's main).
# scripts/run-fuzz runs them.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "REAL_BUILD_FUZZERS needs clang (libFuzzer is part of clang): use `cmake --preset asan`")
endif()
if(NOT TARGET real::sim)
  message(FATAL_ERROR "REAL_BUILD_FUZZERS needs REAL_BUILD_SIM (the scenario and world loaders live in real::sim)")
endif()
find_package(assimp REQUIRED)

function(real_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tests/explorer")  # toy_host.hpp
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  real_set_warnings(${name})
endfunction()

real_add_fuzzer(fuzz_options_yaml real::yaml real::baselines)
real_add_fuzzer(fuzz_scenario real::sim)
real_add_fuzzer(fuzz_world real::sim)
real_add_fuzzer(fuzz_integrate real::real)
real_add_fuzzer(fuzz_explorer real::real)

# The seed corpora, generated (never stored): build/asan/fuzz/corpus/<target>/.
add_executable(real_fuzz_seeds make_seeds.cpp)
target_link_libraries(real_fuzz_seeds PRIVATE real::yaml real::baselines real::sim assimp::assimp)
target_include_directories(real_fuzz_seeds PRIVATE "${PROJECT_SOURCE_DIR}/tests/explorer")
real_set_warnings(real_fuzz_seeds)
set(REAL_FUZZ_CORPUS "${CMAKE_CURRENT_BINARY_DIR}/corpus")
add_custom_target(fuzz_corpus
  COMMAND "${CMAKE_COMMAND}" -E rm -rf "${REAL_FUZZ_CORPUS}"
  COMMAND real_fuzz_seeds "${REAL_FUZZ_CORPUS}" "${PROJECT_SOURCE_DIR}/../shared/worlds" "${PROJECT_SOURCE_DIR}"
  DEPENDS real_fuzz_seeds
  COMMENT "Generating the fuzz seed corpora in ${REAL_FUZZ_CORPUS}"
  VERBATIM)

# Everything scripts/run-fuzz needs, without the tools and libraries nobody fuzzes.
add_custom_target(real_fuzzers DEPENDS fuzz_options_yaml fuzz_scenario fuzz_world fuzz_integrate fuzz_explorer fuzz_corpus)
