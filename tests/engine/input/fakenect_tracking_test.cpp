// The libfreenect path end to end, without a Kinect (label gpu): depth the renderer draws of a
// held-out performer's clip (lavapipe), written as a fakenect recording, replayed through
// FreenectSource under Debian's fakenect library (ctest sets LD_LIBRARY_PATH) and tracked by the
// shipped depth tracker in a TrackedBodySource; the recovered skeletons are checked against the
// clip's own joints, and against the same tracker on the depth before the recording's 11-bit
// quantisation.

#include <engine/assets/motion_import.hpp>
#include <engine/bodytrack/tracker.hpp>
#include <engine/input/freenect_source.hpp>
#include <engine/scene/depth_render.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

using namespace engine;

#ifdef ENGINE_SANITIZER_BUILD
// lavapipe's unloaded driver module reads as a leak (as in render_test.cpp); other errors still fail
extern "C" const char* __asan_default_options() { return "detect_leaks=0"; }
#endif

namespace {

struct Errors {
  std::size_t joints = 0, within_10cm = 0;
  double sum_m = 0.0;
  void add(const anim::BodyFrame& b, const std::array<glm::vec3, anim::kBodyJoints>& truth) {
    for (std::size_t j = 0; j < anim::kBodyJoints; ++j) {
      const double e = glm::length(b.positions[j] - truth[j]);
      sum_m += e;
      within_10cm += e < 0.10 ? 1 : 0;
      ++joints;
    }
  }
  double share() const { return joints ? double(within_10cm) / double(joints) : 0.0; }
  double mean_cm() const { return joints ? 100.0 * sum_m / double(joints) : 0.0; }
};

}  // namespace

TEST(FakenectTracking, RenderedClipReplayedThroughLibfreenectAndTheTracker) {
  if (input::fakenect_library_dir().empty())
    GTEST_SKIP() << "fakenect's replay library (Debian libfreenect0.5, /usr/lib/x86_64-linux-gnu/fakenect) is not installed";
  const auto model_path = test::source_dir() / "assets/bodytrack/body_parts.forest";
  if (!std::filesystem::exists(model_path)) GTEST_SKIP() << "no shipped tracker model at " << model_path;
  auto direct = bodytrack::BodyTracker::load(model_path);
  ASSERT_TRUE(direct) << direct.error().to_string();
  auto replayed = bodytrack::BodyTracker::load(model_path);
  ASSERT_TRUE(replayed) << replayed.error().to_string();

  // the Kinect's own frame: 640x480 with its intrinsics
  const auto k = bodytrack::DepthIntrinsics::kinect_v1(640, 480);
  render::RendererDesc desc;
  desc.validation = true;
  auto dr = scene::DepthRenderer::create(k, desc);
  ASSERT_TRUE(dr) << dr.error().to_string();
  auto rig = scene::rig_load(test::source_dir() / "assets/characters/humanoid.glb");
  ASSERT_TRUE(rig) << rig.error().to_string();
  auto model = (*dr)->add_rig(*rig);
  ASSERT_TRUE(model) << model.error().to_string();
  // performer 4 never trains the tracker
  auto clips = assets::motion_load(test::source_dir() / "assets/motion/clips/p4_wave.bvh");
  ASSERT_TRUE(clips) << clips.error().to_string();
  auto clip = scene::rig_clip(*rig, "p4_wave", [&]() -> core::Result<anim::Clip> { return clips->front(); });
  ASSERT_TRUE(clip) << clip.error().to_string();

  std::vector<bodytrack::DepthFrame> depth;
  std::vector<std::array<glm::vec3, anim::kBodyJoints>> truth;
  Errors before;
  for (std::size_t f = 0; f < (*clip)->frames(); f += 2) {
    scene::Drawable d;
    d.posed = true;
    d.pose = (*clip)->pose(f);
    const auto world = scene::drawable_body(*rig, d);
    const glm::vec3 torso = world[std::size_t(anim::BodyJoint::torso)];
    // a Kinect 2.4 m in front of the player at 0.9 m, aimed at the torso
    scene::SensorPlacement p{glm::vec3(torso.x, 0.9f, torso.z + 2.4f), torso};
    auto shot = (*dr)->render(*model, *rig, d, p);
    ASSERT_TRUE(shot) << shot.error().to_string();
    shot->depth.time_s = double(f) / (*clip)->fps;
    auto body = direct->track(shot->depth);
    ASSERT_TRUE(body) << body.error().to_string();
    if (body->has_value()) before.add(**body, shot->joints);
    depth.push_back(std::move(shot->depth));
    truth.push_back(shot->joints);
  }
  ASSERT_GE(depth.size(), 20u);

  const auto dir = test::temp_dir() / "rec";
  ASSERT_TRUE(input::fakenect_write(dir, depth));
  ::setenv("FAKENECT_PATH", dir.c_str(), 1);
  input::FreenectOptions options;
  options.max_queued = depth.size() + 1;  // every frame checked, even on a loaded machine
  auto kinect = input::FreenectSource::open(options);
  ASSERT_TRUE(kinect) << kinect.error().message;
  ASSERT_TRUE((*kinect)->replay()) << "LD_LIBRARY_PATH must start with fakenect's folder";
  // which recorded frame each body came from: the tracking function counts the frames it is given
  std::vector<std::size_t> frame_of;
  std::size_t seen = 0;
  input::DepthTrackFn track = [&](const bodytrack::DepthFrame& frame) {
    auto body = replayed->track(frame);
    if (body && body->has_value()) frame_of.push_back(seen);
    ++seen;
    return body;
  };
  input::TrackedBodySource source(std::move(*kinect), track, "depth body tracker");
  std::vector<anim::BodyFrame> bodies;
  const auto start = std::chrono::steady_clock::now();
  while (!source.finished() && std::chrono::steady_clock::now() < start + std::chrono::seconds(120)) {  // a hang guard
    auto r = source.poll(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), bodies);
    ASSERT_TRUE(r) << r.error().message;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(source.finished());
  EXPECT_EQ(source.depth_frames(), depth.size());
  ASSERT_EQ(bodies.size(), frame_of.size());
  EXPECT_GE(bodies.size(), depth.size() * 9 / 10) << "the performer is found in nearly every replayed frame";
  Errors after;
  std::size_t left_at_minus_x = 0;  // the engine's body convention: a performer facing the sensor has their left at -x
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    after.add(bodies[i], truth[frame_of[i]]);
    left_at_minus_x += bodies[i][anim::BodyJoint::left_shoulder].x < bodies[i][anim::BodyJoint::right_shoulder].x ? 1 : 0;
  }
  std::printf("fakenect replay: %zu of %zu frames tracked, %.2f of joints within 10 cm, mean %.1f cm (before the recording: %.2f, %.1f cm)\n",
              bodies.size(), depth.size(), after.share(), after.mean_cm(), before.share(), before.mean_cm());
  // the path itself (units, axes, frame order, timing) is what is checked here: skeletons where
  // the clip's joints are, and the 11-bit recording costing little (a Kinect's depth step at 2.4 m
  // is about 1.7 cm). The tracker's own accuracy is docs/BODYTRACK.md's business; the model of
  // this writing gave 0.80 of joints within 10 cm and 7.9 cm on this clip, before and after alike.
  EXPECT_GT(after.share(), 0.6);
  EXPECT_LT(after.mean_cm(), 12.0);
  EXPECT_LT(after.mean_cm(), before.mean_cm() + 2.0);
  EXPECT_GT(after.share(), before.share() - 0.05);
  EXPECT_GT(double(left_at_minus_x) / double(bodies.size()), 0.9);  // the subject's left at -x, as NiTE and the simulator
}
