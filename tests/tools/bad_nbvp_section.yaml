# A planner options file whose nbvp section holds a bad value (tests/tools/CMakeLists.txt).
v_max: 1.0
nbvp:
  lambda: -1
