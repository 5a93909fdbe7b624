# real-explore: the command-line tool (run one exploration, or a bench sweep of many).
# Its code lives in the static library real_explore_lib so that tests/tools can link it; the
# executable adds main() and the simulation loop (run_one.cpp). Both need real::sim.
if(NOT TARGET real::sim)
  return()
endif()
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_path(REAL_STB_INCLUDE_DIR stb/stb_image_write.h REQUIRED)  # Debian libstb-dev
# three.js r111 (Debian libjs-three), inlined into every replay.html when it is written.
find_path(REAL_THREE_JS_DIR build/three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH REQUIRED)

# The replay page's template and script, compiled in (tools/real-explore/embed_asset.cmake).
set(REAL_REPLAY_ASSETS)
foreach(asset IN ITEMS "replay_page.html|kReplayPageHtml" "replay_page.js|kReplayPageJs")
  string(REPLACE "|" ";" parts "${asset}")
  list(GET parts 0 file)
  list(GET parts 1 name)
  set(out "${CMAKE_CURRENT_BINARY_DIR}/generated/${file}.cpp")
  add_custom_command(OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} "-DIN=${CMAKE_CURRENT_SOURCE_DIR}/real-explore/${file}" "-DOUT=${out}" "-DNAME=${name}"
      -P "${CMAKE_CURRENT_SOURCE_DIR}/real-explore/embed_asset.cmake"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/real-explore/${file}" "${CMAKE_CURRENT_SOURCE_DIR}/real-explore/embed_asset.cmake"
    COMMENT "Embedding ${file}")
  list(APPEND REAL_REPLAY_ASSETS "${out}")
endforeach()

add_library(real_explore_lib STATIC
  real-explore/cli.cpp
  real-explore/app.cpp
  real-explore/report.cpp
  real-explore/map_file.cpp
  real-explore/progress.cpp
  real-explore/canvas.cpp
  real-explore/plot.cpp
  real-explore/pictures.cpp
  real-explore/bench.cpp
  real-explore/process.cpp
  real-explore/output_folder.cpp
  real-explore/signals.cpp
  real-explore/sweep.cpp
  real-explore/scenario_request.cpp
  real-explore/replay_page.cpp
  ${REAL_REPLAY_ASSETS})
target_include_directories(real_explore_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(real_explore_lib SYSTEM PRIVATE ${REAL_STB_INCLUDE_DIR})
target_compile_definitions(real_explore_lib PRIVATE REAL_THREE_JS_DIR="${REAL_THREE_JS_DIR}")
target_compile_features(real_explore_lib PUBLIC cxx_std_17)
set_target_properties(real_explore_lib PROPERTIES CXX_EXTENSIONS OFF)
# real::yaml: the --config file decides a run's speed (and a sweep's) before any run starts.
target_link_libraries(real_explore_lib PUBLIC real::sim real::baselines real::yaml CLI11::CLI11 nlohmann_json::nlohmann_json)
real_set_warnings(real_explore_lib)

add_executable(real-explore real-explore/main.cpp real-explore/run_one.cpp)
target_link_libraries(real-explore PRIVATE real_explore_lib)
set_target_properties(real-explore PROPERTIES CXX_EXTENSIONS OFF)
real_set_warnings(real-explore)
install(TARGETS real-explore RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
