# Runs EXE with ARGS ('|'-separated) and checks its exit status and output:
#   cmake -DEXE=... -DARGS=a|b -DEXPECT_STATUS=2 [-DEXPECT_STDERR=regex] [-DEXPECT_STDOUT=regex] -P check_exit.cmake
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND "${EXE}" ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
if(NOT rc EQUAL EXPECT_STATUS)
  message(FATAL_ERROR "'${EXE} ${args}' exited with ${rc}, expected ${EXPECT_STATUS}\nstdout: ${out}\nstderr: ${err}")
endif()
if(DEFINED EXPECT_STDERR AND NOT err MATCHES "${EXPECT_STDERR}")
  message(FATAL_ERROR "stderr of '${EXE} ${args}' does not match '${EXPECT_STDERR}':\n${err}")
endif()
if(DEFINED EXPECT_STDOUT AND NOT out MATCHES "${EXPECT_STDOUT}")
  message(FATAL_ERROR "stdout of '${EXE} ${args}' does not match '${EXPECT_STDOUT}':\n${out}")
endif()
