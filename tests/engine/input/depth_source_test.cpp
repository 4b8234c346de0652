// TrackedBodySource: a depth source plus a tracking function is a body source (no sensor needed:
// a scripted depth source stands in).

#include <engine/input/depth_source.hpp>

#include <gtest/gtest.h>

#include <deque>

using namespace engine;

namespace {

// Frames k = 0, 1, ... due at k / 30 s; the nearest pixel's depth encodes k (1000 + 10 k mm), and
// every third frame is empty (nobody in front). Fails after `fail_after` frames if set.
class ScriptedDepth final : public input::DepthSource {
 public:
  ScriptedDepth(int frames, int fail_after = -1) : frames_(frames), fail_after_(fail_after) {}
  core::Result<std::size_t> poll(double now_s, std::vector<bodytrack::DepthFrame>& out) override {
    std::size_t n = 0;
    while (next_ < frames_ && double(next_) / 30.0 <= now_s + 1e-9) {
      if (next_ == fail_after_) {
        lost_ = true;
        return core::fail(core::ErrorCode::device_error, "scripted sensor unplugged");
      }
      bodytrack::DepthFrame f;
      f.time_s = double(next_) / 30.0;
      f.intrinsics = bodytrack::DepthIntrinsics::kinect_v1(32, 24);
      f.mm.assign(32 * 24, 0);
      if (next_ % 3 != 2) f.mm[5 * 32 + 7] = std::uint16_t(1000 + 10 * next_);
      out.push_back(std::move(f));
      ++next_;
      ++n;
    }
    return n;
  }
  bool connected() const override { return !lost_; }
  bool finished() const override { return next_ >= frames_; }
  std::string describe() const override { return "scripted depth"; }

 private:
  int frames_, fail_after_, next_ = 0;
  bool lost_ = false;
};

// A stand-in tracker: the head at the nearest pixel, unprojected; nobody when the frame is empty.
core::Result<std::optional<anim::BodyFrame>> nearest_pixel(const bodytrack::DepthFrame& f) {
  int best = -1;
  for (int i = 0; i < int(f.mm.size()); ++i)
    if (f.mm[std::size_t(i)] && (best < 0 || f.mm[std::size_t(i)] < f.mm[std::size_t(best)])) best = i;
  if (best < 0) return std::optional<anim::BodyFrame>{};
  anim::BodyFrame b;
  b.time_s = -1.0;  // the source stamps the depth frame's time, whatever the tracker says
  b.positions[std::size_t(anim::BodyJoint::head)] =
      bodytrack::depth_to_camera(f.intrinsics, float(best % f.width()), float(best / f.width()), float(f.mm[std::size_t(best)]));
  return std::optional<anim::BodyFrame>(b);
}

}  // namespace

TEST(TrackedBodySource, EachDepthFrameGivesAtMostOneBody) {
  input::TrackedBodySource src(std::make_unique<ScriptedDepth>(9), nearest_pixel, "nearest pixel");
  EXPECT_EQ(src.describe(), "nearest pixel over scripted depth");
  EXPECT_EQ(src.last_depth(), nullptr);
  std::vector<anim::BodyFrame> out;
  auto r = src.poll(0.1, out);  // frames 0..3 are due
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(*r, 3u);  // frame 2 is empty
  EXPECT_EQ(src.depth_frames(), 4u);
  ASSERT_NE(src.last_depth(), nullptr);
  EXPECT_DOUBLE_EQ(src.last_depth()->time_s, 3.0 / 30.0);
  ASSERT_TRUE(src.last_body());
  r = src.poll(1.0, out);
  ASSERT_TRUE(r);
  EXPECT_EQ(out.size(), 6u);  // 9 frames, every third empty
  EXPECT_EQ(src.bodies(), 6u);
  EXPECT_TRUE(src.finished());
  EXPECT_FALSE(src.last_body());  // frame 8 was empty
  const int ks[] = {0, 1, 3, 4, 6, 7};
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_DOUBLE_EQ(out[i].time_s, ks[i] / 30.0) << i;
    EXPECT_NEAR(out[i][anim::BodyJoint::head].z, (1000 + 10 * ks[i]) * 0.001f, 1e-6f) << i;
  }
  const auto p = bodytrack::camera_to_depth(src.last_depth()->intrinsics, out.back()[anim::BodyJoint::head]);
  EXPECT_NEAR(p.x, 7.0f, 1e-3f);
  EXPECT_NEAR(p.y, 5.0f, 1e-3f);
}

TEST(TrackedBodySource, SensorLossAfterFramesGivesTheFramesThenTheError) {
  input::TrackedBodySource src(std::make_unique<ScriptedDepth>(9, 4), nearest_pixel);
  std::vector<anim::BodyFrame> out;
  auto r = src.poll(1.0, out);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("unplugged"), std::string::npos);
  EXPECT_EQ(out.size(), 3u);  // frames 0, 1, 3 tracked before the loss
  EXPECT_FALSE(src.connected());
}

TEST(TrackedBodySource, TrackingErrorNamesTheSource) {
  input::DepthTrackFn broken = [](const bodytrack::DepthFrame&) -> core::Result<std::optional<anim::BodyFrame>> {
    return core::fail(core::ErrorCode::invalid_argument, "depth frame size 32x24 is outside 16x12..4096x4096");
  };
  input::TrackedBodySource src(std::make_unique<ScriptedDepth>(3), broken);
  std::vector<anim::BodyFrame> out;
  auto r = src.poll(1.0, out);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("scripted depth"), std::string::npos) << r.error().message;
  EXPECT_TRUE(out.empty());
}

TEST(BodyTracking, ParsesTheCommandLineNames) {
  EXPECT_EQ(input::body_tracking_parse("nite"), input::BodyTracking::nite);
  EXPECT_EQ(input::body_tracking_parse("depth"), input::BodyTracking::depth);
  EXPECT_EQ(input::body_tracking_parse("auto"), input::BodyTracking::automatic);
  EXPECT_FALSE(input::body_tracking_parse("kinect"));
}

TEST(RecordedDepthSource, FramesComeDueOnTheCallersClock) {
  std::vector<bodytrack::DepthFrame> frames(3);
  for (int k = 0; k < 3; ++k) {
    frames[std::size_t(k)].time_s = 10.0 + 0.5 * k;  // the recording's own clock
    frames[std::size_t(k)].intrinsics = bodytrack::DepthIntrinsics::kinect_v1(32, 24);
    frames[std::size_t(k)].mm.assign(32 * 24, std::uint16_t(1000 + k));
  }
  input::RecordedDepthSource src(frames, "rendered", 2.0);
  std::vector<bodytrack::DepthFrame> out;
  EXPECT_EQ(*src.poll(1.9, out), 0u);  // before its start
  EXPECT_EQ(*src.poll(2.6, out), 2u);  // due at 2.0 and 2.5
  EXPECT_FALSE(src.finished());
  EXPECT_EQ(*src.poll(3.0, out), 1u);
  EXPECT_TRUE(src.finished());
  ASSERT_EQ(out.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(out[std::size_t(k)].time_s, 2.0 + 0.5 * k);
    EXPECT_EQ(out[std::size_t(k)].mm[0], 1000 + k);
  }
  EXPECT_EQ(src.describe(), "rendered");
}
