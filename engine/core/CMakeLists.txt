engine_add_library(NAME engine_core ALIAS engine::core
  SOURCES src/error.cpp src/log.cpp src/time.cpp src/fs.cpp src/process.cpp src/text.cpp
  DEPS fmt::fmt)
target_compile_definitions(engine_core PRIVATE ENGINE_DEFAULT_ASSETS_DIR="${ENGINE_ASSETS_DIR}")
