#include <engine/assets/gltf_model.hpp>
#include <engine/assets/input_formats.hpp>
#include <engine/assets/limits.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/assets/text.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/log.hpp>

#include "gltf_accessor.hpp"
#include "gltf_read.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <functional>
#include <sstream>
#include <unordered_set>

namespace engine::assets {
namespace {

struct NodeSkeleton {
  anim::Skeleton skeleton;
  std::vector<int> node_of_joint;
  std::vector<int> joint_of_node;
  std::vector<glm::vec3> parent_scale;  ///< per joint: accumulated scale of its ancestors
};

core::Result<NodeSkeleton> node_skeleton(const tinygltf::Model& model, const std::string& file) {
  const std::size_t n = model.nodes.size();
  if (n == 0) return core::fail(core::ErrorCode::parse_error, "{}: no nodes", file);
  std::vector<int> parent(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    for (int c : model.nodes[i].children) {
      if (c < 0 || std::size_t(c) >= n) return core::fail(core::ErrorCode::parse_error, "{}: nodes[{}] has a bad child", file, i);
      if (parent[std::size_t(c)] >= 0)
        return core::fail(core::ErrorCode::parse_error, "{}: node {} has two parents", file, c);
      parent[std::size_t(c)] = int(i);
    }
  NodeSkeleton out;
  out.joint_of_node.assign(n, -1);
  anim::SkeletonDesc desc;
  std::vector<glm::vec3> scale_of(n, glm::vec3(1.0f));
  std::unordered_set<std::string> names;
  // Depth-first from each root with an explicit stack (children in their listed order), so
  // parents precede children and a chain a million nodes deep is an error, not a stack overflow.
  struct Open {
    int node;
    std::size_t depth;
  };
  std::vector<Open> stack;
  for (std::size_t root = 0; root < n; ++root) {
    if (parent[root] >= 0) continue;
    stack.push_back({int(root), 0});
    while (!stack.empty()) {
      const auto [node, depth] = stack.back();
      stack.pop_back();
      if (depth >= kMaxJointDepth)
        return core::fail(core::ErrorCode::parse_error, "{}: nodes[{}] is nested more than {} deep", file, node, kMaxJointDepth);
      if (desc.names.size() >= kMaxJoints)
        return core::fail(core::ErrorCode::parse_error, "{}: more than {} nodes in the skeleton", file, kMaxJoints);
      const auto& nd = model.nodes[std::size_t(node)];
      int joint = int(desc.names.size());
      out.joint_of_node[std::size_t(node)] = joint;
      out.node_of_joint.push_back(node);
      std::string name = nd.name.empty() ? "node" + std::to_string(node) : name_sanitize(nd.name);
      while (!names.insert(name).second) name.append(1, '_').append(std::to_string(node));
      desc.names.push_back(name);
      const int p = parent[std::size_t(node)];
      desc.parents.push_back(p >= 0 ? out.joint_of_node[std::size_t(p)] : -1);
      // a double outside float's range turns into a float by undefined behaviour (it was inf in one
      // build and not in another): every value is checked as a double first
      auto floats_ok = [](const std::vector<double>& v) {
        return std::all_of(v.begin(), v.end(), [](double d) { return std::isfinite(d) && std::abs(d) <= double(FLT_MAX); });
      };
      if (!floats_ok(nd.matrix) || !floats_ok(nd.translation) || !floats_ok(nd.rotation) || !floats_ok(nd.scale))
        return core::fail(core::ErrorCode::parse_error, "{}: nodes[{}]: translation or scale is not a finite float", file, node);
      glm::vec3 t(0.0f);
      glm::quat r(1, 0, 0, 0);
      if (nd.matrix.size() == 16) {
        glm::mat4 m;
        for (int k = 0; k < 16; ++k) m[k / 4][k % 4] = float(nd.matrix[std::size_t(k)]);
        t = glm::vec3(m[3]);
        r = glm::quat_cast(glm::mat3(glm::normalize(glm::vec3(m[0])), glm::normalize(glm::vec3(m[1])),
                                     glm::normalize(glm::vec3(m[2]))));
      } else {
        if (nd.translation.size() == 3) t = glm::vec3(float(nd.translation[0]), float(nd.translation[1]), float(nd.translation[2]));
        if (nd.rotation.size() == 4)
          r = glm::quat(float(nd.rotation[3]), float(nd.rotation[0]), float(nd.rotation[1]), float(nd.rotation[2]));
      }
      // Pose has no scale: bake each node's (accumulated) scale into its children's translations.
      glm::vec3 inherited = p >= 0 ? scale_of[std::size_t(p)] : glm::vec3(1.0f);
      glm::vec3 own(1.0f);
      if (nd.matrix.size() == 16) {
        for (int k = 0; k < 3; ++k)
          own[k] = glm::length(glm::vec3(float(nd.matrix[std::size_t(4 * k)]), float(nd.matrix[std::size_t(4 * k + 1)]),
                                         float(nd.matrix[std::size_t(4 * k + 2)])));
      } else if (nd.scale.size() == 3) {
        own = glm::vec3(float(nd.scale[0]), float(nd.scale[1]), float(nd.scale[2]));
      }
      if (!std::isfinite(t.x) || !std::isfinite(t.y) || !std::isfinite(t.z) || !std::isfinite(own.x) || !std::isfinite(own.y) ||
          !std::isfinite(own.z))
        return core::fail(core::ErrorCode::parse_error, "{}: nodes[{}]: translation or scale is not a finite float", file, node);
      scale_of[std::size_t(node)] = inherited * own;
      out.parent_scale.push_back(inherited);
      desc.offsets.push_back(t * inherited);
      desc.rest_rotations.push_back(r);
      for (auto c = nd.children.rbegin(); c != nd.children.rend(); ++c) stack.push_back({*c, depth + 1});
    }
  }
  // every node has at most one parent, so nodes no root reaches lie on a cycle
  if (desc.names.size() != n) return core::fail(core::ErrorCode::parse_error, "{}: node hierarchy has a cycle", file);
  desc.end_sites.assign(desc.names.size(), std::nullopt);
  auto sk = anim::Skeleton::create(std::move(desc));
  if (!sk) return core::fail(core::ErrorCode::parse_error, "{}: {}", file, excerpt(sk.error().message, 300));  // it quotes node names
  out.skeleton = std::move(*sk);
  return out;
}

struct Track {
  std::vector<float> times;
  std::vector<float> values;
  int comps = 0;
  std::string interpolation;
};

// Value of a sampler track at time t (LINEAR, STEP, CUBICSPLINE); quaternions slerped.
std::vector<float> sample_track(const Track& tr, float t, bool quat) {
  const auto& ts = tr.times;
  const int c = tr.comps;
  const bool cubic = tr.interpolation == "CUBICSPLINE";
  auto value = [&](std::size_t k) {
    std::size_t base = cubic ? (k * 3 + 1) * std::size_t(c) : k * std::size_t(c);
    return std::vector<float>(tr.values.begin() + long(base), tr.values.begin() + long(base) + c);
  };
  if (t <= ts.front()) return value(0);
  if (t >= ts.back()) return value(ts.size() - 1);
  auto it = std::upper_bound(ts.begin(), ts.end(), t);
  std::size_t k1 = std::size_t(it - ts.begin()), k0 = k1 - 1;
  float dt = ts[k1] - ts[k0];
  float a = dt > 0 ? (t - ts[k0]) / dt : 0.0f;
  if (tr.interpolation == "STEP") return value(k0);
  std::vector<float> out(static_cast<std::size_t>(c), 0.0f);
  if (cubic) {
    auto at = [&](std::size_t k, int part, int i) { return tr.values[(k * 3 + std::size_t(part)) * std::size_t(c) + std::size_t(i)]; };
    float a2 = a * a, a3 = a2 * a;
    for (int i = 0; i < c; ++i) {
      float p0 = at(k0, 1, i), m0 = dt * at(k0, 2, i), p1 = at(k1, 1, i), m1 = dt * at(k1, 0, i);
      out[std::size_t(i)] = (2 * a3 - 3 * a2 + 1) * p0 + (a3 - 2 * a2 + a) * m0 + (-2 * a3 + 3 * a2) * p1 + (a3 - a2) * m1;
    }
    return out;
  }
  auto v0 = value(k0), v1 = value(k1);
  if (quat) {
    glm::quat q0(v0[3], v0[0], v0[1], v0[2]), q1(v1[3], v1[0], v1[1], v1[2]);
    if (glm::dot(q0, q1) < 0) q1 = -q1;
    glm::quat q = glm::slerp(q0, q1, a);
    return {q.x, q.y, q.z, q.w};
  }
  for (int i = 0; i < c; ++i) out[std::size_t(i)] = v0[std::size_t(i)] + a * (v1[std::size_t(i)] - v0[std::size_t(i)]);
  return out;
}

}  // namespace

core::Result<anim::Skeleton> gltf_load_skeleton(const std::filesystem::path& path) {
  auto model = detail::gltf_read_file(path, {.decode_images = false});
  if (!model) return core::unexpected(model.error());
  auto ns = node_skeleton(*model, path.string());
  if (!ns) return core::unexpected(ns.error());
  return std::move(ns->skeleton);
}

namespace {

core::Result<std::vector<anim::Clip>> model_animations(const tinygltf::Model& gltf, const std::string& file,
                                                       const GltfAnimOptions& options) {
  if (!(options.fps >= kMinFrameRate && options.fps <= kMaxFrameRate))
    return core::fail(core::ErrorCode::invalid_argument, "{}: fps {} is outside [{}, {}]", file, options.fps, kMinFrameRate,
                      kMaxFrameRate);
  const std::string stem = std::filesystem::path(file).stem().string();
  auto ns = node_skeleton(gltf, file);
  if (!ns) return core::unexpected(ns.error());
  if (gltf.animations.empty()) return core::fail(core::ErrorCode::not_found, "{}: no animations", file);
  std::vector<anim::Clip> clips;
  std::size_t values_read = 0;
  for (std::size_t ai = 0; ai < gltf.animations.size(); ++ai) {
    const auto& a = gltf.animations[ai];
    struct Bound {
      int joint;
      bool rotation;
      Track track;
    };
    std::vector<Bound> bound;
    float duration = 0.0f;
    for (std::size_t ci = 0; ci < a.channels.size(); ++ci) {
      const auto& ch = a.channels[ci];
      if (ch.target_path != "translation" && ch.target_path != "rotation") continue;  // scale/weights not in Pose
      if (ch.target_node < 0 || std::size_t(ch.target_node) >= gltf.nodes.size())
        return core::fail(core::ErrorCode::parse_error, "{}: animations[{}].channels[{}] targets no node", file, ai, ci);
      if (ch.sampler < 0 || std::size_t(ch.sampler) >= a.samplers.size())
        return core::fail(core::ErrorCode::parse_error, "{}: animations[{}].channels[{}] has a bad sampler", file, ai, ci);
      const auto& s = a.samplers[std::size_t(ch.sampler)];
      Track tr;
      tr.interpolation = s.interpolation.empty() ? "LINEAR" : s.interpolation;
      auto times = detail::gltf_read_floats(gltf, s.input, file);
      if (!times) return core::unexpected(times.error());
      auto values = detail::gltf_read_floats(gltf, s.output, file);
      if (!values) return core::unexpected(values.error());
      values_read += times->size() + values->size();
      if (values_read > kMaxAnimationValues)
        return core::fail(core::ErrorCode::parse_error, "{}: animations[{}].channels[{}]: the channels read more than {} values",
                          file, ai, ci, kMaxAnimationValues);
      tr.times = std::move(*times);
      tr.values = std::move(*values);
      tr.comps = ch.target_path == "rotation" ? 4 : 3;
      std::size_t per_key = std::size_t(tr.comps) * (tr.interpolation == "CUBICSPLINE" ? 3 : 1);
      if (tr.times.empty() || tr.values.size() != tr.times.size() * per_key)
        return core::fail(core::ErrorCode::parse_error, "{}: animations[{}].samplers[{}]: {} keys but {} values", file, ai,
                          ch.sampler, tr.times.size(), tr.values.size());
      for (float v : tr.times)
        if (!std::isfinite(v) || std::abs(v) > kMaxClipDurationS)
          return core::fail(core::ErrorCode::parse_error, "{}: animations[{}].samplers[{}]: key time {} is not in [-{}, {}] s", file,
                            ai, ch.sampler, v, kMaxClipDurationS, kMaxClipDurationS);
      for (std::size_t k = 1; k < tr.times.size(); ++k)
        if (!(tr.times[k] >= tr.times[k - 1]))
          return core::fail(core::ErrorCode::parse_error, "{}: animations[{}].samplers[{}]: key times decrease", file, ai, ch.sampler);
      ENGINE_TRY_STATUS(
          detail::gltf_check_key_times(gltf, s.input, tr.times, file, fmt::format("animations[{}].samplers[{}]", ai, ch.sampler)));
      for (float v : tr.values)
        if (!std::isfinite(v))
          return core::fail(core::ErrorCode::parse_error, "{}: animations[{}].samplers[{}]: non-finite value", file, ai, ch.sampler);
      duration = std::max(duration, tr.times.back());
      bound.push_back({ns->joint_of_node[std::size_t(ch.target_node)], ch.target_path == "rotation", std::move(tr)});
    }
    // One track per joint and path: a later channel on the same target replaced an earlier one
    // anyway, and without this, thousands of channels on one node made frames x channels samples
    // (the spec allows one; the last is kept, as before).
    std::vector<std::uint8_t> targeted(2 * ns->skeleton.size(), 0);
    std::vector<Bound> tracks;
    for (auto b = bound.rbegin(); b != bound.rend(); ++b) {
      auto& seen = targeted[2 * std::size_t(b->joint) + b->rotation];
      if (seen) continue;
      seen = 1;
      tracks.push_back(std::move(*b));
    }
    anim::Clip clip;
    clip.name = a.name.empty() ? stem + "_" + std::to_string(ai) : name_sanitize(a.name);
    clip.skeleton = ns->skeleton;
    clip.fps = options.fps;
    std::size_t frames = std::size_t(std::floor(double(duration) * options.fps + 1e-6)) + 1;
    if (frames > kMaxClipJointFrames / clip.skeleton.size())
      return core::fail(core::ErrorCode::parse_error,
                        "{}: animations[{}]: {:.1f} s at {} fps of {} joints is more than the {} joint-frames a clip may have",
                        file, ai, duration, options.fps, clip.skeleton.size(), kMaxClipJointFrames);
    clip.resize(frames);
    for (std::size_t f = 0; f < frames; ++f) {
      float t = float(double(f) / options.fps);
      for (const auto& b : tracks) {
        auto v = sample_track(b.track, t, b.rotation);
        if (b.rotation)
          clip.local_rotations(f, std::size_t(b.joint)) = glm::normalize(glm::quat(v[3], v[0], v[1], v[2]));
        else
          clip.local_positions(f, std::size_t(b.joint)) = glm::vec3(v[0], v[1], v[2]) * ns->parent_scale[std::size_t(b.joint)];
      }
    }
    clips.push_back(std::move(clip));
  }
  return clips;
}

}  // namespace

core::Result<std::vector<anim::Clip>> gltf_parse_animations(std::string_view bytes, const std::string& file_name,
                                                            const std::filesystem::path& base_dir,
                                                            const GltfAnimOptions& options) {
  auto model = detail::gltf_read_bytes(bytes, file_name, base_dir, {.decode_images = false});
  if (!model) return core::unexpected(model.error());
  return model_animations(*model, file_name, options);
}

core::Result<std::vector<anim::Clip>> gltf_load_animations(const std::filesystem::path& path, const GltfAnimOptions& options) {
  auto model = detail::gltf_read_file(path, {.decode_images = false});
  if (!model) return core::unexpected(model.error());
  return model_animations(*model, path.string(), options);
}

std::optional<MotionFormat> motion_format_detect(const std::filesystem::path& path) {
  const auto ext = extension_lower(path);
  for (const auto& format : input_formats()) {
    if (!format.motion || std::find(format.extensions.begin(), format.extensions.end(), ext) == format.extensions.end()) continue;
    if (*format.motion != MotionFormat::deepmimic) return format.motion;
    // DeepMimic's .txt/.json are told from other text by their "Frames" key
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return std::nullopt;
    char buf[512] = {};
    std::size_t n = std::fread(buf, 1, sizeof(buf) - 1, f);
    std::fclose(f);
    if (std::string_view(buf, n).find("\"Frames\"") != std::string_view::npos) return MotionFormat::deepmimic;
  }
  return std::nullopt;
}

core::Result<std::vector<anim::Clip>> motion_load(const std::filesystem::path& path, const MotionLoadOptions& options) {
  auto fmt = options.format ? options.format : motion_format_detect(path);
  if (!fmt) {
    std::error_code ec;  // a loop of links is "too many levels of symbolic links", not an escaped exception
    if (!std::filesystem::exists(path, ec))
      return core::fail(core::ErrorCode::not_found, "{}: {}", path.string(), ec ? ec.message() : "no such file");
    return core::fail(core::ErrorCode::unsupported, "{}: not a motion file this tool reads ({})", path.string(), motion_formats_text());
  }
  std::vector<anim::Clip> out;
  switch (*fmt) {
    case MotionFormat::bvh: {
      auto c = bvh_load(path, options.bvh);
      if (!c) return core::unexpected(c.error());
      out.push_back(std::move(*c));
      break;
    }
    case MotionFormat::deepmimic: {
      auto c = deepmimic_load(path, options.deepmimic);
      if (!c) return core::unexpected(c.error());
      out.push_back(std::move(*c));
      break;
    }
    case MotionFormat::gltf: return gltf_load_animations(path, options.gltf);
  }
  return out;
}

}  // namespace engine::assets

namespace engine::assets {

core::Status gltf_write_with_animation(const std::filesystem::path& character_path, const anim::Clip& clip,
                                       const std::string& animation_name, const std::filesystem::path& out_path) {
  // the character as the renderer loads it (skins, meshes, accessors checked): a file written
  // around a character the viewer and the demos refuse would be refused by them in turn
  if (auto model = gltf_load_model(character_path); !model) return core::unexpected(model.error());
  auto loaded = detail::gltf_read_file(character_path);
  if (!loaded) return core::unexpected(loaded.error());
  tinygltf::Model g = std::move(*loaded);
  if (g.buffers.empty()) g.buffers.emplace_back();
  auto& buf = g.buffers[0];
  buf.uri.clear();  // written as the GLB's BIN chunk, not a data URI
  auto append = [&](const void* data, std::size_t bytes, int component, int type, std::size_t count, bool minmax_scalar) {
    while (buf.data.size() % 4) buf.data.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buf.data.size();
    view.byteLength = bytes;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.data.insert(buf.data.end(), p, p + bytes);
    g.bufferViews.push_back(view);
    tinygltf::Accessor acc;
    acc.bufferView = int(g.bufferViews.size() - 1);
    acc.componentType = component;
    acc.type = type;
    acc.count = count;
    if (minmax_scalar && count > 0) {
      const float* f = static_cast<const float*>(data);
      acc.minValues = {double(*std::min_element(f, f + count))};
      acc.maxValues = {double(*std::max_element(f, f + count))};
    }
    g.accessors.push_back(acc);
    return int(g.accessors.size() - 1);
  };
  std::vector<float> times(clip.frames());
  for (std::size_t f = 0; f < clip.frames(); ++f) times[f] = float(double(f) / clip.fps);
  int input = append(times.data(), times.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, times.size(), true);
  tinygltf::Animation a;
  a.name = animation_name;
  int matched = 0;
  for (std::size_t j = 0; j < clip.skeleton.size(); ++j) {
    int node = -1;
    for (std::size_t n = 0; n < g.nodes.size(); ++n)
      if (g.nodes[n].name == clip.skeleton.name(j)) node = int(n);
    if (node < 0 || g.nodes[std::size_t(node)].mesh >= 0) continue;  // TRS of a skinned mesh's node has no effect
    ++matched;
    std::vector<float> rot(clip.frames() * 4);
    for (std::size_t f = 0; f < clip.frames(); ++f) {
      glm::quat q = clip.local_rotations(f, j);
      rot[f * 4] = q.x, rot[f * 4 + 1] = q.y, rot[f * 4 + 2] = q.z, rot[f * 4 + 3] = q.w;
    }
    tinygltf::AnimationSampler s;
    s.input = input;
    s.interpolation = "LINEAR";
    s.output = append(rot.data(), rot.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, clip.frames(), false);
    a.samplers.push_back(s);
    tinygltf::AnimationChannel ch;
    ch.sampler = int(a.samplers.size() - 1);
    ch.target_node = node;
    ch.target_path = "rotation";
    a.channels.push_back(ch);
    if (clip.skeleton.parent(j) < 0) {
      std::vector<float> pos(clip.frames() * 3);
      for (std::size_t f = 0; f < clip.frames(); ++f) {
        glm::vec3 p = clip.local_positions(f, j);
        pos[f * 3] = p.x, pos[f * 3 + 1] = p.y, pos[f * 3 + 2] = p.z;
      }
      s.output = append(pos.data(), pos.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, clip.frames(), false);
      a.samplers.push_back(s);
      ch.sampler = int(a.samplers.size() - 1);
      ch.target_path = "translation";
      a.channels.push_back(ch);
    }
  }
  if (matched == 0)
    return core::fail(core::ErrorCode::not_found, "{}: no node is named like a joint of clip '{}'", character_path.string(), clip.name);
  g.animations.push_back(std::move(a));
  // the GLB in memory, then an atomic write: a full disk or a cut run leaves the old file as it
  // was (tinygltf's own file writer wrote in place and reported no write error)
  std::ostringstream glb;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&g, glb, false, true))
    return core::fail(core::ErrorCode::io_error, "{}: cannot encode the GLB", out_path.string());
  return core::write_file_atomic(out_path, glb.str());
}

}  // namespace engine::assets
