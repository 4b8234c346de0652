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

assets::ModelData depth_parts_model(const assets::ModelData& model, std::span<const std::vector<std::uint8_t>> triangle_parts) {
  assets::ModelData out = model;
  out.materials.clear();
  out.textures.clear();
  std::size_t k = 0;
  for (auto& mesh : out.meshes) {
    for (auto& p : mesh.primitives) {
      const std::vector<std::uint8_t>* parts = k < triangle_parts.size() ? &triangle_parts[k] : nullptr;
      ++k;
      assets::ModelPrimitive q;
      q.material = -1;
      const std::size_t triangles = p.indices.size() / 3;
      for (std::size_t t = 0; t < triangles; ++t) {
        float part = (parts && t < parts->size()) ? float((*parts)[t]) : 255.0f;
        for (int c = 0; c < 3; ++c) {
          std::uint32_t i = p.indices[t * 3 + std::size_t(c)];
          q.indices.push_back(std::uint32_t(q.positions.size()));
          q.positions.push_back(p.positions[i]);
          q.normals.push_back(p.normals[i]);
          q.uvs.push_back(glm::vec2(part, 0.0f));
          if (!p.joints.empty()) q.joints.push_back(p.joints[i]);
          if (!p.weights.empty()) q.weights.push_back(p.weights[i]);
        }
      }
      p = std::move(q);
    }
  }
  return out;
}

DepthPartsImage decode_depth_parts(const RgbaImage& image, const Camera& camera) {
  // window depth d of a perspective projection with depth 0..1 (glm::perspectiveRH_ZO): clip
  // z = P22 z_e + P32 and w = -z_e, so the distance along the view axis is -z_e = P32 / (d + P22)
  const float p22 = camera.proj[2][2], p32 = camera.proj[3][2];
  DepthPartsImage out;
  out.width = image.width;
  out.height = image.height;
  const std::size_t n = std::size_t(image.width) * image.height;
  out.depth_mm.assign(n, 0);
  out.parts.assign(n, 255);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* px = &image.pixels[i * 4];
    std::uint32_t q = (std::uint32_t(px[0]) << 16) | (std::uint32_t(px[1]) << 8) | px[2];
    if (q >= 0xFFFFFFu) continue;  // the white clear: nothing hit
    float d = float(q) / 16777215.0f;
    float z_mm = 1000.0f * p32 / (d + p22);
    if (!(z_mm > 0.0f) || z_mm > 65535.0f) continue;
    out.depth_mm[i] = std::uint16_t(std::lround(z_mm));
    out.parts[i] = px[3];
  }
  return out;
}

}  // namespace engine::render
