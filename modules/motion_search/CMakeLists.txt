# The motion-search module: features, weighted forest, motion index. Depends on core, anim,
# assets (never on render).
engine_add_library(NAME motion_search ALIAS motion_search::motion_search
  SOURCES src/feature_layout.cpp src/forest.cpp src/index_build.cpp src/index_format.cpp src/index_query.cpp src/clip_sources.cpp src/baselines.cpp src/eval.cpp src/eval_real.cpp src/augment.cpp src/rerank.cpp src/retriever.cpp src/module.cpp src/result_json.cpp src/options_text.cpp src/sensor_level.cpp
  DEPS engine::anim engine::assets engine::input engine::ecs engine::core Threads::Threads nlohmann_json::nlohmann_json)
