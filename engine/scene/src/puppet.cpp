#include <engine/scene/drawable.hpp>
#include <engine/scene/puppet.hpp>

#include <engine/input/body_input.hpp>

namespace engine::scene {
namespace {

using J = anim::BodyJoint;

// The newest frame of `recent` that can drive the pelvis (hips and neck tracked).
const anim::BodyFrame* newest_with_pelvis(const std::vector<anim::BodyFrame>& recent) {
  for (auto it = recent.rbegin(); it != recent.rend(); ++it)
    if (it->conf(J::left_hip) > 0.0f && it->conf(J::right_hip) > 0.0f && it->conf(J::neck) > 0.0f) return &*it;
  return nullptr;
}

}  // namespace

void update_puppets(ecs::Registry& registry, const core::FrameTime&) {
  auto* rigs = registry.ctx().find<SceneRigs>();
  if (!rigs) return;
  registry.view<BodyPuppet, Drawable>().each([&](BodyPuppet& puppet, Drawable& d) {
    const auto* in = registry.try_get<input::BodyInput>(puppet.body);
    if (!in || !in->source || d.rig >= rigs->rigs.size()) return;
    const CharacterRig& rig = rigs->rigs[d.rig];
    if (in->source.get() != puppet.placed_for) puppet.placement.reset();  // another performance
    const anim::BodyFrame* frame = newest_with_pelvis(in->recent);
    if (!frame) return;
    if (!puppet.placement) {
      // the first performance where the puppet was told; a later one where the character is now
      glm::vec3 origin = puppet.origin;
      float heading = puppet.heading_rad;
      if (puppet.performances > 0 && d.posed) {
        auto now = rig_body(rig, d.pose);
        origin = 0.5f * (now[std::size_t(J::left_hip)] + now[std::size_t(J::right_hip)]);
        origin.y = 0.0f;
        heading = anim::body_heading(now);
      }
      auto placement = anim::body_placement(rig.retargeter, *frame, origin, heading);
      if (!placement) return;  // wait for a full body
      puppet.placement = *placement;
      puppet.placed_for = in->source.get();
      ++puppet.performances;
    }
    auto pose = anim::retarget_body(rig.retargeter, *frame, *puppet.placement, d.posed ? &d.pose : nullptr);
    if (!pose) return;
    d.prev_pose = d.posed ? d.pose : *pose;
    d.pose = std::move(*pose);
    d.posed = true;
    puppet.body_time_s = frame->time_s;
    puppet.body_source = in->source->describe();
    if (const auto* list = registry.try_get<input::BodyPlaylist>(puppet.body)) puppet.input_started_s = list->started_s;
  });
}

}  // namespace engine::scene
