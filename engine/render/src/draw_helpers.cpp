// CPU-side helpers of the public API that need no device: the framing camera, a model's pose
// matrices and a body's skeleton lines.

#include <engine/render/renderer.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace engine::render {

Camera Camera::frame_box(glm::vec3 lo, glm::vec3 hi, float aspect, float yaw_deg, float pitch_deg) {
  glm::vec3 c = 0.5f * (lo + hi);
  float r = std::max(0.5f * glm::length(hi - lo), 1e-3f);
  const float fov = glm::radians(40.0f);
  float dist = r / std::sin(0.5f * fov) * 1.02f;
  float yaw = glm::radians(yaw_deg), pitch = glm::radians(pitch_deg);
  glm::vec3 dir(std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch));
  Camera cam;
  cam.view = glm::lookAt(c + dir * dist, c, glm::vec3(0, 1, 0));
  cam.proj = glm::perspectiveRH_ZO(fov, aspect, dist * 0.05f, dist * 4.0f);
  cam.proj[1][1] *= -1.0f;  // Vulkan clip space has y down
  return cam;
}

ModelPose model_pose_matrices(const assets::ModelData& model, std::span<const assets::ModelNode> nodes) {
  ModelPose p;
  p.node_globals = assets::model_node_globals(nodes);
  for (std::size_t s = 0; s < model.skins.size(); ++s) {
    p.skin_offsets.push_back(std::uint32_t(p.palette.size()));
    assets::model_skin_palette(p.palette, model, int(s), p.node_globals);
  }
  return p;
}

std::vector<LineVertex> body_skeleton_lines(const anim::BodyFrame& frame, const glm::mat4& transform, glm::vec3 color,
                                            glm::vec3 inferred_color) {
  std::vector<LineVertex> out;
  for (auto [a, b] : anim::body_bones()) {
    float ca = frame.conf(a), cb = frame.conf(b);
    if (ca <= 0.0f || cb <= 0.0f) continue;
    glm::vec3 pa = glm::vec3(transform * glm::vec4(frame[a], 1.0f)), pb = glm::vec3(transform * glm::vec4(frame[b], 1.0f));
    glm::vec3 c = (ca < 1.0f || cb < 1.0f) ? inferred_color : color;
    out.push_back({pa, c});
    out.push_back({pb, c});
  }
  return out;
}

}  // namespace engine::render
