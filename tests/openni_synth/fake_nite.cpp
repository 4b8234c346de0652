// A stand-in libNiTE2.so for tests: the NiTE 2.2 user-tracker C functions the engine loads at run
// time, reporting one user who appears (state "new"), becomes skeleton-tracked once the engine
// asks for tracking, and waves the right hand. Lets CI exercise the engine's NiTE path without
// the proprietary library.

#include "../../engine/input/src/nite_abi.hpp"

#include <cmath>
#include <cstring>

using namespace engine::input::nite_abi;

struct engine::input::nite_abi::Tracker {
  int frame = 0;
  bool tracking = false;
  UserData user{};
  UserTrackerFrame out{};
};

namespace {
void pose(Tracker& t) {
  // sensor space, millimetres: a 1.7 m person 2.5 m away, facing the sensor (their left at -x)
  const float z = 2500.0f;
  const float wave = 300.0f * std::sin(float(t.frame) * 0.2f);
  const Point3f p[kJointCount] = {
      {0, 700, z},      {0, 500, z},        {-200, 480, z},     {200, 480, z},    {-230, 200, z},
      {500 + 0.2f * wave, 600, z}, {-240, -50, z}, {600 + wave, 850, z}, {0, 250, z}, {-110, 0, z},
      {110, 0, z},      {-120, -420, z},    {120, -420, z},     {-120, -800, z},  {120, -800, z}};
  for (int j = 0; j < kJointCount; ++j) {
    auto& sj = t.user.skeleton.joints[j];
    sj.joint_type = j;
    sj.position = p[j];
    sj.position_confidence = j == 6 ? 0.5f : 1.0f;  // the left hand inferred
    sj.orientation = {0, 0, 0, 1};
    sj.orientation_confidence = 0;
  }
}
}  // namespace

extern "C" {
__attribute__((visibility("default"))) Status niteInitialize() { return 0; }
__attribute__((visibility("default"))) void niteShutdown() {}
__attribute__((visibility("default"))) Status niteInitializeUserTrackerByDevice(void* device, TrackerHandle* out) {
  if (!device || !out) return 1;
  *out = new Tracker();
  return 0;
}
__attribute__((visibility("default"))) Status niteShutdownUserTracker(TrackerHandle t) {
  delete t;
  return 0;
}
__attribute__((visibility("default"))) Status niteStartSkeletonTracking(TrackerHandle t, UserId id) {
  if (!t || id != 1) return 1;
  t->tracking = true;
  return 0;
}
__attribute__((visibility("default"))) Status niteReadUserTrackerFrame(TrackerHandle t, UserTrackerFrame** frame) {
  if (!t || !frame) return 1;
  ++t->frame;
  t->user.id = 1;
  t->user.state = t->frame == 1 ? (1 | 2) : 1;
  t->user.skeleton.state = t->tracking ? 2 : 1;
  pose(*t);
  t->out = UserTrackerFrame{};
  t->out.user_count = 1;
  t->out.users = &t->user;
  t->out.frame_index = t->frame;
  *frame = &t->out;
  return 0;
}
__attribute__((visibility("default"))) Status niteUserTrackerFrameRelease(TrackerHandle, UserTrackerFrame*) { return 0; }
}
