#pragma once
// Our declarations of the NiTE 2.2 C ABI (the user tracker part), so the engine can load
// libNiTE2.so at run time without NiTE's headers at build time. Layouts follow NiTE 2.2's
// NiteCTypes.h (joint = type, position in mm, position confidence, orientation, orientation
// confidence; user = id, bounding box, centre of mass, state bits, skeleton, two pose slots).

#include <OniCTypes.h>

#include <cstdint>

namespace engine::input::nite_abi {

constexpr int kJointCount = 15;  // NiTE joint order is the body-stream order
constexpr int kPoseCount = 2;

using UserId = short;
using Status = int;  // 0 = OK
struct Tracker;
using TrackerHandle = Tracker*;

struct Point3f {
  float x, y, z;
};
struct Quaternion {
  float x, y, z, w;
};
struct SkeletonJoint {
  int joint_type;
  Point3f position;  ///< millimetres, sensor space
  float position_confidence;
  Quaternion orientation;
  float orientation_confidence;
};
struct BoundingBox {
  Point3f min, max;
};
struct PoseData {
  int type, state;
};
struct Skeleton {
  SkeletonJoint joints[kJointCount];
  int state;  ///< 2 = tracked
};
struct UserData {
  UserId id;
  BoundingBox bounding_box;
  Point3f centre_of_mass;
  int state;  ///< bits: 1 visible, 2 new, 4 lost
  Skeleton skeleton;
  PoseData poses[kPoseCount];
};
struct UserMap {
  UserId* pixels;
  int width, height, stride;
};
struct Plane {
  Point3f point, normal;
};
struct UserTrackerFrame {
  int user_count;
  UserData* users;
  UserMap user_map;
  OniFrame* depth_frame;
  unsigned long long timestamp;
  int frame_index;
  float floor_confidence;
  Plane floor;
};

constexpr int kSkeletonTracked = 2;
constexpr int kUserNew = 2;

using FnInitialize = Status (*)();
using FnShutdown = void (*)();
using FnInitTrackerByDevice = Status (*)(void* device, TrackerHandle* out);
using FnShutdownTracker = Status (*)(TrackerHandle);
using FnStartSkeleton = Status (*)(TrackerHandle, UserId);
using FnReadFrame = Status (*)(TrackerHandle, UserTrackerFrame**);
using FnReleaseFrame = Status (*)(TrackerHandle, UserTrackerFrame*);

}  // namespace engine::input::nite_abi
