engine_add_library(NAME engine_ecs ALIAS engine::ecs
  SOURCES src/registry.cpp src/schedule.cpp
  DEPS engine::core)
