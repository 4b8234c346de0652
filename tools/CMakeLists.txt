add_executable(mosearch mosearch/main.cpp)
target_link_libraries(mosearch PRIVATE motion_search::motion_search engine::assets engine::anim CLI11::CLI11 nlohmann_json::nlohmann_json)
engine_set_warnings(mosearch)

add_executable(make_motion_library make_motion_library/main.cpp)
target_link_libraries(make_motion_library PRIVATE engine::assets engine::anim)
engine_set_warnings(make_motion_library)

add_executable(make_character make_character/main.cpp)
target_link_libraries(make_character PRIVATE engine::assets engine::anim TinyGLTF::TinyGLTF)
engine_set_warnings(make_character)

add_executable(fit_sensor_models fit_sensor_models/main.cpp)
target_link_libraries(fit_sensor_models PRIVATE engine::assets engine::anim)
engine_set_warnings(fit_sensor_models)

add_executable(bodytrack bodytrack/main.cpp)
target_link_libraries(bodytrack PRIVATE engine::scene engine::bodytrack engine::input engine::assets motion_search::motion_search CLI11::CLI11)
engine_set_warnings(bodytrack)
