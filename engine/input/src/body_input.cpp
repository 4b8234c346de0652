#include <engine/input/body_input.hpp>

#include <engine/core/log.hpp>

namespace engine::input {

void update_body_inputs(ecs::Registry& registry, const core::FrameTime& t) {
  registry.view<BodyInput>().each([&](BodyInput& in) {
    in.recent.clear();
    if (!in.source || in.lost) return;
    auto r = in.source->poll(t.time_s, in.recent);
    if (!r || !in.source->connected()) {
      in.lost = true;
      in.lost_reason = r ? "the sensor disconnected" : r.error().message;
      core::log_warn("body input '{}' lost: {}", in.source->describe(), in.lost_reason);
    }
  });
}

bool body_playlist_start(ecs::Registry& registry, ecs::Entity entity, double now_s) {
  auto& list = registry.get<BodyPlaylist>(entity);
  if (list.done()) return false;
  auto& entry = list.entries[list.current];
  BodyInput in;
  if (entry.live) in.source = std::move(entry.live);
  else in.source = std::make_unique<RecordedSource>(entry.stream, false, entry.name, now_s);
  list.started_s = now_s;
  registry.emplace<BodyInput>(entity, std::move(in));
  return true;
}

void update_body_playlists(ecs::Registry& registry, const core::FrameTime& t) {
  std::vector<ecs::Entity> finished;
  registry.view<const BodyPlaylist, const BodyInput>().each([&](ecs::Entity e, const BodyPlaylist& list, const BodyInput& in) {
    if (!list.done() && in.source && in.source->finished()) finished.push_back(e);
  });
  for (ecs::Entity e : finished) {
    ++registry.get<BodyPlaylist>(e).current;
    body_playlist_start(registry, e, t.time_s);
  }
}

core::Status install(ecs::Registry&, ecs::Schedule& schedule) {
  if (schedule.has_system("input.poll_bodies")) return {};
  return schedule.add_system("input", "input.poll_bodies", update_body_inputs);
}

}  // namespace engine::input
