add_executable(engine_tour engine_tour/main.cpp)
target_link_libraries(engine_tour PRIVATE engine::ecs)
engine_set_warnings(engine_tour)

add_executable(viewer viewer/main.cpp)
target_link_libraries(viewer PRIVATE engine::render engine::assets CLI11::CLI11)
engine_set_warnings(viewer)
