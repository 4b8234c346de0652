add_executable(engine_tour engine_tour/main.cpp)
target_link_libraries(engine_tour PRIVATE engine::ecs)
engine_set_warnings(engine_tour)

add_executable(viewer viewer/main.cpp)
target_link_libraries(viewer PRIVATE engine::render engine::assets CLI11::CLI11)
engine_set_warnings(viewer)

add_executable(kinect_retrieval kinect_retrieval/main.cpp kinect_retrieval/retrieval_demo.cpp kinect_retrieval/depth_replay.cpp)
target_link_libraries(kinect_retrieval PRIVATE motion_search::motion_search engine::scene engine::render engine::assets engine::input engine::bodytrack
  CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::IMGUI)
engine_set_warnings(kinect_retrieval)

# the gameplay sample: the engine's scene components and systems plus the module's install, nothing else
add_executable(gameplay_prototype gameplay_prototype/main.cpp)
target_link_libraries(gameplay_prototype PRIVATE motion_search::motion_search engine::scene CLI11::CLI11)
engine_set_warnings(gameplay_prototype)
