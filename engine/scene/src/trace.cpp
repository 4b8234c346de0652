#include <engine/scene/scene.hpp>

#include <engine/core/fs.hpp>

#include <nlohmann/json.hpp>

namespace engine::scene {

void update_motion_traces(ecs::Registry& registry, const core::FrameTime& t) {
  auto* rigs = registry.ctx().find<SceneRigs>();
  if (!rigs) return;
  registry.view<MotionTrace, const Drawable>().each([&](ecs::Entity e, MotionTrace& trace, const Drawable& d) {
    if (d.rig >= rigs->rigs.size()) return;
    TraceSample s;
    s.time_s = t.time_s;
    s.body = drawable_body(rigs->rigs[d.rig], d);
    if (const auto* p = registry.try_get<ClipPlayer>(e); p && p->clip) {
      s.clip = p->clip_name;
      s.clip_time_s = p->time_s;
      s.plays = p->plays;
    }
    if (const auto* p = registry.try_get<BodyPuppet>(e)) {
      s.body_time_s = p->body_time_s;
      s.body_source = p->body_source;
      s.performances = p->performances;
      s.input_started_s = p->input_started_s;
    }
    trace.samples.push_back(std::move(s));
  });
}

core::Status motion_traces_save(ecs::Registry& registry, const std::filesystem::path& path) {
  nlohmann::json j;
  j["traces"] = nlohmann::json::array();
  registry.view<const MotionTrace>().each([&](const MotionTrace& trace) {
    nlohmann::json samples = nlohmann::json::array();
    for (const auto& s : trace.samples) {
      nlohmann::json body = nlohmann::json::array();
      for (const auto& p : s.body) body.push_back({p.x, p.y, p.z});
      nlohmann::json js{{"time_s", s.time_s}, {"body", std::move(body)}};
      if (!s.clip.empty()) js.update({{"clip", s.clip}, {"clip_time_s", s.clip_time_s}, {"plays", s.plays}});
      if (s.performances > 0)
        js.update({{"body_time_s", s.body_time_s}, {"input_started_s", s.input_started_s}, {"body_source", s.body_source},
                   {"performances", s.performances}});
      samples.push_back(std::move(js));
    }
    j["traces"].push_back({{"name", trace.name}, {"samples", std::move(samples)}});
  });
  // names that are not UTF-8 (a file name in another encoding) are replaced, not thrown on
  return core::write_file_atomic(path, j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

}  // namespace engine::scene
