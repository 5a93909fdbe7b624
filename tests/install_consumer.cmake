# Installs the build tree into a temporary prefix, then configures, builds and runs the
# consumer project in examples/consumer against that install only (not the build tree); then
# compiles the same main.cpp with the flags of the installed real.pc and runs it too.
file(REMOVE_RECURSE "${REAL_WORK_DIR}")
set(prefix "${REAL_WORK_DIR}/prefix")

function(run_step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

run_step(${CMAKE_COMMAND} --install "${REAL_BUILD_DIR}" --prefix "${prefix}")

# The package asks a consumer for exactly what real::real links: Eigen and OctoMap (and
# yaml-cpp for real::yaml). FCL, Ceres, Embree and the other simulator dependencies stay out.
file(GLOB_RECURSE config_files "${prefix}/*/realConfig.cmake" "${prefix}/*/realTargets.cmake")
foreach(f IN LISTS config_files)
  file(READ "${f}" text)
  foreach(unwanted fcl nanoflann ccd ceres embree assimp sdformat)
    string(TOLOWER "${text}" lower)
    if(lower MATCHES "(^|[^a-z0-9_])(lib)?${unwanted}[0-9]*([^a-z0-9_]|$)")
      message(FATAL_ERROR "${f} still refers to ${unwanted}, which real::real does not use")
    endif()
  endforeach()
endforeach()
list(LENGTH config_files config_count)
if(config_count LESS 2)
  message(FATAL_ERROR "expected realConfig.cmake and realTargets.cmake under ${prefix}, found: ${config_files}")
endif()
# Only the embeddable library is installed: the simulator's and the comparison planners'
# headers stay in the source tree.
foreach(private_dir sim baselines)
  file(GLOB_RECURSE leaked "${prefix}/include/real/${private_dir}/*")
  if(leaked)
    message(FATAL_ERROR "include/real/${private_dir} was installed, though its library is not: ${leaked}")
  endif()
endforeach()
# The consumer is built by the compiler that built real: the sanitizer presets' flags are the
# compiler's own (clang's -fsanitize=fuzzer-no-link in asan), and so are their runtimes.
run_step(${CMAKE_COMMAND} -S "${REAL_CONSUMER_SOURCE}" -B "${REAL_WORK_DIR}/build"
  -DCMAKE_CXX_COMPILER=${REAL_CXX_COMPILER} -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
  "-DCMAKE_CXX_FLAGS=${REAL_CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${REAL_EXE_LINKER_FLAGS}")
run_step(${CMAKE_COMMAND} --build "${REAL_WORK_DIR}/build")
run_step("${REAL_WORK_DIR}/build/real_consumer")
if(NOT step_output MATCHES "real 0\\.1\\.0")
  message(FATAL_ERROR "consumer printed an unexpected version: ${step_output}")
endif()
message(STATUS "consumer output: ${step_output}")

# pkg-config: the installed real.pc, found through PKG_CONFIG_PATH only, gives working flags.
file(GLOB pc_files "${prefix}/*/pkgconfig/real.pc" "${prefix}/*/*/pkgconfig/real.pc")
list(LENGTH pc_files pc_count)
if(NOT pc_count EQUAL 1)
  message(FATAL_ERROR "expected one installed real.pc under ${prefix}, found: ${pc_files}")
endif()
get_filename_component(pc_dir "${pc_files}" DIRECTORY)
set(ENV{PKG_CONFIG_PATH} "${pc_dir}")
run_step(${REAL_PKG_CONFIG} --modversion real)
string(STRIP "${step_output}" pc_version)
if(NOT pc_version STREQUAL "0.1.0")
  message(FATAL_ERROR "pkg-config reports version '${pc_version}', expected 0.1.0")
endif()
run_step(${REAL_PKG_CONFIG} --cflags --libs real)
string(STRIP "${step_output}" pc_flags)
string(REGEX MATCH "^-I([^ ]+)" first_include "${pc_flags}")
file(REAL_PATH "${CMAKE_MATCH_1}" pc_include)
file(REAL_PATH "${prefix}/include" prefix_include)
if(NOT pc_include STREQUAL prefix_include)
  message(FATAL_ERROR "real.pc points to ${pc_include}, not into the install prefix: ${pc_flags}")
endif()
separate_arguments(pc_flags UNIX_COMMAND "${pc_flags}")
separate_arguments(extra_flags UNIX_COMMAND "${REAL_CXX_FLAGS} ${REAL_EXE_LINKER_FLAGS}")
run_step(${REAL_CXX_COMPILER} -std=c++17 ${extra_flags} "${REAL_CONSUMER_SOURCE}/main.cpp"
  ${pc_flags} -o "${REAL_WORK_DIR}/real_consumer_pkg_config")
run_step("${REAL_WORK_DIR}/real_consumer_pkg_config")
if(NOT step_output MATCHES "real 0\\.1\\.0")
  message(FATAL_ERROR "pkg-config consumer printed an unexpected version: ${step_output}")
endif()
message(STATUS "pkg-config consumer output: ${step_output}")
