engine_add_library(NAME engine_bodytrack ALIAS engine::bodytrack
  SOURCES src/depth.cpp src/forest.cpp src/tracker.cpp
  DEPS engine::anim engine::core)
