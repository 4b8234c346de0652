# The synthetic OpenNI2 driver and a private OpenNI2 folder to load it from (lib/ with a copy of
# libOpenNI2.so.0, lib/OpenNI2/Drivers/ with this driver and Debian's file-playback driver), so
# tests exercise the real OpenNI2 library without touching /usr. Run with LD_LIBRARY_PATH=<dir>/lib.
add_library(SynthDepth SHARED synth_depth_driver.cpp)
target_link_libraries(SynthDepth PRIVATE PkgConfig::OPENNI2 Threads::Threads)
target_compile_options(SynthDepth PRIVATE -w)  # the vendor header trips -Wall; our code is small
set(ENGINE_OPENNI_PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/openni_private CACHE INTERNAL "")
find_file(ENGINE_OPENNI2_SO libOpenNI2.so.0 PATHS /usr/lib/x86_64-linux-gnu /usr/lib REQUIRED)
get_filename_component(_openni_dir ${ENGINE_OPENNI2_SO} DIRECTORY)
add_custom_command(TARGET SynthDepth POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ENGINE_OPENNI_PRIVATE}/lib/OpenNI2/Drivers
  COMMAND ${CMAKE_COMMAND} -E copy ${ENGINE_OPENNI2_SO} ${ENGINE_OPENNI_PRIVATE}/lib/libOpenNI2.so.0
  COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:SynthDepth> ${ENGINE_OPENNI_PRIVATE}/lib/OpenNI2/Drivers/libSynthDepth.so.0
  COMMAND ${CMAKE_COMMAND} -E create_symlink ${_openni_dir}/OpenNI2/Drivers/libOniFile.so.0 ${ENGINE_OPENNI_PRIVATE}/lib/OpenNI2/Drivers/libOniFile.so.0
  VERBATIM)

# A stand-in libNiTE2.so (separate folder: the other OpenNI2 tests must see no NiTE2)
add_library(FakeNiTE2 SHARED fake_nite.cpp)
target_link_libraries(FakeNiTE2 PRIVATE PkgConfig::OPENNI2)
set_target_properties(FakeNiTE2 PROPERTIES OUTPUT_NAME NiTE2 LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fake_nite)
set(ENGINE_FAKE_NITE_DIR ${CMAKE_CURRENT_BINARY_DIR}/fake_nite CACHE INTERNAL "")
