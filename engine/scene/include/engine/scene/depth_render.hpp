#pragma once
// Depth training and test images of a character, drawn by the Vulkan renderer (headless): the
// depth a sensor at a given place would see of the posed character, the body part of every
// pixel, and the character's 15 body joints in the sensor's camera space. The body tracker's
// forest learns from these (tools/bodytrack), and tests and benchmarks measure it on them.
//
// Parts: each triangle belongs to the body joint whose region it lies in. A vertex's segment
// comes from the bone that skins it most (its nearest mapped body joint up the hierarchy); among
// that joint, its parent and its children in the 15-joint body, the nearest in the rest pose
// names the part. So an arm hanging beside the torso in the rest pose stays an arm.

#include <engine/bodytrack/depth.hpp>
#include <engine/bodytrack/tracker.hpp>
#include <engine/render/renderer.hpp>
#include <engine/scene/drawable.hpp>
#include <engine/scene/rig.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <vector>

namespace engine::scene {

/// Per primitive of each mesh (render::depth_parts_model's order), the part of each triangle.
std::vector<std::vector<std::uint8_t>> rig_triangle_parts(const CharacterRig& rig);

struct SensorPlacement {
  glm::vec3 eye{0.0f, 1.0f, 3.0f};   ///< the sensor (world, metres)
  glm::vec3 target{0.0f, 1.0f, 0.0f};  ///< the point it looks at (its optical axis)
};

struct DepthShot {
  bodytrack::DepthFrame depth;                     ///< the character alone, 0 elsewhere
  std::vector<std::uint8_t> parts;                 ///< per pixel, 0..14 or 255 (not the character)
  std::array<glm::vec3, anim::kBodyJoints> joints;  ///< body space (depth.hpp), as the tracker reports them
};

/// A picture of what a depth tracker saw: depth in grey (near bright, no reading black), the
/// person's pixels tinted by their most likely part (`view`, when given and of the frame's size),
/// and the tracked skeleton over it (bones between joints with confidence above 0; green where
/// both ends are trusted at 0.5 or more, amber below).
render::RgbaImage depth_overlay_image(const bodytrack::DepthFrame& depth, const bodytrack::TrackerView* view,
                                      const anim::BodyFrame* body);

class DepthRenderer {
 public:
  /// A headless renderer (lavapipe or any Vulkan device) drawing at the intrinsics' size; the
  /// projection is the intrinsics' (centred principal point, fx = fy).
  static core::Result<std::unique_ptr<DepthRenderer>> create(const bodytrack::DepthIntrinsics& intrinsics,
                                                             const render::RendererDesc& desc = {});
  ~DepthRenderer();

  /// Uploads the rig's depth model (once per rig); the handle to render it with.
  core::Result<render::ModelHandle> add_rig(const CharacterRig& rig);
  /// The drawable (its pose and transform) seen from `placement`.
  core::Result<DepthShot> render(render::ModelHandle model, const CharacterRig& rig, const Drawable& drawable,
                                 const SensorPlacement& placement);

  const bodytrack::DepthIntrinsics& intrinsics() const { return intrinsics_; }

 private:
  DepthRenderer() = default;
  bodytrack::DepthIntrinsics intrinsics_;
  std::unique_ptr<platform::HeadlessSurface> surface_;
  std::unique_ptr<render::Renderer> renderer_;
};

/// How a performance is filmed for track_rendered_clip: a sensor `distance_m` in front of where
/// the performer starts, `height_m` up, aimed at their torso, turned off their facing by a random
/// angle within +-yaw_range_deg; with `follow`, the sensor keeps its place relative to the
/// performer across the floor, as if the clip were performed on the spot (as every Kinect user
/// does: a run would leave the view in a second).
struct FilmedPerformance {
  float scale = 1.0f;  ///< the character's size
  std::vector<float> joint_scale;  ///< per skeleton joint, its bones' lengths (Drawable::joint_scale); empty: as built
  float girth = 1.0f;              ///< the body's width and depth against its height
  float distance_m = 3.0f;
  float height_m = 0.9f;
  float yaw_range_deg = 25.0f;
  bool follow = true;
};

/// A clip as the depth tracker follows it: each frame drawn as depth, given the Kinect v1
/// artefacts (bodytrack::depth_sensor_artifacts) and tracked, in order (the tracker is reset
/// first). `tracked` holds the tracker's bodies (frames where it found nobody are absent; times
/// from the clip, first frame at 0), `truth` the drawn body of every frame at confidence 1, both in
/// the tracker's body space. The angle and every frame's noise come from `rng`.
struct TrackedPerformance {
  anim::BodyStream tracked, truth;
};
core::Result<TrackedPerformance> track_rendered_clip(DepthRenderer& renderer, render::ModelHandle model, const CharacterRig& rig,
                                                     const anim::Clip& clip, bodytrack::BodyTracker& tracker,
                                                     const FilmedPerformance& filmed, std::mt19937_64& rng);

/// The sizes of a character that tracked copies are performed at (`bodytrack copies`, the demo's
/// index for the depth tracker's bodies): a child's, a small adult's and the character's own.
inline constexpr std::array<float, 3> kTrackedCopyScales{0.65f, 0.85f, 1.0f};

/// A clip's tracked copies: the clip (any rate; resampled to 30 Hz) retargeted to `rig` (cached in
/// the rig under `key`), performed at each of `scales`, filmed as FilmedPerformance's defaults
/// say and tracked (track_rendered_clip). One stream per scale, in order, its scale in its meta
/// (`scale`); a copy in which the tracker found nobody is left out (`lost` counts them).
core::Result<std::vector<anim::BodyStream>> tracked_copies(DepthRenderer& renderer, render::ModelHandle model, CharacterRig& rig,
                                                           const std::string& key, const anim::Clip& clip, bodytrack::BodyTracker& tracker,
                                                           std::span<const float> scales, std::mt19937_64& rng, std::size_t* lost = nullptr);

}  // namespace engine::scene
