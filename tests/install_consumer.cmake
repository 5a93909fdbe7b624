# Installs the build tree into a temporary prefix, then configures, builds and runs the
# consumer project in examples/consumer against that install only (not the build tree).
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
run_step(${CMAKE_COMMAND} -S "${REAL_CONSUMER_SOURCE}" -B "${REAL_WORK_DIR}/build"
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release
  "-DCMAKE_CXX_FLAGS=${REAL_CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${REAL_EXE_LINKER_FLAGS}")
run_step(${CMAKE_COMMAND} --build "${REAL_WORK_DIR}/build")
run_step("${REAL_WORK_DIR}/build/real_consumer")
if(NOT step_output MATCHES "real 0\\.1\\.0")
  message(FATAL_ERROR "consumer printed an unexpected version: ${step_output}")
endif()
message(STATUS "consumer output: ${step_output}")
