add_executable(engine_tour engine_tour/main.cpp)
target_link_libraries(engine_tour PRIVATE engine::ecs)
engine_set_warnings(engine_tour)
