#pragma once
// The Vulkan renderer: skinned glTF models with GPU skinning, a lit material, a ground grid and
// debug lines (body-stream skeletons), drawn into a render target: a headless offscreen image
// (read back to memory) or a GLFW window's swapchain, the same renderer either way, and either
// follows its surface's size between frames. Vulkan types stay in src/. The Dear ImGui overlay is
// an optional part (ui_layer.hpp, target engine::render_ui), so this core needs neither ImGui nor GLFW.
//
// Device choice: RendererDesc::device_name picks a device whose name contains the text; otherwise
// a discrete or integrated GPU, else lavapipe. Validation: the Khronos layer is enabled when
// RendererDesc::validation, and every warning or error it reports is counted (tests require zero).
// The renderer reads no environment variables: a program that honours ENGINE_VK_DEVICE and
// ENGINE_VK_VALIDATION=1 fills its desc with renderer_desc_from_environment at the top of main.

#include <engine/anim/body.hpp>
#include <engine/assets/gltf_model.hpp>
#include <engine/core/result.hpp>
#include <engine/platform/surface.hpp>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace engine::render {

struct RendererDesc {
#ifdef NDEBUG
  bool validation = false;
#else
  bool validation = true;   ///< on by default in debug builds
#endif
  std::string device_name;                 ///< substring of the device to use (empty: auto)
  glm::vec3 clear_color{0.11f, 0.12f, 0.16f};
  std::uint32_t frames_in_flight = 2;
};

/// `desc` with ENGINE_VK_VALIDATION=1 (validation on) and ENGINE_VK_DEVICE (device_name) applied
/// when they are set; for a program's main, never called inside the engine.
RendererDesc renderer_desc_from_environment(RendererDesc desc = {});
/// The same over a default desc with `validation` (a program's --validation flag).
RendererDesc renderer_desc_from_environment(bool validation);

struct Camera {
  glm::mat4 view{1.0f};
  glm::mat4 proj{1.0f};  ///< Vulkan clip space (y down, depth 0..1)
  /// Looks at the box [lo, hi] from `yaw_deg` around +y and a little above, filling the view.
  static Camera frame_box(glm::vec3 lo, glm::vec3 hi, float aspect, float yaw_deg = 20.0f, float pitch_deg = 12.0f);
  glm::mat4 view_proj() const { return proj * view; }
};

struct Light {
  glm::vec3 direction{-0.35f, -1.0f, -0.45f};
  glm::vec3 color{0.85f, 0.82f, 0.78f};
  glm::vec3 ambient{0.28f, 0.29f, 0.33f};
};

struct LineVertex {
  glm::vec3 position;
  glm::vec3 color;
};

struct ModelHandle {
  std::uint32_t id = ~0u;
};

/// Node globals and the concatenated joint palettes of a model in one pose (CPU animation work).
struct ModelPose {
  std::vector<glm::mat4> node_globals;
  std::vector<glm::mat4> palette;
  std::vector<std::uint32_t> skin_offsets;  ///< first palette entry of each skin
};
ModelPose model_pose_matrices(const assets::ModelData& model, std::span<const assets::ModelNode> nodes);

struct DrawOptions {
  bool unlit = false;             ///< flat base colour (silhouette tests)
  glm::vec4 tint{1.0f};           ///< multiplies the material colour
  bool override_color = false;    ///< use tint instead of the material
  /// Writes depth and a body part per pixel instead of colour, for depth training images: the
  /// model's u coordinate carries the part (depth_parts_model); decode with decode_depth_parts.
  /// The renderer's clear colour must be white (no hit).
  bool depth_parts = false;
};

struct RgbaImage {
  std::uint32_t width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  ///< row-major, 4 bytes a pixel, top row first
};

struct FrameStats {
  double record_ms = 0;   ///< CPU time recording the last frame's commands
  double wait_ms = 0;     ///< CPU time waiting for a frame slot (GPU still busy)
  std::uint64_t frames = 0;
};

class Renderer {
 public:
  static core::Result<std::unique_ptr<Renderer>> create(platform::Surface& surface, const RendererDesc& desc = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  core::Result<ModelHandle> upload_model(const assets::ModelData& model);

  /// Starts a frame; false when there is nothing to draw into (minimised window). The target
  /// follows the surface's current size here (a resized window or HeadlessSurface::resize).
  core::Result<bool> begin_frame(const Camera& camera, const Light& light = {});
  void draw_model(ModelHandle model, const ModelPose& pose, const DrawOptions& options = {});
  void draw_lines(std::span<const LineVertex> lines);  ///< pairs of vertices
  void draw_grid(float half_size_m = 3.0f, float step_m = 0.5f, glm::vec3 centre = glm::vec3(0.0f));
  core::Status end_frame();

  /// Headless: waits for the last submitted frame and returns its pixels (at that frame's size).
  core::Result<RgbaImage> read_pixels();

  std::string device_name() const;
  std::uint32_t validation_messages() const;
  const FrameStats& stats() const;
  /// Size of the target as of the last begin_frame (or creation).
  platform::Extent extent() const;

  struct Impl;
  /// The renderer's parts, for its own optional pieces (UiLayer); opaque outside engine/render.
  Impl& internals();

 private:
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Debug lines of a 15-joint body (bones between tracked joints), placed by `transform`. Joints
/// with confidence 0 are left out; inferred ones (below 1) are drawn in `inferred_color`.
std::vector<LineVertex> body_skeleton_lines(const anim::BodyFrame& frame, const glm::mat4& transform,
                                            glm::vec3 color = {0.2f, 0.9f, 0.4f},
                                            glm::vec3 inferred_color = {0.95f, 0.75f, 0.2f});

/// A copy of a model for depth_parts drawing: every triangle gets its own three vertices, whose
/// u coordinate is `triangle_parts` of that triangle (per primitive, in draw order: one value per
/// triangle of each primitive of each mesh), textures and materials dropped.
assets::ModelData depth_parts_model(const assets::ModelData& model, std::span<const std::vector<std::uint8_t>> triangle_parts);

/// Depth along the view axis (millimetres, 0 where nothing was hit) and the part per pixel
/// (255 where nothing was hit) of a depth_parts frame drawn with `camera`'s projection (a
/// perspective projection with depth 0..1, as Camera uses).
struct DepthPartsImage {
  std::uint32_t width = 0, height = 0;
  std::vector<std::uint16_t> depth_mm;
  std::vector<std::uint8_t> parts;
};
DepthPartsImage decode_depth_parts(const RgbaImage& image, const Camera& camera);

/// PNG file of an image (atomic write).
core::Status write_png(const std::filesystem::path& path, const RgbaImage& image);
/// An image file (PNG, or another format stb_image reads) as RGBA; an error names the file.
core::Result<RgbaImage> read_png(const std::filesystem::path& path);

}  // namespace engine::render
