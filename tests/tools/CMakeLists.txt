# Tests of real-explore's code (tools/real-explore), in their own executable.
if(NOT TARGET real_explore_lib)
  return()
endif()

# The tool with a synthetic simulation loop (synthetic_run.cpp): exercises run and bench end to
# end (argument errors, exit statuses, every output file, child processes) before the real loop exists.
add_executable(real_explore_synthetic synthetic_main.cpp synthetic_run.cpp)
target_link_libraries(real_explore_synthetic PRIVATE real_explore_lib)
real_set_warnings(real_explore_synthetic)

file(GLOB REAL_TOOL_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
add_executable(real_tool_tests ${REAL_TOOL_TEST_SOURCES} synthetic_run.cpp)
target_link_libraries(real_tool_tests PRIVATE real_explore_lib real_catch_main)
target_include_directories(real_tool_tests SYSTEM PRIVATE ${REAL_STB_INCLUDE_DIR})
target_compile_definitions(real_tool_tests PRIVATE
  REAL_EXPLORE_SYNTHETIC="$<TARGET_FILE:real_explore_synthetic>"
  REAL_TOOL_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}/work"
  REAL_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
add_dependencies(real_tool_tests real_explore_synthetic)
if(TARGET real-explore)
  # The real executable, for the bench test that runs the simulation loop itself.
  target_compile_definitions(real_tool_tests PRIVATE REAL_EXPLORE_EXE="$<TARGET_FILE:real-explore>")
  add_dependencies(real_tool_tests real-explore)
endif()
# GNU parallel (a test-only dependency, scripts/install-deps): the sweep that --list-jobs hands
# to another engine is checked against bench's own.
find_program(REAL_PARALLEL_EXE parallel)
if(REAL_PARALLEL_EXE)
  target_compile_definitions(real_tool_tests PRIVATE REAL_PARALLEL_EXE="${REAL_PARALLEL_EXE}")
else()
  message(STATUS "GNU parallel not found: the --list-jobs | parallel test is left out (scripts/install-deps installs it)")
endif()
real_set_warnings(real_tool_tests)
catch_discover_tests(real_tool_tests)

# Bad arguments give exit status 2 and a message naming the flag and value: checked on the
# synthetic tool always, and on the real executable once it is built.
set(REAL_TOOL_BAD_ARGS
  "vmax|run|--vmax|abc|--vmax.*'abc'"
  "vmax_negative|run|--vmax|-1|--vmax.*'-1'"
  "planner|run|--planner|astar|--planner.*'astar'"
  "bounds|run|--bounds|0,0,0,1,1|--bounds.*'0,0,0,1,1'"
  "start|run|--start|1,2,x,0|--start.*'1,2,x,0'"
  "seed|run|--seed|-3|--seed.*'-3'"
  "scenario|run|--scenario|/nonexistent/scenario.yaml|--scenario.*'/nonexistent/scenario.yaml'"
  "unknown_flag|run|--speed|2|--speed"
  "bench_runs|bench|--runs|0|--runs.*'0'"
  "bench_planners|bench|--planners|real,foo|--planners.*'foo'"
  "bench_start_outside|bench|--start|100,2,1,0|start_p_W"
  "replay_rate|run|--replay-rate|0|--replay-rate.*'0'"
  # Absurd numbers are named at the flag, not deep in the planner.
  "vmax_huge|run|--vmax|1e300|--vmax must be a number in .0, 20. m/s, got '1e300'"
  "max_time_huge|run|--max-time|1e300|--max-time.*'1e300'"
  "tracking_lag_huge|run|--tracking-lag|1e300|--tracking-lag.*'1e300'"
  "bounds_huge|run|--bounds|0,0,0,1e300,8,3|--bounds.*'0,0,0,1e300,8,3'"
  "start_yaw_huge|run|--start|2,2,1,1e300|--start.*'2,2,1,1e300'"
  "bench_vmax_huge|bench|--vmax|1,1e300|--vmax.*'1e300'"
  "bench_vmax_repeated|bench|--vmax|1.5,1.5|--vmax must be a list without repetitions.*'1.5,1.5'"
  "bench_resume_missing|bench|--resume|/nonexistent/sweep|--resume names no folder: '/nonexistent/sweep'"
  "out_root|run|--out|/|--out '/' is the root folder"
  "max_voxels|run|--max-voxels|0|--max-voxels.*'0'"
  "max_triangles|run|--max-triangles|1.5|--max-triangles.*'1.5'")
set(REAL_TOOL_EXES real_explore_synthetic)
if(TARGET real-explore)
  list(APPEND REAL_TOOL_EXES real-explore)
endif()
foreach(exe IN LISTS REAL_TOOL_EXES)
  foreach(case IN LISTS REAL_TOOL_BAD_ARGS)
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 name)
    list(GET parts -1 regex)
    list(SUBLIST parts 1 3 args)
    string(REPLACE ";" "|" args "${args}")
    add_test(NAME tool.${exe}.bad_argument.${name}
      COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:${exe}> "-DARGS=${args}" -DEXPECT_STATUS=2
        "-DEXPECT_STDERR=${regex}" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exit.cmake)
  endforeach()
endforeach()
if(TARGET real-explore)
  # The --config file's nbvp: section reaches the baseline's options, and is checked whatever
  # the planner (here real), so a bad value fails before any run.
  add_test(NAME tool.real-explore.config_nbvp_section
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:real-explore>
      "-DARGS=run|--planner|real|--max-time|1|--quiet|--out|config_nbvp|--config|${CMAKE_CURRENT_SOURCE_DIR}/bad_nbvp_section.yaml"
      -DEXPECT_STATUS=2 "-DEXPECT_STDERR=section 'nbvp': NbvpOptions.lambda must be >= 0, got -1"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exit.cmake)
endif()
if(TARGET real-explore)
  # A --log file that cannot be written is found before the simulation, with the reason.
  add_test(NAME tool.real-explore.log_unwritable
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:real-explore>
      "-DARGS=run|--max-time|1|--quiet|--no-replay|--out|log_unwritable|--log|/nonexistent/folder/planner.log"
      -DEXPECT_STATUS=2 "-DEXPECT_STDERR=--log '/nonexistent/folder/planner.log' cannot be written: No such file"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exit.cmake)
endif()
if(TARGET real-explore)
  # run --help lists the run flags and exits 0.
  add_test(NAME tool.real-explore.help
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:real-explore> "-DARGS=run|--help" -DEXPECT_STATUS=0
      "-DEXPECT_STDOUT=--model-path" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exit.cmake)
endif()
if(TARGET real-explore)
  # Hostile options and scenario files (bad_configs/): exit status 2 with a message naming the
  # file, and the line or the key, never an internal error, a crash or a message from deep inside.
  # (No square brackets in these regexes: they would stop CMake splitting the list.)
  set(REAL_TOOL_BAD_CONFIGS
    "duplicate_key|--config|options file '.*duplicate_key.yaml': options YAML: key 'v_max' appears twice \\(lines 1 and 3\\)"
    "complex_key|--config|complex_key.yaml': options YAML: a key at line 1 is a list"
    "huge_trajectory_length|--config|huge_trajectory_length.yaml': ExplorerOptions.trajectory_length must be in .0, 20. m, got 1e.300"
    "huge_cruise|--config|huge_cruise.yaml': ExplorerOptions.cruise_after_step must be in .0, 5. s, got 1e.300"
    "infinite_sample_spacing|--config|infinite_sample_spacing.yaml': options key 'flight.sample_spacing' must be a finite number, got '.inf'"
    "fractional_integer|--config|options key 'peacock.yaw_samples' must be an integer \\(32-bit\\), got '7.5'"
    "nan_yaw_spread|--config|options key 'peacock.yaw_spread' must be a finite number, got '.nan'"
    "self_alias|--config|self_alias.yaml': options YAML: key 'a(\\.b)+' nests deeper than 16 levels"
    "fine_resolution|--config|ExplorerOptions.bounds .* at ExplorerOptions.resolution 0.02 m hold 252000000 voxels .*more than SimulationLimits.max_voxels = 4000000"
    "fine_scenario|--scenario|fine_scenario.yaml': Scenario.bounds .* at Scenario.resolution 0.05 m hold 16128000 voxels .*more than SimulationLimits.max_voxels = 4000000")
  foreach(case IN LISTS REAL_TOOL_BAD_CONFIGS)
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 name)
    list(GET parts 1 flag)
    list(GET parts 2 regex)
    add_test(NAME tool.real-explore.bad_config.${name}
      COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:real-explore>
        "-DARGS=run|--max-time|1|--quiet|--out|bad_config_${name}|${flag}|${CMAKE_CURRENT_SOURCE_DIR}/bad_configs/${name}.yaml"
        -DEXPECT_STATUS=2 "-DEXPECT_STDERR=${regex}" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exit.cmake)
  endforeach()
endif()
