#include <engine/scene/inputs.hpp>

#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/input/openni_source.hpp>

namespace engine::scene {

core::Result<input::BodyPlaylist> playlist_load(const std::vector<std::string>& streams, const std::string& simulate,
                                                const std::string* openni_uri) {
  input::BodyPlaylist list;
  if (openni_uri) {
    ENGINE_TRY(sensor, input::OpenNiSource::open(*openni_uri));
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
    ENGINE_TRY(stream, assets::body_stream_load(s));
    list.entries.push_back({s, std::move(stream), nullptr});
  }
  return list;
}

}  // namespace engine::scene
