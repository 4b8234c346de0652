# One gtest executable per library, mirroring the source tree. Labels: `slow` for real-data
# evaluation and long runs, `data` for tests that read ../shared/data, `gpu` for lavapipe renders.
add_library(engine_test_support STATIC common/test_support.cpp)
target_include_directories(engine_test_support PUBLIC common)
target_link_libraries(engine_test_support PUBLIC engine::core GTest::gtest)
engine_set_warnings(engine_test_support)

engine_add_test(NAME test_core
  SOURCES engine/core/result_test.cpp engine/core/span2d_test.cpp engine/core/log_test.cpp
          engine/core/time_test.cpp engine/core/fs_test.cpp
  DEPS engine::core)

engine_add_test(NAME test_ecs
  SOURCES engine/ecs/entity_test.cpp engine/ecs/view_test.cpp engine/ecs/context_events_test.cpp
          engine/ecs/schedule_test.cpp engine/ecs/random_ops_test.cpp
  DEPS engine::ecs)

engine_add_test(NAME test_anim
  SOURCES engine/anim/fk_test.cpp engine/anim/body_test.cpp
  DEPS engine::anim)
