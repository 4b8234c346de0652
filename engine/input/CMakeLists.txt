engine_add_library(NAME engine_input ALIAS engine::input
  SOURCES src/body_source.cpp src/body_input.cpp src/openni_source.cpp src/oni_check.cpp
          src/depth_source.cpp src/freenect_source.cpp
  DEPS engine::ecs engine::anim engine::bodytrack engine::core
  PRIVATE_DEPS PkgConfig::OPENNI2 nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS} Threads::Threads)
target_compile_options(engine_input PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wno-unused-parameter>)
# libfreenect's header only: the library is loaded at run time (freenect_source.hpp says why)
target_include_directories(engine_input PRIVATE $<TARGET_PROPERTY:PkgConfig::FREENECT,INTERFACE_INCLUDE_DIRECTORIES>)
get_filename_component(_fakenect_dir "${ENGINE_FAKENECT_LIBRARY}" DIRECTORY)
if(NOT ENGINE_FAKENECT_LIBRARY)
  set(_fakenect_dir "")
endif()
target_compile_definitions(engine_input PRIVATE ENGINE_FREENECT_SONAME="${ENGINE_FREENECT_SONAME}"
                                                ENGINE_FAKENECT_DIR="${_fakenect_dir}")
# A recording is read once through OpenNI's file driver in this helper before the engine opens it
# (oni_check.hpp): a damaged recording that crashes the driver kills the helper, not the engine.
add_executable(engine_oni_probe oni_probe/main.cpp)
target_link_libraries(engine_oni_probe PRIVATE PkgConfig::OPENNI2)
target_compile_options(engine_oni_probe PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-Wno-unused-parameter>)
add_dependencies(engine_input engine_oni_probe)
target_compile_definitions(engine_input PRIVATE ENGINE_ONI_PROBE_PATH="$<TARGET_FILE:engine_oni_probe>")
