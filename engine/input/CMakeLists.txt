engine_add_library(NAME engine_input ALIAS engine::input
  SOURCES src/body_source.cpp src/body_input.cpp src/openni_source.cpp src/oni_check.cpp
  DEPS engine::ecs engine::anim engine::core
  PRIVATE_DEPS PkgConfig::OPENNI2 ${CMAKE_DL_LIBS})
target_compile_options(engine_input PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wno-unused-parameter>)
