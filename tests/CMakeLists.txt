# One gtest executable per library, mirroring the source tree. Labels: `slow` for real-data
# evaluation and long runs, `data` for tests that read ../shared/data, `gpu` for lavapipe renders.
add_library(engine_test_support STATIC common/test_support.cpp)
target_include_directories(engine_test_support PUBLIC common)
target_link_libraries(engine_test_support PUBLIC engine::core GTest::gtest)
target_compile_definitions(engine_test_support PRIVATE ENGINE_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                       ENGINE_TEST_DATA_DIR="${ENGINE_SHARED_DATA_DIR}")
engine_set_warnings(engine_test_support)

# The limit of the tests added with add_test below: a hang guard, not a timing (a test that takes
# 3 s alone took 24 s beside a full build); five times longer in a sanitizer build, as
# engine_add_test's are.
set(ENGINE_HANG_GUARD 300)
if(ENGINE_SANITIZE)
  set(ENGINE_HANG_GUARD 1500)
endif()

add_subdirectory(openni_synth)

engine_add_test(NAME test_core
  SOURCES engine/core/result_test.cpp engine/core/span2d_test.cpp engine/core/log_test.cpp
          engine/core/time_test.cpp engine/core/fs_test.cpp engine/core/process_test.cpp engine/core/main_guard_test.cpp
          engine/core/text_test.cpp
  DEPS engine::core)

engine_add_test(NAME test_ecs
  SOURCES engine/ecs/entity_test.cpp engine/ecs/view_test.cpp engine/ecs/context_events_test.cpp
          engine/ecs/schedule_test.cpp engine/ecs/random_ops_test.cpp
  DEPS engine::ecs)

engine_add_test(NAME test_anim
  SOURCES engine/anim/fk_test.cpp engine/anim/body_test.cpp
  DEPS engine::anim)
# blending and retargeting, on clips of the embedded library (so it also needs the BVH importer)
engine_add_test(NAME test_anim_retarget
  SOURCES engine/anim/blend_retarget_test.cpp
  DEPS engine::anim engine::assets)
# body mapping by skeleton structure: synthetic generic-named rigs, and the glTF characters of
# ../shared/data (CesiumMan, Fox, the robot, VRM samples; those parts skip when it is absent)
engine_add_test(NAME test_anim_body_structure
  SOURCES engine/anim/body_map_structure_test.cpp
  DEPS engine::anim engine::assets)

# sensor models: file format, simulator with a model, fit recovery, the shipped assets/sensors files
engine_add_test(NAME test_anim_sensor
  SOURCES engine/anim/sensor_model_test.cpp engine/anim/kinect_sim_reference.cpp
  DEPS engine::anim engine::assets)
# refit from ../shared/data reproduces assets/sensors byte for byte (skips when the data is absent)
engine_add_test(NAME test_anim_sensor_real_data
  SOURCES engine/anim/sensor_model_real_data_test.cpp
  DEPS engine::anim
  LABELS "data")
target_compile_definitions(test_anim_sensor_real_data PRIVATE ENGINE_FIT_SENSOR_MODELS="$<TARGET_FILE:fit_sensor_models>")
add_dependencies(test_anim_sensor_real_data fit_sensor_models)

engine_add_test(NAME test_assets
  SOURCES engine/assets/bvh_test.cpp engine/assets/body_stream_test.cpp engine/assets/formats_test.cpp
          engine/assets/motion_library_test.cpp
  DEPS engine::assets)
target_compile_definitions(test_assets PRIVATE ENGINE_MAKE_MOTION_LIBRARY="$<TARGET_FILE:make_motion_library>")
add_dependencies(test_assets make_motion_library)

# Real recordings in ../shared/data (skip when absent); slow-ish, labelled so they can run alone.
engine_add_test(NAME test_assets_real_data
  SOURCES engine/assets/real_data_test.cpp
  DEPS engine::assets
  LABELS "data;slow")

# mosearch command line: exit codes and one-line errors.
set(_clip ${PROJECT_SOURCE_DIR}/assets/motion/clips/p1_walk.bvh)
add_test(NAME Mosearch.InspectJson COMMAND mosearch inspect ${_clip} --json)
set_tests_properties(Mosearch.InspectJson PROPERTIES TIMEOUT ${ENGINE_HANG_GUARD} PASS_REGULAR_EXPRESSION "\"standing_height_m\"")
add_test(NAME Mosearch.SimulateWrites COMMAND mosearch simulate ${_clip} --out ${CMAKE_CURRENT_BINARY_DIR}/sim_p1_walk.csv --seed 3)
set_tests_properties(Mosearch.SimulateWrites PROPERTIES TIMEOUT ${ENGINE_HANG_GUARD} PASS_REGULAR_EXPRESSION "wrote .*frames")
add_test(NAME Mosearch.HelpOnSubcommand COMMAND mosearch convert --help)
set_tests_properties(Mosearch.HelpOnSubcommand PROPERTIES TIMEOUT ${ENGINE_HANG_GUARD} PASS_REGULAR_EXPRESSION "--format")

engine_add_test(NAME test_motion_search
  SOURCES modules/motion_search/features_test.cpp modules/motion_search/forest_test.cpp
          modules/motion_search/index_test.cpp modules/motion_search/module_test.cpp
          modules/motion_search/ranking_test.cpp modules/motion_search/performer_test.cpp modules/motion_search/features_speed_test.cpp
          modules/motion_search/eval_spread_test.cpp modules/motion_search/sensor_level_test.cpp
  DEPS motion_search::motion_search)

engine_add_test(NAME test_motion_search_protocols
  SOURCES modules/motion_search/rerank_augment_test.cpp
  DEPS motion_search::motion_search
  LABELS "data"
  TIMEOUT 600)

engine_add_test(NAME test_motion_search_real_data
  SOURCES modules/motion_search/real_data_eval_test.cpp
  DEPS motion_search::motion_search
  LABELS "data;slow"
  TIMEOUT 900)
set(_idx ${CMAKE_CURRENT_BINARY_DIR}/cli_embedded.idx)
add_test(NAME Mosearch.IndexThenQueryJson
  COMMAND sh -c "$<TARGET_FILE:mosearch> index ${PROJECT_SOURCE_DIR}/assets/motion/clips --out ${_idx} --trees 16 && $<TARGET_FILE:mosearch> query --index ${_idx} ${PROJECT_SOURCE_DIR}/assets/motion/streams/p5_kick.csv --json")
set_tests_properties(Mosearch.IndexThenQueryJson PROPERTIES
  TIMEOUT ${ENGINE_HANG_GUARD}
  PASS_REGULAR_EXPRESSION "\"results\":\\[\\{\"clip\":\"p[0-9]_kick\",\"clip_score\":[0-9.e-]+,\"label\":\"kick\",\"label_score\":[0-9.e-]+,\"offset_s\":[0-9.]+,\"rank\":1")
# mosearch query over several streams (JSON Lines, a bad stream among good ones), run without a shell
engine_add_test(NAME test_mosearch_query
  SOURCES modules/motion_search/query_cli_test.cpp
  DEPS engine::core engine::assets motion_search::motion_search nlohmann_json::nlohmann_json)
target_compile_definitions(test_mosearch_query PRIVATE ENGINE_MOSEARCH="$<TARGET_FILE:mosearch>")
add_dependencies(test_mosearch_query mosearch)
# the tools under careless and hostile input (bad numbers, outputs over inputs, special files), and
# each mosearch failure checked for its one error line and exit status
engine_add_test(NAME test_tools_hostile
  SOURCES tools/hostile_input_test.cpp
  DEPS engine::assets nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(test_tools_hostile PRIVATE ENGINE_MOSEARCH="$<TARGET_FILE:mosearch>" ENGINE_BODYTRACK="$<TARGET_FILE:bodytrack>"
  ENGINE_MAKE_CHARACTER="$<TARGET_FILE:make_character>" ENGINE_FIT_SENSOR_MODELS="$<TARGET_FILE:fit_sensor_models>"
  ENGINE_ONI_PROBE="$<TARGET_FILE:engine_oni_probe>")
add_dependencies(test_tools_hostile mosearch bodytrack make_character fit_sensor_models engine_oni_probe)
if(ENGINE_BUILD_SAMPLES)
  target_compile_definitions(test_tools_hostile PRIVATE ENGINE_VIEWER="$<TARGET_FILE:viewer>"
    ENGINE_KINECT_RETRIEVAL="$<TARGET_FILE:kinect_retrieval>" ENGINE_ENGINE_TOUR="$<TARGET_FILE:engine_tour>"
    ENGINE_GAMEPLAY_PROTOTYPE="$<TARGET_FILE:gameplay_prototype>")
  add_dependencies(test_tools_hostile viewer kinect_retrieval engine_tour gameplay_prototype)
endif()

# body polling and playlists in the ECS (engine/input/body_input.hpp); no sensor needed
engine_add_test(NAME test_input
  SOURCES engine/input/body_input_test.cpp engine/input/depth_source_test.cpp
  DEPS engine::input)

# the scene's components and systems without a screen: clip players, puppets, the camera
engine_add_test(NAME test_scene
  SOURCES engine/scene/scene_test.cpp
  DEPS engine::scene engine::assets)

# Render tests: headless on lavapipe, validation layer on (label gpu).
engine_add_test(NAME test_render
  SOURCES engine/render/render_test.cpp
  DEPS engine::render engine::render_ui
  LABELS gpu)
if(ENGINE_SANITIZE)
  # lavapipe's unloaded driver module shows up as an LSan leak (TOOLCHAIN.md section 1)
  set_property(TARGET test_render APPEND PROPERTY COMPILE_DEFINITIONS ENGINE_SANITIZER_BUILD)
endif()
find_program(ENGINE_XVFB Xvfb)
if(ENGINE_XVFB)
  # the swapchain target's resize, under a private virtual X server (skipped elsewhere)
  add_test(NAME RenderWindow.ResizeUnderXvfb
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_under_xvfb.sh $<TARGET_FILE:test_render> --gtest_filter=RenderWindow.*)
  set_tests_properties(RenderWindow.ResizeUnderXvfb PROPERTIES LABELS gpu WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    FAIL_REGULAR_EXPRESSION "SKIPPED|FAILED" PASS_REGULAR_EXPRESSION "\\[  PASSED  \\] 1 test" TIMEOUT ${ENGINE_HANG_GUARD})
endif()
# the samples' tests need the samples (ENGINE_BUILD_SAMPLES=OFF builds and tests the rest)
if(ENGINE_BUILD_SAMPLES)
add_test(NAME Viewer.HeadlessWritesFrames
  COMMAND viewer ${PROJECT_SOURCE_DIR}/assets/characters/humanoid.glb --headless --frames 3
          --width 320 --height 240 --validation --out ${CMAKE_CURRENT_BINARY_DIR}/viewer_out)
set_tests_properties(Viewer.HeadlessWritesFrames PROPERTIES TIMEOUT ${ENGINE_HANG_GUARD} LABELS gpu PASS_REGULAR_EXPRESSION "wrote 3 frames")
# Viewer.BadFileFails, GameplayPrototype.BadStreamFails and KinectRetrieval.BadIndexFails are in
# test_tools_hostile: the exit status and the one error line naming the file
if(ENGINE_XVFB)
  # the windowed path: a real GLFW window and swapchain under a private virtual X server
  add_test(NAME Viewer.WindowedUnderXvfb
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_under_xvfb.sh $<TARGET_FILE:viewer>
            ${PROJECT_SOURCE_DIR}/assets/characters/humanoid.glb --frames 30 --validation)
  set_tests_properties(Viewer.WindowedUnderXvfb PROPERTIES LABELS gpu PASS_REGULAR_EXPRESSION "done, 30 frames" TIMEOUT ${ENGINE_HANG_GUARD})
endif()

# End-to-end: the main demo, headless on lavapipe
engine_add_test(NAME test_kinect_retrieval
  SOURCES samples/kinect_retrieval_test.cpp
  DEPS motion_search::motion_search nlohmann_json::nlohmann_json
  LABELS "gpu;slow"
  TIMEOUT 600)  # the depth replay indexes a small library's tracked copies first
target_compile_definitions(test_kinect_retrieval PRIVATE ENGINE_KINECT_RETRIEVAL="$<TARGET_FILE:kinect_retrieval>"
                                                    ENGINE_MOSEARCH="$<TARGET_FILE:mosearch>")
add_dependencies(test_kinect_retrieval kinect_retrieval mosearch)

# Every known humanoid through the main demo's path: framing checked against the rendered pixels
engine_add_test(NAME test_character_framing
  SOURCES samples/character_framing_test.cpp
  DEPS engine::render nlohmann_json::nlohmann_json
  LABELS "gpu;slow"
  TIMEOUT 600)
target_compile_definitions(test_character_framing PRIVATE ENGINE_KINECT_RETRIEVAL="$<TARGET_FILE:kinect_retrieval>")
add_dependencies(test_character_framing kinect_retrieval)

# End-to-end: the gameplay sample, headless on lavapipe, its trace checked against the inputs
engine_add_test(NAME test_gameplay_prototype
  SOURCES samples/gameplay_prototype_test.cpp
  DEPS motion_search::motion_search nlohmann_json::nlohmann_json
  LABELS "gpu;slow")
target_compile_definitions(test_gameplay_prototype PRIVATE ENGINE_GAMEPLAY_PROTOTYPE="$<TARGET_FILE:gameplay_prototype>")
add_dependencies(test_gameplay_prototype gameplay_prototype)
endif()

add_test(NAME Mosearch.ExportGlbAndBvh
  COMMAND sh -c "$<TARGET_FILE:mosearch> index ${PROJECT_SOURCE_DIR}/assets/motion/clips --out ${CMAKE_CURRENT_BINARY_DIR}/export.idx --trees 8 && $<TARGET_FILE:mosearch> export --index ${CMAKE_CURRENT_BINARY_DIR}/export.idx --clip p2_kick --offset-s 0.5 --length-s 2 --character ${PROJECT_SOURCE_DIR}/assets/characters/humanoid.glb --out ${CMAKE_CURRENT_BINARY_DIR}/kick.glb && $<TARGET_FILE:mosearch> export --index ${CMAKE_CURRENT_BINARY_DIR}/export.idx --clip p2_kick --character ${PROJECT_SOURCE_DIR}/assets/characters/humanoid.glb --out ${CMAKE_CURRENT_BINARY_DIR}/kick.bvh && $<TARGET_FILE:mosearch> inspect ${CMAKE_CURRENT_BINARY_DIR}/kick.glb && $<TARGET_FILE:mosearch> inspect ${CMAKE_CURRENT_BINARY_DIR}/kick.bvh")
set_tests_properties(Mosearch.ExportGlbAndBvh PROPERTIES TIMEOUT ${ENGINE_HANG_GUARD} PASS_REGULAR_EXPRESSION "clip p2_kick: 22 joints, 61 frames.*clip kick: 22 joints")

# OpenNI2: the real library with the synthetic driver, from a private folder (no /usr changes)
add_executable(test_openni engine/input/openni_test.cpp)
target_link_libraries(test_openni PRIVATE engine::input engine::bodytrack engine_test_support GTest::gtest_main)
engine_set_warnings(test_openni)
add_dependencies(test_openni SynthDepth FakeNiTE2)
add_test(NAME OpenNi.SyntheticDeviceAndRecording COMMAND test_openni --gtest_filter=OpenNi.*)
add_test(NAME OpenNi.Unplugged COMMAND test_openni --gtest_filter=OpenNiUnplug.*)
set_tests_properties(OpenNi.SyntheticDeviceAndRecording PROPERTIES
  ENVIRONMENT "LD_LIBRARY_PATH=${ENGINE_OPENNI_PRIVATE}/lib" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TIMEOUT ${ENGINE_HANG_GUARD})
add_test(NAME OpenNi.WithNiteUserTracker COMMAND test_openni --gtest_filter=OpenNiNite.*)
set_tests_properties(OpenNi.WithNiteUserTracker PROPERTIES
  ENVIRONMENT "LD_LIBRARY_PATH=${ENGINE_OPENNI_PRIVATE}/lib:${ENGINE_FAKE_NITE_DIR}" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TIMEOUT ${ENGINE_HANG_GUARD})
set_tests_properties(OpenNi.Unplugged PROPERTIES
  ENVIRONMENT "LD_LIBRARY_PATH=${ENGINE_OPENNI_PRIVATE}/lib;SYNTH_DEPTH_DISCONNECT_AFTER=10" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TIMEOUT ${ENGINE_HANG_GUARD})
# libfreenect (engine/input/freenect_source.hpp): the disparity model and the fakenect writer; the
# real library without a Kinect; replays under Debian's fakenect library, put first on
# LD_LIBRARY_PATH as Debian's `fakenect` wrapper does. fakenect reads one recording per process,
# so each replay is a ctest test (a process) of its own. Skipped when fakenect is not installed.
add_executable(test_freenect engine/input/freenect_test.cpp)
target_link_libraries(test_freenect PRIVATE engine::input engine_test_support GTest::gtest_main)
engine_set_warnings(test_freenect)
# a stand-in libfreenect that can be unplugged or stall mid-capture (loaded by path)
add_library(SynthFreenect SHARED freenect_synth/synth_freenect.cpp)
target_include_directories(SynthFreenect PRIVATE $<TARGET_PROPERTY:PkgConfig::FREENECT,INTERFACE_INCLUDE_DIRECTORIES>)
engine_set_warnings(SynthFreenect)
add_dependencies(test_freenect SynthFreenect)
target_compile_definitions(test_freenect PRIVATE ENGINE_SYNTH_FREENECT="$<TARGET_FILE:SynthFreenect>")
get_filename_component(_fakenect_dir "${ENGINE_FAKENECT_LIBRARY}" DIRECTORY)
add_test(NAME Freenect.DepthModelAndWriter COMMAND test_freenect --gtest_filter=KinectDepth.*:FakenectWrite.*:FreenectLibrary.*)
add_test(NAME Freenect.NoKinectWithTheRealLibrary COMMAND test_freenect --gtest_filter=FreenectDevice.*)
add_test(NAME Freenect.UnpluggedOrStalledDevice COMMAND test_freenect --gtest_filter=FreenectSynth.*)
add_test(NAME Fakenect.MissingOrDamagedRecording COMMAND test_freenect --gtest_filter=FakenectMissing.*)
add_test(NAME Fakenect.ReplaysTheWrittenDepthInMm COMMAND test_freenect --gtest_filter=FakenectReplay.ReplaysTheWrittenDepthInMm)
add_test(NAME Fakenect.TrackedBodiesFollowTheMovingFigure COMMAND test_freenect --gtest_filter=FakenectReplay.TrackedBodiesFollowTheMovingFigure)
# a GTEST_SKIP (no fakenect, a Kinect attached, no tracker model) shows as skipped, not passed
set(_gtest_skipped "\\[  SKIPPED \\]")
set_tests_properties(Freenect.DepthModelAndWriter Freenect.NoKinectWithTheRealLibrary Freenect.UnpluggedOrStalledDevice PROPERTIES
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TIMEOUT ${ENGINE_HANG_GUARD} SKIP_REGULAR_EXPRESSION "${_gtest_skipped}")
set_tests_properties(Fakenect.MissingOrDamagedRecording Fakenect.ReplaysTheWrittenDepthInMm Fakenect.TrackedBodiesFollowTheMovingFigure
  PROPERTIES ENVIRONMENT "LD_LIBRARY_PATH=${_fakenect_dir}" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TIMEOUT ${ENGINE_HANG_GUARD}
             SKIP_REGULAR_EXPRESSION "${_gtest_skipped}")
# end to end (label gpu): depth the renderer draws of a held-out clip -> a fakenect recording ->
# FreenectSource under fakenect -> the shipped depth tracker, checked against the clip's joints
add_executable(test_fakenect_tracking engine/input/fakenect_tracking_test.cpp)
target_link_libraries(test_fakenect_tracking PRIVATE engine::scene engine::input engine::bodytrack engine::assets engine_test_support
  GTest::gtest_main)
engine_set_warnings(test_fakenect_tracking)
if(ENGINE_SANITIZE)
  target_compile_definitions(test_fakenect_tracking PRIVATE ENGINE_SANITIZER_BUILD)
endif()
add_test(NAME Fakenect.RenderedClipThroughTheTracker COMMAND test_fakenect_tracking)
set_tests_properties(Fakenect.RenderedClipThroughTheTracker PROPERTIES LABELS gpu
  ENVIRONMENT "LD_LIBRARY_PATH=${_fakenect_dir}" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TIMEOUT ${ENGINE_HANG_GUARD}
  SKIP_REGULAR_EXPRESSION "${_gtest_skipped}")
if(ENGINE_XVFB AND ENGINE_BUILD_SAMPLES)
  add_test(NAME KinectRetrieval.WindowedUnderXvfb
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_under_xvfb.sh $<TARGET_FILE:kinect_retrieval> --frames 60 --validation
            --stream ${PROJECT_SOURCE_DIR}/assets/motion/streams/p5_wave.csv --out ${CMAKE_CURRENT_BINARY_DIR}/kr_window)
  set_tests_properties(KinectRetrieval.WindowedUnderXvfb PROPERTIES LABELS gpu PASS_REGULAR_EXPRESSION "kinect_retrieval: 60 frames" TIMEOUT ${ENGINE_HANG_GUARD})
  add_test(NAME GameplayPrototype.WindowedUnderXvfb
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_under_xvfb.sh $<TARGET_FILE:gameplay_prototype> --frames 60 --validation
            --out ${CMAKE_CURRENT_BINARY_DIR}/gameplay_window)
  set_tests_properties(GameplayPrototype.WindowedUnderXvfb PROPERTIES LABELS gpu PASS_REGULAR_EXPRESSION "gameplay_prototype: 60 frames, .* windowed" TIMEOUT ${ENGINE_HANG_GUARD})
endif()

# the depth body tracker: forest, segmentation and sensor artefacts on synthetic depth
engine_add_test(NAME test_bodytrack
  SOURCES engine/bodytrack/forest_test.cpp
  DEPS engine::bodytrack)
# depth shots of a character drawn on lavapipe, and the shipped body tracker on them
engine_add_test(NAME test_depth_render
  SOURCES engine/scene/depth_render_test.cpp
  DEPS engine::scene engine::bodytrack engine::assets
  LABELS gpu)
if(ENGINE_SANITIZE)
  set_property(TARGET test_depth_render APPEND PROPERTY COMPILE_DEFINITIONS ENGINE_SANITIZER_BUILD)
endif()
