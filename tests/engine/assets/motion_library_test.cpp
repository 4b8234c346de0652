// The embedded motion library: complete, importable, human, and identical to what its generator
// writes today (so the committed files never drift from the code that made them).

#include <engine/anim/body_map.hpp>
#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/bvh.hpp>
#include <engine/assets/labels.hpp>
#include <engine/core/fs.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <set>

using namespace engine;

namespace {
std::filesystem::path library() { return test::source_dir() / "assets" / "motion"; }
}  // namespace

TEST(MotionLibrary, TenClassesFourPerformersAllImport) {
  auto rows = assets::labels_load(library() / "labels.csv");
  ASSERT_TRUE(rows) << rows.error().message;
  std::map<std::string, std::set<std::string>> performers_per_class;
  std::set<double> heights;
  for (const auto& r : *rows) {
    auto clip = assets::bvh_load(r.file);
    ASSERT_TRUE(clip) << clip.error().message;
    EXPECT_GE(clip->duration_s(), 3.0);
    auto m = anim::body_map_auto(clip->skeleton);
    ASSERT_TRUE(m) << m.error().message;
    double h = anim::body_standing_height(clip->skeleton, *m);
    EXPECT_GE(h, 1.3);
    EXPECT_LE(h, 2.0);
    heights.insert(std::round(h * 100) / 100);
    performers_per_class[r.label].insert(r.columns.at("subject"));
  }
  EXPECT_GE(performers_per_class.size(), 10u);
  for (const auto& [label, who] : performers_per_class) EXPECT_GE(who.size(), 4u) << label;
  EXPECT_GE(heights.size(), 4u);  // performers differ in proportions
}

TEST(MotionLibrary, HeldOutStreamsCarryLabels) {
  auto rows = assets::labels_load(library() / "streams" / "labels.csv");
  ASSERT_TRUE(rows) << rows.error().message;
  EXPECT_GE(rows->size(), 10u);
  for (const auto& r : *rows) {
    auto s = assets::body_stream_load(r.file);
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_EQ(s->meta_value("label"), r.label);
    EXPECT_EQ(s->meta_value("source"), "simulator");
    EXPECT_GE(s->duration_s(), 3.0);
  }
}

TEST(MotionLibrary, CyclesAreNotIdentical) {
  // A metronome would repeat the same pose exactly one cycle later; people do not.
  auto clip = assets::bvh_load(library() / "clips" / "p1_walk.bvh");
  ASSERT_TRUE(clip);
  auto m = anim::body_map_auto(clip->skeleton).value();
  auto s = anim::clip_to_body_stream(*clip, m);
  // find the best repeat of frame 10 between 0.8 and 1.6 s later, relative to the torso
  auto rel = [&](std::size_t f, anim::BodyJoint j) { return s.frames[f][j] - s.frames[f][anim::BodyJoint::torso]; };
  double best = 1e9;
  for (std::size_t g = 10 + 24; g < std::min<std::size_t>(s.frames.size(), 10 + 48); ++g) {
    double d = 0;
    for (std::size_t j = 0; j < anim::kBodyJoints; ++j) d += glm::length(rel(10, anim::BodyJoint(j)) - rel(g, anim::BodyJoint(j)));
    best = std::min(best, d);
  }
  EXPECT_GT(best, 0.02);  // some centimetres of difference summed over joints
  EXPECT_LT(best, 1.5);   // but it is still the same action
}

TEST(MotionLibrary, RegeneratesIdentically) {
  auto out = test::temp_dir() / "motion";
  std::string cmd = std::string(ENGINE_MAKE_MOTION_LIBRARY) + " " + out.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  int compared = 0;
  for (auto& e : std::filesystem::recursive_directory_iterator(out)) {
    if (!e.is_regular_file()) continue;
    auto rel = std::filesystem::relative(e.path(), out);
    auto a = core::read_file(e.path()), b = core::read_file(library() / rel);
    ASSERT_TRUE(b) << "missing from assets/motion: " << rel;
    EXPECT_TRUE(*a == *b) << rel << " differs from its generator's output: run build/bin/make_motion_library assets/motion";
    ++compared;
  }
  EXPECT_GE(compared, 50);
}
