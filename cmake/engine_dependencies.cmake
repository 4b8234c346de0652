# Every third-party dependency comes from a Debian 12 package and is found here, the CMake way.
# A missing one stops configuration with the name of the package that provides it
# (tools/demo.sh and tools/test.sh install them all; see tools/deps.sh).

macro(engine_find_config name debian_package)
  find_package(${name} ${ARGN} CONFIG QUIET)
  if(NOT ${name}_FOUND)
    message(FATAL_ERROR "Missing dependency ${name}: install the Debian package '${debian_package}' "
                        "(apt-get install ${debian_package}), or run tools/demo.sh as root.")
  endif()
endmacro()

macro(engine_find_module name debian_package)
  find_package(${name} ${ARGN} QUIET)
  if(NOT ${name}_FOUND)
    message(FATAL_ERROR "Missing dependency ${name}: install the Debian package '${debian_package}' "
                        "(apt-get install ${debian_package}), or run tools/demo.sh as root.")
  endif()
endmacro()

macro(engine_find_pkgconfig prefix module debian_package)
  pkg_check_modules(${prefix} QUIET IMPORTED_TARGET ${module})
  if(NOT ${prefix}_FOUND)
    message(FATAL_ERROR "Missing dependency ${module} (pkg-config): install the Debian package "
                        "'${debian_package}' (apt-get install ${debian_package}), or run tools/demo.sh as root.")
  endif()
endmacro()

engine_find_module(PkgConfig pkg-config)
engine_find_module(Threads libc6-dev)          # must precede glslang (TOOLCHAIN.md 2.1)
if(NOT ENGINE_FUZZ)  # the renderer's and the tools' dependencies; the fuzz build has neither
  engine_find_module(Vulkan libvulkan-dev)       # Vulkan::Vulkan, Vulkan::glslangValidator
  engine_find_config(glslang glslang-dev)        # needs glslang-tools too (TOOLCHAIN.md 2.2)
  engine_find_config(glfw3 libglfw3-dev 3.3)     # target: glfw
  engine_find_config(CLI11 libcli11-dev)         # CLI11::CLI11
  engine_find_pkgconfig(IMGUI imgui libimgui-dev)  # PkgConfig::IMGUI (Dear ImGui + its GLFW/Vulkan backends)
endif()
engine_find_config(glm libglm-dev)             # glm::glm
engine_find_config(TinyGLTF libtinygltf-dev)   # TinyGLTF::TinyGLTF
engine_find_config(nlohmann_json nlohmann-json3-dev)
engine_find_config(fmt libfmt-dev)             # fmt::fmt
engine_find_pkgconfig(STB stb libstb-dev)              # PkgConfig::STB
engine_find_pkgconfig(OPENNI2 libopenni2 libopenni2-dev) # PkgConfig::OPENNI2
# libfreenect (Kinect for Xbox 360): found here for its header; engine::input loads the library
# itself at run time (dlopen of its soname, so a missing libfreenect0.5 is one clear message, not
# a program that cannot start, and LD_LIBRARY_PATH can swap in fakenect's replay library)
engine_find_pkgconfig(FREENECT libfreenect libfreenect-dev)  # PkgConfig::FREENECT (headers only)
set(ENGINE_FREENECT_SONAME "libfreenect.so.${FREENECT_VERSION}" CACHE INTERNAL "")
find_file(ENGINE_FAKENECT_LIBRARY ${ENGINE_FREENECT_SONAME} PATHS ${FREENECT_LIBDIR}/fakenect NO_DEFAULT_PATH)
if(ENGINE_BUILD_TESTS)
  engine_find_module(GTest libgtest-dev)       # GTest::gtest_main, GTest::gmock
  include(GoogleTest)
endif()
if(ENGINE_BUILD_BENCH)
  engine_find_config(benchmark libbenchmark-dev) # benchmark::benchmark
endif()
find_program(ENGINE_FFMPEG ffmpeg)             # optional: mp4 output of headless runs
