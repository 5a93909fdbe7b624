# Tests of real::sim, in their own executable so the core suite never needs the simulator.
file(GLOB_RECURSE REAL_SIM_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
if(REAL_SIM_TEST_SOURCES AND TARGET real::sim)
  add_executable(real_sim_tests ${REAL_SIM_TEST_SOURCES})
  target_link_libraries(real_sim_tests PRIVATE real::sim real::baselines real_catch_main)
  target_compile_definitions(real_sim_tests PRIVATE
    REAL_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    REAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  real_set_warnings(real_sim_tests)
  catch_discover_tests(real_sim_tests)
endif()
