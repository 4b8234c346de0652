engine_add_library(NAME engine_assets ALIAS engine::assets
  SOURCES src/bvh.cpp src/body_stream_io.cpp src/labels.cpp src/kinect_datasets.cpp src/deepmimic.cpp
          src/input_formats.cpp
          src/gltf_accessor.cpp src/gltf_anim.cpp src/gltf_model.cpp src/gltf_read.cpp
  DEPS engine::anim engine::core
  PRIVATE_DEPS TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json PkgConfig::STB)
