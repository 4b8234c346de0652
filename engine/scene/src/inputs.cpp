#include <engine/scene/inputs.hpp>

#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/kinect_datasets.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/bodytrack/tracker.hpp>

#include <memory>

namespace engine::scene {

input::DepthTrackerFactory depth_tracker_factory(const std::string& model) {
  return [model]() -> core::Result<input::DepthTrackFn> {
    const std::filesystem::path path = model.empty() ? bodytrack::BodyTracker::default_model_path() : std::filesystem::path(model);
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
      return core::fail(core::ErrorCode::not_found,
                        "the depth body tracker's model {} is missing (`bodytrack train` writes one, see docs/BODYTRACK.md; --depth-model names another)",
                        path.string());
    // a sensor's stream: a person is taken for one once they move (a chair is not)
    bodytrack::TrackerOptions options;
    options.detect_by_motion = true;
    ENGINE_TRY(tracker, bodytrack::BodyTracker::load(path, options));
    // shared: the function is copied into the source that runs it
    auto shared = std::make_shared<bodytrack::BodyTracker>(std::move(tracker));
    return input::DepthTrackFn([shared](const bodytrack::DepthFrame& frame) { return shared->track(frame); });
  };
}

core::Result<input::BodyPlaylist> playlist_load(const std::vector<std::string>& streams, const std::string& simulate,
                                                const std::string* openni_uri) {
  input::BodyPlaylist list;
  if (openni_uri) {
    ENGINE_TRY(sensor, input::openni_body_source(*openni_uri, input::BodyTracking::automatic, depth_tracker_factory()));
    anim::BodyStream none;
    none.frames.resize(1);  // a sensor has no file: one empty frame stands for its stream
    list.entries.push_back({sensor->describe(), std::move(none), std::move(sensor)});
    return list;
  }
  if (!simulate.empty()) {
    ENGINE_TRY(clips, assets::motion_load(simulate));
    auto map = anim::body_map_auto(clips.front().skeleton);
    if (!map) return core::fail(map.error().code, "{}: {}", simulate, map.error().message);
    list.entries.push_back({simulate, anim::kinect_simulate(clips.front(), *map, {}), nullptr});
  }
  for (const auto& s : streams) {
    ENGINE_TRY(stream, assets::skeleton_recording_load(s));
    // a header and no rows: nothing to play or query (the demos would run idle and report success)
    if (stream.frames.empty()) return core::fail(core::ErrorCode::invalid_argument, "{}: the stream has no frames", s);
    list.entries.push_back({s, std::move(stream), nullptr});
  }
  return list;
}

}  // namespace engine::scene
