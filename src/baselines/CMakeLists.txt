# real::baselines — the comparison planners (docs/baselines.md), their YAML sections and their
# simulator agents, with makeAgent(), which knows every planner by name. Built with the
# simulator, beside real::sim, and not installed: a host embeds REAL, not its rivals.
file(GLOB REAL_BASELINE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(real_baselines STATIC ${REAL_BASELINE_SOURCES})
add_library(real::baselines ALIAS real_baselines)
set_target_properties(real_baselines PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
target_compile_features(real_baselines PUBLIC cxx_std_17)
target_link_libraries(real_baselines PUBLIC real::sim real::yaml PRIVATE yaml-cpp)
real_set_warnings(real_baselines)
