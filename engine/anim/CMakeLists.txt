engine_add_library(NAME engine_anim ALIAS engine::anim
  SOURCES src/skeleton.cpp src/pose.cpp src/clip.cpp src/euler.cpp src/body.cpp src/body_map.cpp src/body_map_structure.cpp src/kinect_sim.cpp src/sensor_model.cpp src/blend.cpp src/retarget.cpp
  DEPS engine::core glm::glm)
target_compile_definitions(engine_anim PUBLIC GLM_ENABLE_EXPERIMENTAL GLM_FORCE_DEPTH_ZERO_TO_ONE)
