#include <engine/scene/depth_render.hpp>

#include <engine/anim/retarget.hpp>
#include <engine/platform/surface.hpp>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace engine::scene {

std::vector<std::vector<std::uint8_t>> rig_triangle_parts(const CharacterRig& rig) {
  using anim::kBodyJoints;
  const auto& model = rig.model;
  const auto& map = rig.retargeter.target_map;
  // rest-pose body joints, and which body joint each node's segment belongs to
  const auto rest_body = rig_body(rig, anim::Pose::rest(rig.skeleton));
  std::vector<int> segment(model.nodes.size(), -1);
  for (std::size_t n = 0; n < model.nodes.size(); ++n) {
    for (int j = 0; j < int(kBodyJoints); ++j)
      if (map.sources[std::size_t(j)].joint == int(n)) segment[n] = j;
    if (segment[n] < 0 && model.nodes[n].parent >= 0) segment[n] = segment[std::size_t(model.nodes[n].parent)];
  }
  // candidates per segment: the joint, its body parent and its body children
  std::array<std::vector<int>, kBodyJoints> near;
  for (int j = 0; j < int(kBodyJoints); ++j) near[std::size_t(j)].push_back(j);
  for (auto [a, b] : anim::body_bones()) {
    near[std::size_t(a)].push_back(int(b));
    near[std::size_t(b)].push_back(int(a));
  }
  auto part_of = [&](glm::vec3 p, int seg) {
    int best = 0;
    float best_d = std::numeric_limits<float>::max();
    auto consider = [&](int j) {
      float d = glm::length(p - rest_body[std::size_t(j)]);
      if (d < best_d) best_d = d, best = j;
    };
    if (seg >= 0) {
      for (int j : near[std::size_t(seg)]) consider(j);
    } else {
      for (int j = 0; j < int(kBodyJoints); ++j) consider(j);
    }
    return std::uint8_t(best);
  };

  const auto rest = render::model_pose_matrices(model, model.nodes);
  std::vector<int> mesh_node(model.meshes.size(), -1);
  for (std::size_t n = 0; n < model.nodes.size(); ++n)
    if (model.nodes[n].mesh >= 0 && mesh_node[std::size_t(model.nodes[n].mesh)] < 0) mesh_node[std::size_t(model.nodes[n].mesh)] = int(n);
  std::vector<std::vector<std::uint8_t>> out;
  for (std::size_t m = 0; m < model.meshes.size(); ++m) {
    const int node = mesh_node[m];
    for (const auto& prim : model.meshes[m].primitives) {
      std::vector<std::uint8_t> vertex_part(prim.positions.size(), 255);
      const int skin = node >= 0 ? model.nodes[std::size_t(node)].skin : -1;
      for (std::size_t v = 0; v < prim.positions.size(); ++v) {
        glm::vec3 world;
        int seg = node >= 0 ? segment[std::size_t(node)] : -1;
        if (skin >= 0 && !prim.joints.empty()) {
          glm::mat4 m4(0.0f);
          int dominant = 0;
          for (int k = 0; k < 4; ++k) {
            const std::size_t pj = rest.skin_offsets[std::size_t(skin)] + prim.joints[v][k];
            if (pj < rest.palette.size()) m4 += prim.weights[v][k] * rest.palette[pj];
            if (prim.weights[v][k] > prim.weights[v][dominant]) dominant = k;
          }
          world = glm::vec3(m4 * glm::vec4(prim.positions[v], 1.0f));
          const auto& joints = model.skins[std::size_t(skin)].joints;
          const std::size_t sj = prim.joints[v][dominant];
          if (sj < joints.size() && joints[sj] >= 0) seg = segment[std::size_t(joints[sj])];
        } else {
          world = node >= 0 ? glm::vec3(rest.node_globals[std::size_t(node)] * glm::vec4(prim.positions[v], 1.0f)) : prim.positions[v];
        }
        vertex_part[v] = part_of(world, seg);
      }
      std::vector<std::uint8_t> tri(prim.indices.size() / 3);
      for (std::size_t t = 0; t < tri.size(); ++t) {
        std::uint8_t a = vertex_part[prim.indices[3 * t]], b = vertex_part[prim.indices[3 * t + 1]],
                     c = vertex_part[prim.indices[3 * t + 2]];
        tri[t] = (b == c) ? b : a;  // the majority, else the first vertex's
      }
      out.push_back(std::move(tri));
    }
  }
  return out;
}

render::RgbaImage depth_overlay_image(const bodytrack::DepthFrame& depth, const bodytrack::TrackerView* view,
                                      const anim::BodyFrame* body) {
  render::RgbaImage im;
  const int w = depth.width(), h = depth.height();
  im.width = std::uint32_t(w);
  im.height = std::uint32_t(h);
  im.pixels.assign(std::size_t(w) * std::size_t(h) * 4, 0);
  // the tracker's view may be smaller (it halves 640-wide frames): read it at the same place
  const bool parts = view && view->width > 0 && view->height > 0 && view->parts.size() == std::size_t(view->width) * std::size_t(view->height);
  for (std::size_t i = 0; i < depth.mm.size(); ++i) {
    std::uint8_t* px = &im.pixels[i * 4];
    px[3] = 255;
    const float z = depth.mm[i];
    if (z == 0) continue;
    const float grey = std::clamp(1.15f - z / 5000.0f, 0.15f, 1.0f) * 200.0f;
    glm::vec3 c(grey);
    const int part = parts ? view->parts[std::size_t(int(i) / w * view->height / h) * std::size_t(view->width) +
                                         std::size_t(int(i) % w * view->width / w)]
                           : -1;
    if (part >= 0) {
      // a fixed colour per part (golden-ratio hues), shaded by the depth
      const float hue = std::fmod(0.618034f * float(part + 1), 1.0f) * 6.0f;
      const float f = hue - std::floor(hue);
      const int sector = int(hue) % 6;
      glm::vec3 rgb = sector == 0 ? glm::vec3(1, f, 0) : sector == 1 ? glm::vec3(1 - f, 1, 0) : sector == 2 ? glm::vec3(0, 1, f)
                    : sector == 3 ? glm::vec3(0, 1 - f, 1) : sector == 4 ? glm::vec3(f, 0, 1) : glm::vec3(1, 0, 1 - f);
      c = rgb * (0.35f * 255.0f + 0.4f * grey);
    }
    px[0] = std::uint8_t(std::clamp(c.r, 0.0f, 255.0f));
    px[1] = std::uint8_t(std::clamp(c.g, 0.0f, 255.0f));
    px[2] = std::uint8_t(std::clamp(c.b, 0.0f, 255.0f));
  }
  if (!body) return im;
  auto plot = [&](int x, int y, glm::u8vec3 c) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    std::uint8_t* px = &im.pixels[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 4];
    px[0] = c.r, px[1] = c.g, px[2] = c.b;
  };
  auto project = [&](glm::vec3 p) {
    return p.z > 0.05f ? bodytrack::camera_to_depth(depth.intrinsics, bodytrack::image_from_body(p)) : glm::vec2(-1e6f);
  };
  for (auto [a, b] : anim::body_bones()) {
    const float ca = body->conf(a), cb = body->conf(b);
    if (ca <= 0.0f || cb <= 0.0f) continue;
    const glm::u8vec3 c = (ca >= 0.5f && cb >= 0.5f) ? glm::u8vec3(60, 255, 90) : glm::u8vec3(255, 190, 40);
    glm::vec2 pa = project((*body)[a]), pb = project((*body)[b]);
    const int steps = int(std::min(4096.0f, std::max(std::abs(pb.x - pa.x), std::abs(pb.y - pa.y)))) + 1;
    for (int s = 0; s <= steps; ++s) {
      glm::vec2 q = pa + (pb - pa) * (float(s) / float(steps));
      plot(int(std::lround(q.x)), int(std::lround(q.y)), c);
    }
  }
  for (std::size_t j = 0; j < anim::kBodyJoints; ++j) {
    if (body->confidence[j] <= 0.0f) continue;
    glm::vec2 q = project(body->positions[j]);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) plot(int(std::lround(q.x)) + dx, int(std::lround(q.y)) + dy, glm::u8vec3(255, 255, 255));
  }
  return im;
}

core::Result<std::unique_ptr<DepthRenderer>> DepthRenderer::create(const bodytrack::DepthIntrinsics& k, const render::RendererDesc& desc) {
  if (k.width < 16 || k.height < 12 || k.width > 4096 || k.height > 4096 || !(k.fy > 1.0f))
    return core::fail(core::ErrorCode::invalid_argument, "depth renderer: intrinsics {}x{} fy {} are not usable", k.width, k.height, k.fy);
  std::unique_ptr<DepthRenderer> r(new DepthRenderer());
  r->intrinsics_ = k;
  r->surface_ = std::make_unique<platform::HeadlessSurface>(std::uint32_t(k.width), std::uint32_t(k.height));
  render::RendererDesc d = desc;
  d.clear_color = glm::vec3(1.0f);  // white: no hit (render::decode_depth_parts)
  d.frames_in_flight = 1;
  ENGINE_TRY(renderer, render::Renderer::create(*r->surface_, d));
  r->renderer_ = std::move(renderer);
  return r;
}

DepthRenderer::~DepthRenderer() = default;

core::Result<render::ModelHandle> DepthRenderer::add_rig(const CharacterRig& rig) {
  auto parts = rig_triangle_parts(rig);
  return renderer_->upload_model(render::depth_parts_model(rig.model, parts));
}

core::Result<DepthShot> DepthRenderer::render(render::ModelHandle model, const CharacterRig& rig, const Drawable& drawable,
                                              const SensorPlacement& placement) {
  const auto& k = intrinsics_;
  render::Camera cam;
  cam.view = glm::lookAt(placement.eye, placement.target, glm::vec3(0, 1, 0));
  const float fovy = 2.0f * std::atan(0.5f * float(k.height) / k.fy);
  cam.proj = glm::perspectiveRH_ZO(fovy, float(k.width) / float(k.height), 0.2f, 12.0f);
  cam.proj[1][1] *= -1.0f;  // Vulkan clip space has y down
  ENGINE_TRY(started, renderer_->begin_frame(cam));
  if (!started) return core::fail(core::ErrorCode::device_error, "depth renderer: no frame to draw into");
  render::DrawOptions o;
  o.depth_parts = true;
  renderer_->draw_model(model, drawable_matrices(rig, drawable), o);
  ENGINE_TRY_STATUS(renderer_->end_frame());
  ENGINE_TRY(pixels, renderer_->read_pixels());
  auto decoded = render::decode_depth_parts(pixels, cam);
  DepthShot shot;
  shot.depth.intrinsics = k;
  shot.depth.mm = std::move(decoded.depth_mm);
  shot.parts = std::move(decoded.parts);
  auto body = drawable_body(rig, drawable);
  for (std::size_t j = 0; j < anim::kBodyJoints; ++j) {
    glm::vec3 v = glm::vec3(cam.view * glm::vec4(body[j], 1.0f));
    shot.joints[j] = bodytrack::body_from_image(glm::vec3(v.x, v.y, -v.z));  // z away from the sensor
  }
  return shot;
}

core::Result<TrackedPerformance> track_rendered_clip(DepthRenderer& renderer, render::ModelHandle model, const CharacterRig& rig,
                                                     const anim::Clip& clip, bodytrack::BodyTracker& tracker,
                                                     const FilmedPerformance& filmed, std::mt19937_64& rng) {
  if (clip.frames() == 0) return core::fail(core::ErrorCode::invalid_argument, "clip '{}' has no frames", clip.name);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Drawable d0;
  d0.posed = true;
  d0.pose = clip.pose(0);
  d0.joint_scale = filmed.joint_scale;
  d0.transform = glm::scale(glm::mat4(1.0f), glm::vec3(filmed.scale * filmed.girth, filmed.scale, filmed.scale * filmed.girth));
  const auto start = drawable_body(rig, d0);
  const glm::vec3 torso = start[std::size_t(anim::BodyJoint::torso)];
  const float heading = anim::body_heading(start) + glm::radians(-filmed.yaw_range_deg + 2.0f * filmed.yaw_range_deg * unit(rng));
  SensorPlacement p;
  p.eye = glm::vec3(torso.x, filmed.height_m, torso.z) + filmed.distance_m * glm::vec3(std::sin(heading), 0.0f, std::cos(heading));
  p.target = torso;
  TrackedPerformance out;
  tracker.reset();
  for (std::size_t f = 0; f < clip.frames(); ++f) {
    Drawable d = d0;
    d.pose = clip.pose(f);
    SensorPlacement pf = p;
    if (filmed.follow) {
      const glm::vec3 torso_now = drawable_body(rig, d)[std::size_t(anim::BodyJoint::torso)];
      const glm::vec3 travel(torso_now.x - torso.x, 0.0f, torso_now.z - torso.z);
      pf.eye += travel;
      pf.target += travel;
    }
    ENGINE_TRY(shot, renderer.render(model, rig, d, pf));
    const double t = double(f) / clip.fps;
    shot.depth.time_s = t;
    anim::BodyFrame g;
    g.time_s = t;
    for (std::size_t j = 0; j < anim::kBodyJoints; ++j) g.positions[j] = shot.joints[j], g.confidence[j] = 1.0f;
    out.truth.frames.push_back(g);
    bodytrack::depth_sensor_artifacts(shot.depth, rng());
    ENGINE_TRY(body, tracker.track(shot.depth));
    if (body) out.tracked.frames.push_back(*body);
  }
  return out;
}

core::Result<std::vector<anim::BodyStream>> tracked_copies(DepthRenderer& renderer, render::ModelHandle model, CharacterRig& rig,
                                                           const std::string& key, const anim::Clip& clip, bodytrack::BodyTracker& tracker,
                                                           std::span<const float> scales, std::mt19937_64& rng, std::size_t* lost) {
  ENGINE_TRY(retargeted, rig_clip(rig, key, [&]() -> core::Result<anim::Clip> { return anim::clip_resample(clip, 30.0); }));
  std::vector<anim::BodyStream> out;
  for (float scale : scales) {
    FilmedPerformance filmed;
    filmed.scale = scale;
    ENGINE_TRY(seen, track_rendered_clip(renderer, model, rig, *retargeted, tracker, filmed, rng));
    if (seen.tracked.frames.empty()) {
      if (lost) ++*lost;
      continue;
    }
    seen.tracked.set_meta("scale", fmt::format("{:.2f}", scale));
    out.push_back(std::move(seen.tracked));
  }
  return out;
}

}  // namespace engine::scene
