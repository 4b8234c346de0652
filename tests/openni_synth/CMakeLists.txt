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
