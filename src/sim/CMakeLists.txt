# real::sim — the headless simulator. Built only with REAL_BUILD_SIM; the core never links it.
find_package(sdformat12 REQUIRED)
find_package(assimp REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fcl REQUIRED)

file(GLOB_RECURSE REAL_SIM_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
if(REAL_SIM_SOURCES)
  add_library(real_sim STATIC ${REAL_SIM_SOURCES})
  add_library(real::sim ALIAS real_sim)
  set_target_properties(real_sim PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_EXTENSIONS OFF EXPORT_NAME sim)
  target_compile_features(real_sim PUBLIC cxx_std_17)
  target_link_libraries(real_sim
    PUBLIC real::real
    PRIVATE sdformat12::sdformat12 assimp::assimp embree Ceres::ceres yaml-cpp fcl)
  # scenario.cpp shares real::yaml's private document checks (src/io/yaml_document.hpp).
  target_include_directories(real_sim PRIVATE "${PROJECT_SOURCE_DIR}/src")
  real_set_warnings(real_sim)
endif()
