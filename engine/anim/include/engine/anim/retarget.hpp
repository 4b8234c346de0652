#pragma once
// Retargeting a database clip (CMU, Bandai, DeepMimic, glTF: any rig the humanoid mapping knows)
// onto a character's skeleton. Both rigs are reduced to the 15-joint body; the character's
// pelvis takes the source pelvis's orientation (a frame from the hips and the spine), and each
// limb and spine bone of the character is swung, parent first, so it points where the source's
// bone points. Matching directions rather than rotations makes rest-pose differences (T-pose vs
// A-pose, Bandai's bones along local X) irrelevant. An upper arm or thigh is also turned about
// its own axis so the elbow or knee below bends in the source's plane (the upper limb's twist),
// and feet the source plants stay planted (RetargetOptions::pin_feet). Root motion is scaled by the ratio of leg
// lengths and re-based so the clip starts at the character's position and heading: it neither
// teleports nor spins at the transition.
//
// A live body (a tracked 15-joint frame) goes through the same per-frame code: retarget_body
// turns one BodyFrame into a pose of the character, placed by a BodyPlacement measured once from
// the performance's first full body (leg ratio, heading, start position, floor). Bones whose
// ends the sensor lost keep the previous pose's rotation.

#include <engine/anim/body.hpp>
#include <engine/anim/body_map.hpp>
#include <engine/anim/clip.hpp>
#include <engine/core/result.hpp>

#include <span>
#include <vector>

namespace engine::anim {

struct RetargetOptions {
  glm::vec3 origin{0.0f};   ///< where the character stands (floor position of its pelvis) at the start
  float heading_rad = 0.0f; ///< the character's facing at the start, about +y (0 = facing +z)
  double fps = 0.0;         ///< output rate (0: the source's)
  /// Keep planted feet planted: where the source's foot is in contact (foot_contacts), the
  /// character's foot is held where the contact began (floor position; its height follows the
  /// clip) by a two-bone IK of hip and knee, and released over a few frames after it lifts.
  bool pin_feet = true;
  /// Twist the upper arms and thighs about themselves so the elbow and knee below bend in the
  /// source's plane (about their own hinge), instead of swinging each bone alone.
  bool hinge_twist = true;
  /// Roll each hand about its forearm as the source's hand rolls beyond its forearm (pronation
  /// carried by the wrist joint), measured from each rig's rest pose.
  bool hand_roll = true;
};

/// The hand's roll about its forearm beyond the forearm's own turn since the rest pose, radians
/// (right-handed about elbow -> hand), of skeleton `s` in `pose` mapped by `m`: what
/// RetargetOptions::hand_roll carries over. 0 when the hand is not a joint of its own.
float body_hand_roll(const Skeleton& s, const BodyMapping& m, const Pose& pose, bool left);

/// A stretch of frames [begin, end) in which a foot is planted.
struct ContactPhase {
  std::size_t begin = 0, end = 0;
};
/// Contact phases of one foot's trajectory (metres, y up, sampled at fps): the foot is within
/// 6 cm of the clip's floor (the 5th percentile of its height) and moves horizontally slower than
/// 0.35 m/s; one-frame gaps are bridged and phases shorter than 3 frames dropped.
std::vector<ContactPhase> foot_contacts(std::span<const glm::vec3> foot, double fps);
/// Horizontal distance the foot travels during each phase (cm), averaged over the phases (0 with
/// none): how far a planted foot slides.
double foot_slide_cm(std::span<const glm::vec3> foot, std::span<const ContactPhase> phases);

struct Retargeter {
  Skeleton target;
  BodyMapping target_map;
  int target_pelvis = -1;
};

core::Result<Retargeter> retarget_prepare(const Skeleton& target);

/// The source clip as a clip on the target skeleton.
core::Result<Clip> retarget_clip(const Retargeter& rt, const Clip& source, const RetargetOptions& options = {});

/// Where a live body stands on the character, fixed for a performance: the body's heading is
/// turned into `heading_rad`, its start hip centre moved to `origin`, its lengths scaled by the
/// ratio of leg lengths, and its floor (the lower foot at the start) put on the character's.
struct BodyPlacement {
  glm::quat align{1, 0, 0, 0};  ///< yaw from the body's heading to the character's
  glm::vec3 hip_start{0.0f};    ///< the body's hip centre at the start (its own space)
  float floor_y = 0.0f;         ///< the body's foot height at the start (its own space)
  float scale = 1.0f;           ///< character leg length over the body's
  glm::vec3 origin{0.0f};       ///< the character's pelvis floor point at the start
};

/// The placement of a performance from one of its bodies (usually the first): needs the hips,
/// knees, feet and neck tracked (confidence above 0, finite), else an error saying which is not.
core::Result<BodyPlacement> body_placement(const Retargeter& rt, const BodyFrame& body, glm::vec3 origin = glm::vec3(0.0f),
                                           float heading_rad = 0.0f);

/// One tracked body as a pose of the target skeleton, by the same direction matching as
/// retarget_clip. A bone with an untracked end keeps `hold`'s local rotation (the rest pose's
/// when hold is null); an error when the hips or the neck are untracked (no pelvis frame).
/// `hold`, when given, must be a pose of rt.target.
core::Result<Pose> retarget_body(const Retargeter& rt, const BodyFrame& body, const BodyPlacement& placement,
                                 const Pose* hold = nullptr);

/// How far a retargeted clip's bent elbows and knees (20+ degrees from rest) turn off their hinge:
/// the angle between each joint's turn axis (in its rest frame) and the axis across the bone
/// above it and the body's forward in the rest pose (arms out: up; arms or legs down: left-right),
/// degrees, mean over bent frames. An upper arm or thigh that did not twist makes the joint
/// below it bend sideways. `clip` must be on rt.target.
double hinge_off_axis_deg(const Retargeter& rt, const Clip& clip);

/// Facing of a body (about +y; 0 = facing +z) from its hips and shoulders.
float body_heading(const std::array<glm::vec3, kBodyJoints>& body);

}  // namespace engine::anim
