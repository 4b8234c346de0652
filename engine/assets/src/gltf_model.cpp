#include <engine/assets/gltf_model.hpp>
#include <engine/assets/limits.hpp>
#include <engine/assets/text.hpp>
#include <engine/core/log.hpp>

#include "gltf_accessor.hpp"
#include "gltf_read.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace engine::assets {
namespace {

using core::ErrorCode;
using core::fail;

template <typename T>
core::Result<std::vector<T>> read_vec(const tinygltf::Model& m, int accessor, int comps, const std::string& file,
                                      const std::string& what) {
  auto data = detail::gltf_read_floats(m, accessor, file);
  if (!data) return core::unexpected(data.error());
  if (detail::gltf_components(m.accessors[std::size_t(accessor)].type) != comps)
    return fail(ErrorCode::parse_error, "{}: {} accessor {} has {} components, expected {}", file, what, accessor,
                detail::gltf_components(m.accessors[std::size_t(accessor)].type), comps);
  std::vector<T> out(data->size() / std::size_t(comps));
  for (std::size_t i = 0; i < out.size(); ++i)
    for (int c = 0; c < comps; ++c) {
      float v = (*data)[i * std::size_t(comps) + std::size_t(c)];
      if (!std::isfinite(v)) return fail(ErrorCode::parse_error, "{}: {} accessor {} holds a non-finite value", file, what, accessor);
      out[i][c] = v;
    }
  return out;
}

}  // namespace

namespace {

core::Result<ModelData> model_data(const tinygltf::Model& g, const std::string& file) {
  ModelData out;
  out.name = std::filesystem::path(file).stem().string();

  // Nodes in an order where parents come first.
  const std::size_t n = g.nodes.size();
  std::vector<int> parent(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    for (int c : g.nodes[i].children) {
      if (c < 0 || std::size_t(c) >= n) return fail(ErrorCode::parse_error, "{}: nodes[{}].children has {}", file, i, c);
      if (parent[std::size_t(c)] >= 0) return fail(ErrorCode::parse_error, "{}: node {} has two parents", file, c);
      parent[std::size_t(c)] = int(i);
    }
  // Depth first from every root with an explicit stack (children in their listed order): no
  // recursion, so a chain of a million nodes is fine. Each node has at most one parent, so the
  // nodes no root reaches lie on a cycle.
  std::vector<int> order, remap(n, -1), stack;
  for (std::size_t i = 0; i < n; ++i) {
    if (parent[i] >= 0) continue;
    stack.push_back(int(i));
    while (!stack.empty()) {
      const int node = stack.back();
      stack.pop_back();
      remap[std::size_t(node)] = int(order.size());
      order.push_back(node);
      const auto& children = g.nodes[std::size_t(node)].children;
      for (auto c = children.rbegin(); c != children.rend(); ++c) stack.push_back(*c);
    }
  }
  if (order.size() != n) return fail(ErrorCode::parse_error, "{}: node hierarchy has a cycle", file);
  for (int old : order) {
    const auto& gn = g.nodes[std::size_t(old)];
    ModelNode nd;
    nd.name = gn.name.empty() ? "node" + std::to_string(old) : name_sanitize(gn.name);
    nd.parent = parent[std::size_t(old)] >= 0 ? remap[std::size_t(parent[std::size_t(old)])] : -1;
    // a double outside float's range becomes a float by undefined behaviour: checked as doubles first
    auto floats_ok = [](const std::vector<double>& v) {
      return std::all_of(v.begin(), v.end(), [](double d) { return std::isfinite(d) && std::abs(d) <= double(FLT_MAX); });
    };
    if (!floats_ok(gn.matrix) || !floats_ok(gn.translation) || !floats_ok(gn.rotation) || !floats_ok(gn.scale))
      return fail(ErrorCode::parse_error, "{}: nodes[{}]: a transform value is not a finite float", file, old);
    if (gn.matrix.size() == 16) {
      glm::mat4 m;
      for (int k = 0; k < 16; ++k) m[k / 4][k % 4] = float(gn.matrix[std::size_t(k)]);
      nd.translation = glm::vec3(m[3]);
      for (int k = 0; k < 3; ++k) nd.scale[k] = glm::length(glm::vec3(m[k]));
      nd.rotation = glm::quat_cast(glm::mat3(glm::vec3(m[0]) / nd.scale.x, glm::vec3(m[1]) / nd.scale.y,
                                             glm::vec3(m[2]) / nd.scale.z));
    } else {
      if (gn.translation.size() == 3) nd.translation = {float(gn.translation[0]), float(gn.translation[1]), float(gn.translation[2])};
      if (gn.rotation.size() == 4)
        nd.rotation = glm::normalize(glm::quat(float(gn.rotation[3]), float(gn.rotation[0]), float(gn.rotation[1]), float(gn.rotation[2])));
      if (gn.scale.size() == 3) nd.scale = {float(gn.scale[0]), float(gn.scale[1]), float(gn.scale[2])};
    }
    if (gn.mesh < -1 || gn.mesh >= int(g.meshes.size()) || gn.skin < -1 || gn.skin >= int(g.skins.size()))
      return fail(ErrorCode::parse_error, "{}: nodes[{}] references a missing mesh or skin", file, old);
    nd.mesh = gn.mesh;
    nd.skin = gn.skin;
    out.nodes.push_back(nd);
  }

  // Textures (decoded by tinygltf's stb) to RGBA8.
  for (std::size_t t = 0; t < g.textures.size(); ++t) {
    ModelTexture tex;
    int src = g.textures[t].source;
    if (src >= 0 && std::size_t(src) < g.images.size()) {
      const auto& im = g.images[std::size_t(src)];
      const std::size_t pixels = im.width > 0 && im.height > 0 ? std::size_t(im.width) * std::size_t(im.height) : 0;
      if (pixels > 0 && pixels <= kMaxTexturePixels && im.bits == 8 && im.component >= 1 && im.component <= 4 &&
          im.image.size() >= pixels * std::size_t(im.component)) {
        tex.width = im.width, tex.height = im.height;
        tex.rgba.resize(std::size_t(im.width) * std::size_t(im.height) * 4);
        for (std::size_t p = 0; p < std::size_t(im.width) * std::size_t(im.height); ++p)
          for (int c = 0; c < 4; ++c)
            tex.rgba[p * 4 + std::size_t(c)] = c < im.component ? im.image[p * std::size_t(im.component) + std::size_t(c)]
                                               : (c == 3 ? 255 : im.image[p * std::size_t(im.component)]);
      }
    }
    if (tex.rgba.empty()) core::log_warn("{}: textures[{}] could not be decoded; drawn untextured", file, t);
    out.textures.push_back(std::move(tex));
  }
  for (const auto& gm : g.materials) {
    ModelMaterial mat;
    const auto& f = gm.pbrMetallicRoughness.baseColorFactor;
    if (f.size() == 4) mat.base_color = {float(f[0]), float(f[1]), float(f[2]), float(f[3])};
    int ti = gm.pbrMetallicRoughness.baseColorTexture.index;
    if (ti >= 0 && std::size_t(ti) < out.textures.size() && !out.textures[std::size_t(ti)].rgba.empty()) mat.texture = ti;
    out.materials.push_back(mat);
  }

  for (std::size_t mi = 0; mi < g.meshes.size(); ++mi) {
    ModelMesh mesh;
    mesh.name = name_sanitize(g.meshes[mi].name);
    for (std::size_t pi = 0; pi < g.meshes[mi].primitives.size(); ++pi) {
      const auto& gp = g.meshes[mi].primitives[pi];
      const std::string where = fmt::format("meshes[{}].primitives[{}]", mi, pi);
      if (gp.mode != TINYGLTF_MODE_TRIANGLES && gp.mode != -1) {
        core::log_warn("{}: {} is not a triangle list; skipped", file, where);
        continue;
      }
      auto attr = [&](const char* name) {
        auto it = gp.attributes.find(name);
        return it == gp.attributes.end() ? -1 : it->second;
      };
      ModelPrimitive prim;
      if (attr("POSITION") < 0) return fail(ErrorCode::parse_error, "{}: {} has no POSITION", file, where);
      auto pos = read_vec<glm::vec3>(g, attr("POSITION"), 3, file, where + ".POSITION");
      if (!pos) return core::unexpected(pos.error());
      prim.positions = std::move(*pos);
      const std::size_t nv = prim.positions.size();
      if (attr("NORMAL") >= 0) {
        auto nrm = read_vec<glm::vec3>(g, attr("NORMAL"), 3, file, where + ".NORMAL");
        if (!nrm) return core::unexpected(nrm.error());
        prim.normals = std::move(*nrm);
      }
      if (attr("TEXCOORD_0") >= 0) {
        auto uv = read_vec<glm::vec2>(g, attr("TEXCOORD_0"), 2, file, where + ".TEXCOORD_0");
        if (!uv) return core::unexpected(uv.error());
        prim.uvs = std::move(*uv);
      }
      if (attr("JOINTS_0") >= 0 && attr("WEIGHTS_0") >= 0) {
        auto j = detail::gltf_read_uints(g, attr("JOINTS_0"), file);
        if (!j) return core::unexpected(j.error());
        for (auto v : *j)
          if (v > 0xFFFF) return fail(ErrorCode::parse_error, "{}: {}.JOINTS_0 holds joint {} (more than 65535)", file, where, v);
        auto w = read_vec<glm::vec4>(g, attr("WEIGHTS_0"), 4, file, where + ".WEIGHTS_0");
        if (!w) return core::unexpected(w.error());
        if (j->size() != nv * 4 || w->size() != nv)
          return fail(ErrorCode::parse_error, "{}: {} JOINTS_0/WEIGHTS_0 count differs from POSITION", file, where);
        prim.joints.resize(nv);
        for (std::size_t v = 0; v < nv; ++v)
          for (int c = 0; c < 4; ++c) prim.joints[v][c] = std::uint16_t((*j)[v * 4 + std::size_t(c)]);
        prim.weights = std::move(*w);
        for (auto& wt : prim.weights) {
          float s = wt.x + wt.y + wt.z + wt.w;
          wt = s > 1e-6f ? wt / s : glm::vec4(1, 0, 0, 0);
        }
      }
      if (gp.indices >= 0) {
        auto idx = detail::gltf_read_uints(g, gp.indices, file);
        if (!idx) return core::unexpected(idx.error());
        prim.indices = std::move(*idx);
      } else {
        prim.indices.resize(nv);
        for (std::size_t v = 0; v < nv; ++v) prim.indices[v] = std::uint32_t(v);
      }
      if (prim.indices.size() % 3 != 0) return fail(ErrorCode::parse_error, "{}: {} index count is not a multiple of 3", file, where);
      for (auto i : prim.indices)
        if (i >= nv) return fail(ErrorCode::parse_error, "{}: {} index {} out of range ({} vertices)", file, where, i, nv);
      if (prim.normals.size() != nv) {  // flat-ish normals from faces when absent
        prim.normals.assign(nv, glm::vec3(0.0f));
        for (std::size_t t = 0; t + 2 < prim.indices.size(); t += 3) {
          auto a = prim.indices[t], b = prim.indices[t + 1], c = prim.indices[t + 2];
          glm::vec3 fn = glm::cross(prim.positions[b] - prim.positions[a], prim.positions[c] - prim.positions[a]);
          prim.normals[a] += fn, prim.normals[b] += fn, prim.normals[c] += fn;
        }
        for (auto& nn : prim.normals) nn = glm::length(nn) > 0 ? glm::normalize(nn) : glm::vec3(0, 1, 0);
      }
      if (prim.uvs.size() != nv) prim.uvs.assign(nv, glm::vec2(0.0f));
      prim.material = gp.material >= 0 && std::size_t(gp.material) < out.materials.size() ? gp.material : -1;
      mesh.primitives.push_back(std::move(prim));
    }
    out.meshes.push_back(std::move(mesh));
  }

  for (std::size_t si = 0; si < g.skins.size(); ++si) {
    const auto& gs = g.skins[si];
    ModelSkin skin;
    for (int j : gs.joints) {
      if (j < 0 || std::size_t(j) >= n) return fail(ErrorCode::parse_error, "{}: skins[{}].joints has node {}", file, si, j);
      skin.joints.push_back(remap[std::size_t(j)]);
    }
    if (gs.inverseBindMatrices >= 0) {
      auto m = detail::gltf_read_floats(g, gs.inverseBindMatrices, file);
      if (!m) return core::unexpected(m.error());
      if (m->size() != skin.joints.size() * 16)
        return fail(ErrorCode::parse_error, "{}: skins[{}].inverseBindMatrices has {} matrices for {} joints", file, si,
                    m->size() / 16, skin.joints.size());
      for (std::size_t k = 0; k < skin.joints.size(); ++k) skin.inverse_bind.push_back(glm::make_mat4(m->data() + 16 * k));
    } else {
      skin.inverse_bind.assign(skin.joints.size(), glm::mat4(1.0f));
    }
    out.skins.push_back(std::move(skin));
  }
  // joint indices must fit the skin used by each node, and a skinned mesh needs a skin
  for (const auto& nd : out.nodes) {
    if (nd.mesh < 0) continue;
    if (nd.skin < 0) {
      for (const auto& prim : out.meshes[std::size_t(nd.mesh)].primitives)
        if (!prim.joints.empty())
          return fail(ErrorCode::parse_error, "{}: node '{}' draws skinned mesh {} without a skin", file, excerpt(nd.name), nd.mesh);
      continue;
    }
    const auto joints = out.skins[std::size_t(nd.skin)].joints.size();
    for (const auto& prim : out.meshes[std::size_t(nd.mesh)].primitives)
      for (const auto& j : prim.joints)
        for (int c = 0; c < 4; ++c)
          if (j[c] >= joints)
            return fail(ErrorCode::parse_error, "{}: mesh of node '{}' uses joint {} of a {}-joint skin", file, excerpt(nd.name),
                        j[c], joints);
  }

  std::size_t values_read = 0;
  for (std::size_t ai = 0; ai < g.animations.size(); ++ai) {
    const auto& ga = g.animations[ai];
    ModelAnimation anim;
    anim.name = ga.name.empty() ? "animation" + std::to_string(ai) : name_sanitize(ga.name);
    for (std::size_t ci = 0; ci < ga.channels.size(); ++ci) {
      const auto& ch = ga.channels[ci];
      ModelChannel mc;
      if (ch.target_path == "translation") mc.path = ModelChannel::Path::translation;
      else if (ch.target_path == "rotation") mc.path = ModelChannel::Path::rotation;
      else if (ch.target_path == "scale") mc.path = ModelChannel::Path::scale;
      else continue;  // morph weights: not drawn
      if (ch.target_node < 0 || std::size_t(ch.target_node) >= n || ch.sampler < 0 || std::size_t(ch.sampler) >= ga.samplers.size())
        return fail(ErrorCode::parse_error, "{}: animations[{}].channels[{}] has a bad node or sampler", file, ai, ci);
      mc.node = remap[std::size_t(ch.target_node)];
      const auto& s = ga.samplers[std::size_t(ch.sampler)];
      mc.interp = s.interpolation == "STEP" ? ModelChannel::Interp::step
                  : s.interpolation == "CUBICSPLINE" ? ModelChannel::Interp::cubic : ModelChannel::Interp::linear;
      auto times = detail::gltf_read_floats(g, s.input, file);
      auto values = detail::gltf_read_floats(g, s.output, file);
      if (!times) return core::unexpected(times.error());
      if (!values) return core::unexpected(values.error());
      values_read += times->size() + values->size();
      if (values_read > kMaxAnimationValues)
        return fail(ErrorCode::parse_error, "{}: animations[{}].channels[{}]: the channels read more than {} values", file, ai, ci,
                    kMaxAnimationValues);
      mc.times = std::move(*times);
      mc.values = std::move(*values);
      std::size_t comps = mc.path == ModelChannel::Path::rotation ? 4 : 3;
      std::size_t per = comps * (mc.interp == ModelChannel::Interp::cubic ? 3 : 1);
      if (mc.times.empty() || mc.values.size() != mc.times.size() * per)
        return fail(ErrorCode::parse_error, "{}: animations[{}].samplers[{}]: {} keys, {} values", file, ai, ch.sampler,
                    mc.times.size(), mc.values.size());
      for (float v : mc.times)
        if (!std::isfinite(v))
          return fail(ErrorCode::parse_error, "{}: animations[{}].samplers[{}]: a key time is not finite", file, ai, ch.sampler);
      for (float v : mc.values)
        if (!std::isfinite(v))
          return fail(ErrorCode::parse_error, "{}: animations[{}].samplers[{}]: a value is not finite", file, ai, ch.sampler);
      for (std::size_t k = 1; k < mc.times.size(); ++k)
        if (!(mc.times[k] >= mc.times[k - 1]))
          return fail(ErrorCode::parse_error, "{}: animations[{}].samplers[{}]: key times decrease", file, ai, ch.sampler);
      ENGINE_TRY_STATUS(
          detail::gltf_check_key_times(g, s.input, mc.times, file, fmt::format("animations[{}].samplers[{}]", ai, ch.sampler)));
      anim.duration_s = std::max(anim.duration_s, mc.times.back());
      anim.channels.push_back(std::move(mc));
    }
    out.animations.push_back(std::move(anim));
  }
  return out;
}

}  // namespace

core::Result<ModelData> gltf_parse_model(std::string_view bytes, const std::string& file_name,
                                         const std::filesystem::path& base_dir) {
  auto model = detail::gltf_read_bytes(bytes, file_name, base_dir);
  if (!model) return core::unexpected(model.error());
  return model_data(*model, file_name);
}

core::Result<ModelData> gltf_load_model(const std::filesystem::path& path) {
  auto model = detail::gltf_read_file(path);
  if (!model) return core::unexpected(model.error());
  return model_data(*model, path.string());
}

namespace {
std::vector<float> sample(const ModelChannel& ch, float t, std::size_t comps) {
  const auto& ts = ch.times;
  const bool cubic = ch.interp == ModelChannel::Interp::cubic;
  auto val = [&](std::size_t k, std::size_t part) {
    std::size_t base = cubic ? (k * 3 + part) * comps : k * comps;
    return std::vector<float>(ch.values.begin() + long(base), ch.values.begin() + long(base + comps));
  };
  if (t <= ts.front()) return val(0, 1);
  if (t >= ts.back()) return val(ts.size() - 1, 1);
  std::size_t k1 = std::size_t(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin()), k0 = k1 - 1;
  float dt = ts[k1] - ts[k0], a = dt > 0 ? (t - ts[k0]) / dt : 0.0f;
  if (ch.interp == ModelChannel::Interp::step) return val(k0, 1);
  std::vector<float> out(comps);
  if (cubic) {
    float a2 = a * a, a3 = a2 * a;
    auto p0 = val(k0, 1), m0 = val(k0, 2), p1 = val(k1, 1), m1 = val(k1, 0);
    for (std::size_t c = 0; c < comps; ++c)
      out[c] = (2 * a3 - 3 * a2 + 1) * p0[c] + (a3 - 2 * a2 + a) * dt * m0[c] + (-2 * a3 + 3 * a2) * p1[c] + (a3 - a2) * dt * m1[c];
    return out;
  }
  auto v0 = val(k0, 1), v1 = val(k1, 1);
  if (comps == 4) {
    glm::quat q0(v0[3], v0[0], v0[1], v0[2]), q1(v1[3], v1[0], v1[1], v1[2]);
    if (glm::dot(q0, q1) < 0) q1 = -q1;
    glm::quat q = glm::slerp(q0, q1, a);
    return {q.x, q.y, q.z, q.w};
  }
  for (std::size_t c = 0; c < comps; ++c) out[c] = v0[c] + a * (v1[c] - v0[c]);
  return out;
}
}  // namespace

std::vector<ModelNode> model_pose(const ModelData& model, int animation, float t_s) {
  std::vector<ModelNode> nodes = model.nodes;
  if (animation < 0 || std::size_t(animation) >= model.animations.size()) return nodes;
  const auto& anim = model.animations[std::size_t(animation)];
  float t = std::clamp(t_s, 0.0f, anim.duration_s);
  for (const auto& ch : anim.channels) {
    auto& nd = nodes[std::size_t(ch.node)];
    if (ch.path == ModelChannel::Path::rotation) {
      auto v = sample(ch, t, 4);
      nd.rotation = glm::normalize(glm::quat(v[3], v[0], v[1], v[2]));
    } else {
      auto v = sample(ch, t, 3);
      (ch.path == ModelChannel::Path::translation ? nd.translation : nd.scale) = glm::vec3(v[0], v[1], v[2]);
    }
  }
  return nodes;
}

std::vector<glm::mat4> model_node_globals(std::span<const ModelNode> nodes) {
  std::vector<glm::mat4> g(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const auto& nd = nodes[i];
    glm::mat4 local = glm::translate(glm::mat4(1.0f), nd.translation) * glm::mat4_cast(nd.rotation) *
                      glm::scale(glm::mat4(1.0f), nd.scale);
    g[i] = nd.parent >= 0 ? g[std::size_t(nd.parent)] * local : local;
  }
  return g;
}

void model_skin_palette(std::vector<glm::mat4>& out, const ModelData& model, int skin, std::span<const glm::mat4> globals) {
  const auto& s = model.skins[std::size_t(skin)];
  for (std::size_t j = 0; j < s.joints.size(); ++j) out.push_back(globals[std::size_t(s.joints[j])] * s.inverse_bind[j]);
}

int model_find_animation(const ModelData& model, std::string_view name) {
  for (std::size_t i = 0; i < model.animations.size(); ++i)
    if (model.animations[i].name == name) return int(i);
  return -1;
}

std::vector<glm::vec3> model_skin_positions(const ModelPrimitive& prim, std::span<const glm::mat4> palette,
                                            const glm::mat4& node_global) {
  std::vector<glm::vec3> out(prim.positions.size());
  for (std::size_t v = 0; v < prim.positions.size(); ++v) {
    glm::mat4 m = node_global;
    if (!prim.joints.empty()) {
      const auto& j = prim.joints[v];
      const auto& w = prim.weights[v];
      m = w.x * palette[j.x] + w.y * palette[j.y] + w.z * palette[j.z] + w.w * palette[j.w];
    }
    out[v] = glm::vec3(m * glm::vec4(prim.positions[v], 1.0f));
  }
  return out;
}

void model_bounds(const ModelData& model, std::span<const glm::mat4> globals, glm::vec3& lo, glm::vec3& hi) {
  lo = glm::vec3(1e30f), hi = glm::vec3(-1e30f);
  for (std::size_t i = 0; i < model.nodes.size(); ++i) {
    const auto& nd = model.nodes[i];
    if (nd.mesh < 0) continue;
    std::vector<glm::mat4> palette;
    if (nd.skin >= 0) model_skin_palette(palette, model, nd.skin, globals);
    for (const auto& prim : model.meshes[std::size_t(nd.mesh)].primitives)
      for (const auto& p : model_skin_positions(prim, palette, globals[i])) lo = glm::min(lo, p), hi = glm::max(hi, p);
  }
  if (lo.x > hi.x) lo = glm::vec3(-1), hi = glm::vec3(1);
}

}  // namespace engine::assets
