#include <engine/scene/clip_player.hpp>

#include <algorithm>

namespace engine::scene {
namespace {

using J = anim::BodyJoint;

glm::vec3 hip_centre(const std::array<glm::vec3, anim::kBodyJoints>& body) {
  return 0.5f * (body[std::size_t(J::left_hip)] + body[std::size_t(J::right_hip)]);
}

}  // namespace

anim::Pose clip_player_sample(const ClipPlayer& p, double t) {
  anim::Pose pose = anim::clip_sample(*p.clip, t);
  pose.local_positions[0] = p.rebase_rot * pose.local_positions[0] + p.rebase_pos;
  pose.local_rotations[0] = glm::normalize(p.rebase_rot * pose.local_rotations[0]);
  return pose;
}

void clip_player_start(ClipPlayer& player, const Drawable& d, const CharacterRig& rig, std::string name, const anim::Clip& clip,
                       double offset_s) {
  ClipPlayer p;
  p.halflife_s = player.halflife_s;
  p.plays = player.plays + 1;
  p.clip_name = std::move(name);
  p.clip = &clip;
  p.time_s = std::clamp(offset_s, 0.0, p.clip->duration_s());
  // rebase so the clip's frame at the offset stands where the character stands now
  auto clip_body = rig_body(rig, anim::clip_sample(*p.clip, p.time_s));
  glm::vec3 clip_hip = hip_centre(clip_body);
  float heading = 0.0f;
  glm::vec3 here(0.0f);
  if (d.posed) {
    auto now = rig_body(rig, d.pose);
    heading = anim::body_heading(now);
    here = hip_centre(now);
  }
  p.rebase_rot = glm::angleAxis(heading - anim::body_heading(clip_body), glm::vec3(0, 1, 0));
  glm::vec3 moved = p.rebase_rot * clip_hip;
  p.rebase_pos = glm::vec3(here.x - moved.x, 0.0f, here.z - moved.z);
  if (d.posed) {
    const float dt = 1.0f / 30.0f;
    anim::inertialize_transition(p.blend, d.pose, d.prev_pose, clip_player_sample(p, p.time_s), clip_player_sample(p, p.time_s - dt),
                                 dt);
  }
  player = std::move(p);
}

void clip_player_advance(ClipPlayer& p, Drawable& d, const CharacterRig& rig, double dt) {
  if (!p.clip) return;
  p.time_s += dt;
  if (p.time_s > p.clip->duration_s()) {
    // loop the clip from its start, re-based to where it ended
    auto end_body = rig_body(rig, d.pose);
    p.time_s = 0.0;
    auto start_body = rig_body(rig, anim::clip_sample(*p.clip, 0.0));
    glm::vec3 a = hip_centre(start_body), b = hip_centre(end_body);
    p.rebase_rot = glm::angleAxis(anim::body_heading(end_body) - anim::body_heading(start_body), glm::vec3(0, 1, 0));
    glm::vec3 m = p.rebase_rot * a;
    p.rebase_pos = glm::vec3(b.x - m.x, 0.0f, b.z - m.z);
    const float fdt = float(dt);
    anim::inertialize_transition(p.blend, d.pose, d.prev_pose, clip_player_sample(p, 0.0), clip_player_sample(p, -fdt), fdt);
  }
  d.prev_pose = d.pose;
  d.pose = anim::inertialize_update(p.blend, clip_player_sample(p, p.time_s), p.halflife_s, float(dt));
  d.posed = true;
}

core::Status play_clip(ecs::Registry& registry, ecs::Entity character, const std::string& name, double offset_s,
                       const ClipSource& source) {
  const Drawable* d = registry.try_get<Drawable>(character);
  if (!d) return core::fail(core::ErrorCode::invalid_argument, "play_clip '{}': the entity has no Drawable", name);
  CharacterRig& rig = rig_get(registry, d->rig);
  ENGINE_TRY(clip, rig_clip(rig, name, source));
  ClipPlayer* player = registry.try_get<ClipPlayer>(character);
  if (!player) player = &registry.emplace<ClipPlayer>(character);
  clip_player_start(*player, *registry.try_get<Drawable>(character), rig, name, *clip, offset_s);
  return {};
}

void update_animation(ecs::Registry& registry, const core::FrameTime& t) {
  auto* rigs = registry.ctx().find<SceneRigs>();
  if (!rigs) return;
  registry.view<ClipPlayer, Drawable>().each([&](ClipPlayer& p, Drawable& d) {
    if (d.rig < rigs->rigs.size()) clip_player_advance(p, d, rigs->rigs[d.rig], t.dt_s);
  });
}

}  // namespace engine::scene
