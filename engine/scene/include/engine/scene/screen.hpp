#pragma once
// Drawing the world. The Screen (registry ctx) owns the surface (a window, or an offscreen image
// when headless) and the renderer; each rig's model is uploaded on first draw. A frame is four
// steps in three phases (scene::install adds them):
//
//   frame phase   "scene.camera":       every FollowCamera frames its targets
//                 "scene.begin_frame":  the renderer starts a frame seen by the first FollowCamera
//   render phase  "scene.draw_floors", "scene.draw_models", "scene.draw_skeletons"; an app's own
//                 drawing (debug lines, an ImGui panel) goes in this phase after them
//   present phase "scene.end_frame":    submits (and presents) the frame
//                 "scene.write_frames": headless, with a FrameOutput: the image to the mp4 and
//                                       every Nth frame to a PNG
//
// Systems cannot return errors: a failed render step stores it in Screen::error, and the loop
// (scene::run) stops with it.

#include <engine/core/result.hpp>
#include <engine/core/time.hpp>
#include <engine/ecs/registry.hpp>
#include <engine/platform/surface.hpp>
#include <engine/render/renderer.hpp>
#include <engine/render/ui_layer.hpp>
#include <engine/render/video.hpp>
#include <engine/scene/rig.hpp>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace engine::scene {

struct ScreenDesc {
  std::string title = "engine";
  std::uint32_t width = 1280, height = 720;
  bool headless = false;    ///< offscreen even when a display is there
  bool validation = false;  ///< the Khronos validation layer (every message counted)
  bool ui = false;          ///< a Dear ImGui overlay (its new_frame called at each frame's start)
  std::string device_name;  ///< substring of the Vulkan device to use (empty: auto); the program
                            ///< may fill it from ENGINE_VK_DEVICE (render::renderer_desc_from_environment)
};

struct Screen {
  std::unique_ptr<platform::Surface> surface;
  platform::GlfwSurface* window = nullptr;  ///< null when headless
  std::unique_ptr<render::Renderer> renderer;
  std::unique_ptr<render::UiLayer> ui_layer;  ///< after the renderer, so destroyed before it; the other
                                              ///< order is safe too (the renderer detaches the layer)
  render::RendererDesc renderer_desc;
  std::vector<std::optional<render::ModelHandle>> models;  ///< by RigId, uploaded on first draw
  bool ui = false;
  std::string title;  ///< ScreenDesc::title: the program's name in its messages
  bool frame_open = false;  ///< between begin_frame and end_frame of this frame
  bool presented = false;   ///< this frame was submitted
  std::chrono::steady_clock::time_point presented_at;  ///< when it was
  std::optional<core::Error> error;  ///< the first failed render step
  bool headless() const { return window == nullptr; }
};

/// Opens the screen into the world's context: a window, or offscreen when desc.headless or when
/// no window can open (then `fallback_reason`, when given, says why; headless from then on).
core::Result<Screen*> screen_open(ecs::Registry& registry, const ScreenDesc& desc, std::string* fallback_reason = nullptr);

/// A program's screen and frame files from its usual options, as the samples open them: the
/// screen of `screen` (a window that cannot open is said once on stderr, "<title>: <why>; running
/// headless into <out>"), then, when it is headless, a FrameOutput into `out`: every png_every-th
/// frame as PNG and every frame to <title>.mp4 at `fps`. The program fills `screen.validation` and
/// `screen.device_name` (render::renderer_desc_from_environment): nothing here reads the environment.
struct ProgramScreenDesc {
  ScreenDesc screen;
  std::filesystem::path out;
  int png_every = 5;
  double fps = 30.0;
};
core::Result<Screen*> program_screen_open(ecs::Registry& registry, const ProgramScreenDesc& desc);

/// The end of such a program's run: the mp4 finished (a failure is a warning on stderr, as the
/// video is optional; its path, or an empty one, is returned), then an error when the Vulkan
/// validation layer reported anything.
core::Result<std::filesystem::path> program_screen_close(ecs::Registry& registry);

/// A camera that keeps its targets' drawables in view: the box from the lowest to the highest of
/// their bounds' centres, widened by `margin` (x, z) and from the floor to `height_m`.
struct FollowCamera {
  std::vector<ecs::Entity> targets;
  glm::vec2 margin{1.3f, 0.5f};
  /// the height framed: at least this, and a character taller than 0.9 of it is framed by its own
  /// rest height (the margins grow with it), so a character of any size stands in frame
  float height_m = 2.0f;
  float yaw_deg = 0.0f, pitch_deg = 10.0f;
  // state
  glm::vec3 centre{0.0f};  ///< the targets' centre (bounds centre of one target)
  float framing_scale = 1.0f;  ///< how much larger than height_m the framing is (1: not)
  render::Camera camera;
};

/// A ground grid under a camera's centre (rounded to whole metres) or at `centre`.
struct Floor {
  float half_size_m = 6.0f, step_m = 0.5f;
  ecs::Entity camera;       ///< null: stays at `centre`
  glm::vec3 centre{0.0f};
};

/// The performer as the sensor sees them, as lines beside a camera's centre: the body's newest
/// frame, feet on the floor, turned by yaw_deg (180: facing the camera like a mirror).
struct SkeletonOverlay {
  ecs::Entity body;         ///< the entity holding the input::BodyInput
  ecs::Entity camera;
  glm::vec3 offset{1.1f, 0.0f, 0.0f};
  float yaw_deg = 180.0f;
  // state
  std::optional<anim::BodyFrame> last;  ///< newest frame seen
};

/// Headless frame files (registry ctx): every frame to `video` (an mp4 through ffmpeg, when
/// opened) and every png_every-th frame to folder/frame_NNNNN.png (N: RunControl::frame).
struct FrameOutput {
  std::filesystem::path folder;
  int png_every = 5;
  std::optional<render::VideoWriter> video;
  std::size_t pngs = 0;  ///< written so far
};

/// Puts a FrameOutput into the world: the folder is made, and the mp4 `video_name` opened when
/// ffmpeg is there and the size is even (else no video, with a warning when ffmpeg failed).
core::Result<FrameOutput*> frame_output_open(ecs::Registry& registry, const std::filesystem::path& folder, int png_every,
                                             const std::string& video_name, double fps);
/// Ends the video: its path, or an empty path when there was none.
core::Result<std::filesystem::path> frame_output_finish(ecs::Registry& registry);

void update_cameras(ecs::Registry& registry, const core::FrameTime& t);
void begin_frame(ecs::Registry& registry, const core::FrameTime& t);
void draw_floors(ecs::Registry& registry, const core::FrameTime& t);
void draw_models(ecs::Registry& registry, const core::FrameTime& t);
void update_skeleton_overlays(ecs::Registry& registry, const core::FrameTime& t);
void draw_skeletons(ecs::Registry& registry, const core::FrameTime& t);
void end_frame(ecs::Registry& registry, const core::FrameTime& t);
void write_frames(ecs::Registry& registry, const core::FrameTime& t);

/// The open screen's renderer while a frame is open (for an app's own draw systems), else null.
render::Renderer* frame_renderer(ecs::Registry& registry);

}  // namespace engine::scene
