#pragma once
// --depth-replay CLIP: the demo's sensor path without a sensor. The clip, performed by a character,
// is drawn as the depth a Kinect v1 standing in front of the performer would see (the headless
// renderer, 640x480, the sensor fixed where the performance starts, facing the performer), then
// played on the demo's clock (input::RecordedDepthSource) to the depth tracker, whose bodies go
// to capture and search like any sensor's. The same depth is written as a fakenect recording, so
// `fakenect DIR kinect_retrieval --freenect` replays it through libfreenect as a Kinect would.

#include <engine/bodytrack/depth.hpp>
#include <engine/render/renderer.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace kinect_retrieval {

/// The clip's depth frames at up to 30 Hz (time_s from the clip, from 0). Errors name the clip
/// or the character that could not be loaded, or the renderer that could not start.
engine::core::Result<std::vector<engine::bodytrack::DepthFrame>> depth_replay_render(const std::filesystem::path& clip,
                                                                                     const std::filesystem::path& character,
                                                                                     const engine::render::RendererDesc& desc);

}  // namespace kinect_retrieval
