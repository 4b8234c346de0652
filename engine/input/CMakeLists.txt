engine_add_library(NAME engine_input ALIAS engine::input
  SOURCES src/body_source.cpp
  DEPS engine::anim engine::core)
