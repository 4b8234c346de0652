// Refitting the sensor models from ../shared/data reproduces the shipped assets/sensors files
// byte for byte (the generator is deterministic). Skips when the data is absent.

#include "test_support.hpp"

#include <engine/core/fs.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

TEST(SensorModelRealData, RefitReproducesShippedFiles) {
  ENGINE_REQUIRE_DATA(data, "");
  for (const char* sub : {"cmu_bvh_mb", "utkinect_action3d", "msr_action3d", "msrc12_kinect_gestures"})
    if (!std::filesystem::exists(data / sub)) GTEST_SKIP() << "real data folder '" << sub << "' not found";
  auto out = engine::test::temp_dir();
  auto r = engine::test::run_tool(ENGINE_FIT_SENSOR_MODELS, {"--data", data.string(), "--out", out.string()});
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* name : {"utkinect.sensor", "msr3d.sensor", "msrc12.sensor"}) {
    auto fresh = engine::core::read_file(out / name);
    auto shipped = engine::core::read_file(engine::test::source_dir() / "assets/sensors" / name);
    ASSERT_TRUE(fresh) << fresh.error().message;
    ASSERT_TRUE(shipped) << shipped.error().message;
    EXPECT_EQ(*fresh, *shipped) << name << " differs from a fresh fit: rerun "
                                << "build/bin/fit_sensor_models --data ../shared/data --out assets/sensors";
  }
}

TEST(SensorModelRealData, ToolFailsWithOneLineOnMissingData) {
  auto out = engine::test::temp_dir();
  auto r = engine::test::run_tool(ENGINE_FIT_SENSOR_MODELS, {"--data", "/no/such/folder", "--out", out.string()});
  EXPECT_EQ(r.signal, 0) << r.err;
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_EQ(r.err.rfind("fit_sensor_models: error: /no/such/folder", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}
