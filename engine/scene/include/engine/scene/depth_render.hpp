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
#include <memory>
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

}  // namespace engine::scene
