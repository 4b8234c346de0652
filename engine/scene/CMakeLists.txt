# Characters, animation and drawing in the ECS: rigs, clip players, live body puppets, a
# following camera, drawing and frame output as components and systems (scene.hpp: install).
# Depends on the engine only, never on a module.
engine_add_library(NAME engine_scene ALIAS engine::scene
  SOURCES src/rig.cpp src/clip_player.cpp src/puppet.cpp src/screen.cpp src/trace.cpp src/inputs.cpp src/scene.cpp src/depth_render.cpp
  DEPS engine::render engine::render_ui engine::input engine::bodytrack engine::assets engine::anim engine::ecs engine::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
