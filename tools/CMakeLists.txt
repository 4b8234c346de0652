add_executable(mosearch mosearch/main.cpp)
target_link_libraries(mosearch PRIVATE engine::assets engine::anim CLI11::CLI11 nlohmann_json::nlohmann_json)
engine_set_warnings(mosearch)
