#pragma once
// --depth-replay CLIP: the demo's sensor path without a sensor. The clip, performed by a character,
// is drawn as the depth a Kinect v1 standing in front of the performer would see (the headless
// renderer, 640x480, the sensor fixed where the performance starts, facing the performer), then
// played on the demo's clock (input::RecordedDepthSource) to the depth tracker, whose bodies go
// to capture and search like any sensor's. The same depth is written as a fakenect recording, so
// `fakenect DIR kinect_retrieval --freenect` replays it through libfreenect as a Kinect would.
// The index those bodies are searched in is trained on the clips as the tracker follows them too
// (tracked_index_load_or_build).

#include <engine/bodytrack/depth.hpp>
#include <engine/render/renderer.hpp>
#include <motion_search/motion_index.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace kinect_retrieval {

/// The clip's depth frames at up to 30 Hz (time_s from the clip, from 0). Errors name the clip
/// or the character that could not be loaded, or the renderer that could not start.
engine::core::Result<std::vector<engine::bodytrack::DepthFrame>> depth_replay_render(const std::filesystem::path& clip,
                                                                                     const std::filesystem::path& character,
                                                                                     const engine::render::RendererDesc& desc);

}  // namespace kinect_retrieval

namespace kinect_retrieval {

/// The index for the depth tracker's bodies (a Kinect through libfreenect, an OpenNI2 sensor or
/// recording without NiTE2, a depth replay): the clips of `clips_dir` with the shipped settings
/// plus each clip's tracked copies (engine::scene::tracked_copies: the default character at 0.65x,
/// 0.85x and 1.0x, drawn as depth and followed by the tracker of `tracker_model`), so that the
/// forest has seen what this tracker makes of each move. A cached index as
/// motion_search::index_load_or_build keeps one, its recipe naming the tracker model: loaded from
/// `index_path` when made with this model of these clips, else built (a few minutes: every clip is
/// drawn three times; `building` is told why first, `built` afterwards) and saved there.
engine::core::Result<motion_search::MotionIndex> tracked_index_load_or_build(const std::filesystem::path& index_path,
                                                                             const std::filesystem::path& clips_dir,
                                                                             const std::filesystem::path& tracker_model,
                                                                             const engine::render::RendererDesc& desc,
                                                                             const std::function<void(const std::string&)>& building,
                                                                             bool* built, std::string* warning);

}  // namespace kinect_retrieval
