#include <engine/assets/bvh.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

using namespace engine;

namespace {
// Two joints, tabs, a frame time without a leading zero, XYZ on the child, an End Site.
const char* kSmall =
    "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation \n"
    "\tJOINT Arm\n\t{\n\t\tOFFSET 100 0 0\n\t\tCHANNELS 3 Xrotation Yrotation Zrotation\n"
    "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 50 0\n\t\t}\n\t}\n}\n"
    "MOTION\nFrames:\t2\nFrame Time: .5\n"
    "0 90 0 0 0 0 0 0 0\n"
    "10 90 0 0 90 0 0 0 90\n";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}
}  // namespace

TEST(Bvh, ParsesSmallFileWithUnitsAndChannelOrder) {
  assets::BvhInfo info;
  auto clip = assets::bvh_parse(kSmall, "small.bvh", {}, &info);
  ASSERT_TRUE(clip) << clip.error().message;
  EXPECT_EQ(clip->frames(), 2u);
  EXPECT_DOUBLE_EQ(clip->fps, 2.0);
  EXPECT_DOUBLE_EQ(info.metres_per_unit, 0.01);  // 150 units tip to tip: centimetres
  ASSERT_EQ(clip->skeleton.size(), 2u);
  ASSERT_TRUE(clip->skeleton.end_site(1).has_value());
  EXPECT_NEAR(clip->skeleton.end_site(1)->y, 0.5f, 1e-6f);
  auto g0 = anim::global_positions(clip->skeleton, clip->pose(0));
  EXPECT_NEAR(g0[1].x, 1.0f, 1e-5f);
  EXPECT_NEAR(g0[1].y, 0.9f, 1e-5f);
  // frame 1: root yaw 90 about y (Zrotation Yrotation Xrotation = 0 90 0): arm (1,0,0) -> (0,0,-1)
  auto g1 = anim::global_positions(clip->skeleton, clip->pose(1));
  EXPECT_NEAR(g1[0].x, 0.1f, 1e-5f);
  EXPECT_NEAR(g1[1].z, -1.0f, 1e-5f);
  EXPECT_NEAR(g1[1].x, 0.1f, 1e-5f);
}

TEST(Bvh, OverridesUnitsAndFps) {
  assets::BvhOptions o;
  o.metres_per_unit = 1.0;
  o.fps = 120.0;
  auto clip = assets::bvh_parse(kSmall, "small.bvh", o);
  ASSERT_TRUE(clip);
  EXPECT_DOUBLE_EQ(clip->fps, 120.0);
  EXPECT_NEAR(clip->skeleton.offsets()[1].x, 100.0f, 1e-4f);
}

TEST(Bvh, DetectsUnitScales) {
  EXPECT_DOUBLE_EQ(assets::bvh_detect_metres_per_unit(2.0), 1.0);
  EXPECT_DOUBLE_EQ(assets::bvh_detect_metres_per_unit(190.0), 0.01);
  EXPECT_NEAR(assets::bvh_detect_metres_per_unit(34.0), 0.056444, 1e-5);  // CMU ASF units
  EXPECT_DOUBLE_EQ(assets::bvh_detect_metres_per_unit(1800.0), 0.001);
}

TEST(Bvh, MalformedFilesGiveFileAndLine) {
  struct Case {
    std::string text, expect;
  };
  const std::string s = kSmall;
  std::vector<Case> cases = {
      {"", "expected HIERARCHY"},
      {s.substr(0, s.size() / 2), "small.bvh:"},                                     // truncated header
      {s.substr(0, s.size() - 22), "truncated"},                                     // missing frame
      {replace(s, "10 90 0 0 90 0 0 0 90", "10 90 0 0 90 0 0 0"), "expected 9 channel values, found 8"},
      {replace(s, "10 90 0 0 90 0 0 0 90", "10 90 0 0 90 0 0 x 90"), "not a finite number"},
      {replace(s, "10 90 0 0 90 0 0 0 90", "10 90 0 0 nan 0 0 0 90"), "not a finite number"},
      {replace(s, "CHANNELS 3 Xrotation", "CHANNELS 3 Wrotation"), "unknown channel"},
      {replace(s, "Frame Time: .5", "Frame Time: -1"), "Frame Time"},
      {replace(s, "OFFSET 100 0 0", "OFFSET 100 0"), "OFFSET"},
  };
  for (const auto& c : cases) {
    auto r = assets::bvh_parse(c.text, "small.bvh");
    ASSERT_FALSE(r) << "accepted: " << c.expect;
    EXPECT_NE(r.error().message.find(c.expect), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("small.bvh"), std::string::npos) << r.error().message;
  }
  // the audit's cases (2026-12-18): a channel given twice, and a count or time missing from its
  // line (the error named the next line and its first word)
  const std::vector<Case> more = {
      {replace(s, "CHANNELS 3 Xrotation Yrotation Zrotation", "CHANNELS 3 Zrotation Zrotation Zrotation"),
       "small.bvh:9: channel 'Zrotation' appears twice in joint 'Arm'"},
      {replace(s, "Frames:\t2", "Frames:"), "small.bvh:17: 'Frames:' without a frame count on its line"},
      {replace(s, "Frame Time: .5", "Frame Time:"), "small.bvh:18: 'Frame Time:' without a value on its line"},
  };
  for (const auto& c : more) {
    auto r = assets::bvh_parse(c.text, "small.bvh");
    ASSERT_FALSE(r) << "accepted: " << c.expect;
    EXPECT_NE(r.error().message.find(c.expect), std::string::npos) << "expected: " << c.expect << "\n got: " << r.error().message;
  }
  auto wrong_line = assets::bvh_parse(replace(s, "10 90 0 0 90 0 0 0 90", "10 90 0 0 90 0 0 0"), "small.bvh");
  EXPECT_NE(wrong_line.error().message.find("small.bvh:20:"), std::string::npos) << wrong_line.error().message;
}

// found by a hostile-input sweep (2026-12-25): a file saved with a byte-order mark was refused at
// "HIERARCHY", and a skeleton whose every OFFSET is zero was read as a 0 m performer (its units
// guessed wrong, its body joints NaN downstream)
TEST(Bvh, ByteOrderMarkIsSkippedAndASkeletonOfNoSizeIsRefused) {
  auto bom = assets::bvh_parse(std::string("\xEF\xBB\xBF") + kSmall, "bom.bvh", {});
  ASSERT_TRUE(bom) << bom.error().message;
  EXPECT_EQ(bom->frames(), 2u);
  std::string flat = replace(replace(kSmall, "OFFSET 100 0 0", "OFFSET 0 0 0"), "OFFSET 0 50 0", "OFFSET 0 0 0");
  auto none = assets::bvh_parse(flat, "flat.bvh", {});
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("flat.bvh: every joint's OFFSET is zero"), std::string::npos) << none.error().message;
}

TEST(Bvh, SkippingEveryFrameIsAnError) {
  assets::BvhOptions o;
  o.skip_leading_frames = 2;  // kSmall has 2 frames: clamped, it gave a clip of 1
  auto r = assets::bvh_parse(kSmall, "small.bvh", o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("small.bvh: skipping 2 leading frames leaves none of its 2"), std::string::npos) << r.error().message;
  o.skip_leading_frames = 1;
  EXPECT_TRUE(assets::bvh_parse(kSmall, "small.bvh", o));
}

TEST(Bvh, MissingFileIsNotFound) {
  auto r = assets::bvh_load("/no/such/file.bvh");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, core::ErrorCode::not_found);
}

TEST(Bvh, WriteReadRoundTrip) {
  auto clip = assets::bvh_parse(kSmall, "small.bvh");
  ASSERT_TRUE(clip);
  // animate the child's translation too, so it needs 6 channels
  clip->local_positions(1, 1) += glm::vec3(0.1f, 0, 0);
  auto dir = test::temp_dir();
  ASSERT_TRUE(assets::bvh_save(dir / "rt.bvh", *clip));
  assets::BvhOptions o;
  o.skip_leading_frames = 0;
  auto back = assets::bvh_load(dir / "rt.bvh", o);
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->frames(), clip->frames());
  EXPECT_NEAR(back->fps, clip->fps, 1e-6);
  for (std::size_t f = 0; f < clip->frames(); ++f) {
    auto a = anim::global_positions(clip->skeleton, clip->pose(f));
    auto b = anim::global_positions(back->skeleton, back->pose(f));
    for (std::size_t j = 0; j < a.size(); ++j) EXPECT_LT(glm::length(a[j] - b[j]), 1e-5f) << f << " " << j;
  }
  EXPECT_TRUE(back->skeleton.end_site(1).has_value());
}

TEST(Bvh, SkipsSyntheticTposeFrame) {
  // 20 frames of slow motion preceded by a frame 60 degrees away: the first is not motion.
  std::string text =
      "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      "JOINT Arm\n{\nOFFSET 0 90 0\nCHANNELS 3 Zrotation Yrotation Xrotation\nEnd Site\n{\nOFFSET 0 80 0\n}\n}\n}\n"
      "MOTION\nFrames: 21\nFrame Time: 0.0333333\n0 90 0 0 0 0 0 0 0\n";
  for (int f = 0; f < 20; ++f) text += "0 90 0 0 0 0 " + std::to_string(60 + f) + " 0 0\n";
  assets::BvhInfo info;
  auto clip = assets::bvh_parse(text, "tpose.bvh", {}, &info);
  ASSERT_TRUE(clip);
  EXPECT_EQ(info.skipped_frames, 1u);
  EXPECT_EQ(clip->frames(), 20u);
  assets::BvhOptions keep;
  keep.skip_leading_frames = 0;
  EXPECT_EQ(assets::bvh_parse(text, "tpose.bvh", keep)->frames(), 21u);
}

// ---- found while fuzzing the importer (docs/RELIABILITY.md, "Fuzzing") ----------------------------

namespace {
// Every importer error is one short printable line that names the file.
void expect_clear_error(const core::Error& e, const std::string& file) {
  EXPECT_EQ(e.message.rfind(file + ":", 0), 0u) << e.message;
  EXPECT_LE(e.message.size(), 400u) << e.message;
  for (char c : e.message) EXPECT_GE(static_cast<unsigned char>(c), 0x20) << e.message;
}
}  // namespace

TEST(BvhFuzz, HierarchyDeeperThanTheLimitIsAnErrorNotAStackOverflow) {
  // 100,000 nested joints: the recursive reader this replaced overflowed the stack
  std::string text = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n";
  for (int i = 0; i < 100000; ++i) text += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\n";
  auto r = assets::bvh_parse(text, "deep.bvh");
  ASSERT_FALSE(r);
  expect_clear_error(r.error(), "deep.bvh");
  // with the root and 255 joints open, the next JOINT (line 6 + 3 * 255) is where it stops
  EXPECT_NE(r.error().message.find("deep.bvh:771: joints nested more than 256 deep (in joint 'j254')"), std::string::npos)
      << r.error().message;
}

TEST(BvhFuzz, FrameCountTheFileCannotHoldIsRefusedBeforeAllocating) {
  std::string s = replace(kSmall, "Frames:\t2", "Frames: 900000000000");
  auto r = assets::bvh_parse(s, "huge.bvh");
  ASSERT_FALSE(r);
  expect_clear_error(r.error(), "huge.bvh");
  EXPECT_NE(r.error().message.find("huge.bvh:17: truncated: Frames says 900000000000 but the rest of the file can hold at most 2 frames"),
            std::string::npos)
      << r.error().message;
}

TEST(BvhFuzz, JointFramesOverTheLimitAreRefused) {
  // 4,000 joints without channels under a root with one: each frame line is one number, so the file
  // holds its frames, but 10,000 frames x 4,001 joints is over kMaxClipJointFrames (2^25)
  std::string text = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n";
  for (int i = 0; i < 4000; ++i) text += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\n}\n";
  text += "}\nMOTION\nFrames: 10000\nFrame Time: 0.01\n";
  for (int i = 0; i < 10000; ++i) text += "0\n";
  auto r = assets::bvh_parse(text, "wide.bvh");
  ASSERT_FALSE(r);
  expect_clear_error(r.error(), "wide.bvh");
  EXPECT_NE(r.error().message.find("10000 frames of 4001 joints is more than the 33554432 joint-frames"), std::string::npos)
      << r.error().message;
}

TEST(BvhFuzz, FrameTimeFarOutOfRangeIsRefused) {
  for (const char* ft : {"1e-300", "1e-9", "3600"}) {
    auto r = assets::bvh_parse(replace(kSmall, "Frame Time: .5", std::string("Frame Time: ") + ft), "ft.bvh");
    ASSERT_FALSE(r) << ft;
    EXPECT_NE(r.error().message.find("ft.bvh:18: Frame Time"), std::string::npos) << r.error().message;
  }
  assets::BvhOptions o;
  o.fps = 1e300;
  EXPECT_FALSE(assets::bvh_parse(kSmall, "small.bvh", o));
}

TEST(BvhFuzz, BinaryTextIsQuotedShortAndPrintableAndNamesAreSanitized) {
  // a token of 5,000 binary bytes where OFFSET belongs
  std::string junk(5000, '\x01');
  junk[0] = '\xff';
  auto r = assets::bvh_parse(replace(kSmall, "OFFSET 100 0 0", junk), "bin.bvh");
  ASSERT_FALSE(r);
  expect_clear_error(r.error(), "bin.bvh");
  EXPECT_NE(r.error().message.find("bin.bvh:8: expected OFFSET, found '\\xff\\x01\\x01"), std::string::npos) << r.error().message;
  // a Latin-1 joint name (0xE9, e acute) is kept as printable UTF-8 text
  auto clip = assets::bvh_parse(replace(kSmall, "JOINT Arm", "JOINT Bras_\xe9"), "latin1.bvh");
  ASSERT_TRUE(clip) << clip.error().message;
  EXPECT_EQ(clip->skeleton.name(1), "Bras_\\xe9");
}

TEST(BvhFuzz, TooManyJointsIsAnError) {
  std::string text = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n";
  for (int i = 0; i < 10000; ++i) text += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\n}\n";
  text += "}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0\n";
  auto r = assets::bvh_parse(text, "many.bvh");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("many.bvh:40002: more than 10000 joints"), std::string::npos) << r.error().message;
}
