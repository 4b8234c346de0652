// make_character: writes the project's default character, assets/characters/humanoid.glb.
// The skeleton is a performer's from the embedded motion library (standard humanoid bone names:
// Hips, Spine, LeftArm, ...), the mesh is built around its T-pose: a six-sided tube per bone,
// thicker for the trunk, boxes for head, hands and feet, each tube skinned to its bone with the far
// ring shared half-and-half with the next bone so elbows and knees bend smoothly. The clip the
// skeleton came from is included as the "walk" animation, and a rest pose as "idle".
//
//   make_character MOTION.bvh OUT.glb

#include <engine/anim/body_map.hpp>
#include <engine/assets/bvh.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/main_guard.hpp>

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

using namespace engine;

namespace {

struct MeshBuild {
  std::vector<glm::vec3> pos, nrm;
  std::vector<glm::u16vec4> joints;
  std::vector<glm::vec4> weights;
  std::vector<std::uint32_t> idx;
};

// A tube from a to b of radius r; ring at a skinned to ja, ring at b blended (ja, jb, mix).
void tube(MeshBuild& m, glm::vec3 a, glm::vec3 b, float ra, float rb, int ja, int jb, float blend) {
  glm::vec3 axis = b - a;
  float len = glm::length(axis);
  if (len < 1e-4f) return;
  axis /= len;
  glm::vec3 ref = std::abs(axis.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
  glm::vec3 u = glm::normalize(glm::cross(axis, ref)), v = glm::cross(axis, u);
  const int sides = 6;
  auto base = std::uint32_t(m.pos.size());
  for (int ring = 0; ring < 2; ++ring) {
    glm::vec3 c = ring == 0 ? a : b;
    float r = ring == 0 ? ra : rb;
    for (int k = 0; k < sides; ++k) {
      float t = 6.2831853f * float(k) / float(sides);
      glm::vec3 n = std::cos(t) * u + std::sin(t) * v;
      m.pos.push_back(c + r * n);
      m.nrm.push_back(n);
      if (ring == 0 || jb < 0) {
        m.joints.push_back({std::uint16_t(ja), 0, 0, 0});
        m.weights.push_back({1, 0, 0, 0});
      } else {
        m.joints.push_back({std::uint16_t(ja), std::uint16_t(jb), 0, 0});
        m.weights.push_back({1 - blend, blend, 0, 0});
      }
    }
  }
  for (int k = 0; k < sides; ++k) {
    std::uint32_t k1 = std::uint32_t((k + 1) % sides);
    std::uint32_t a0 = base + std::uint32_t(k), a1 = base + k1, b0 = base + sides + std::uint32_t(k), b1 = base + sides + k1;
    m.idx.insert(m.idx.end(), {a0, b0, a1, a1, b0, b1});
  }
  // caps
  for (int ring = 0; ring < 2; ++ring) {
    auto centre = std::uint32_t(m.pos.size());
    m.pos.push_back(ring == 0 ? a : b);
    m.nrm.push_back(ring == 0 ? -axis : axis);
    m.joints.push_back(m.joints[base + std::uint32_t(ring * sides)]);
    m.weights.push_back(m.weights[base + std::uint32_t(ring * sides)]);
    for (int k = 0; k < sides; ++k) {
      std::uint32_t r0 = base + std::uint32_t(ring * sides + k), r1 = base + std::uint32_t(ring * sides + (k + 1) % sides);
      if (ring == 0) m.idx.insert(m.idx.end(), {centre, r1, r0});
      else m.idx.insert(m.idx.end(), {centre, r0, r1});
    }
  }
}

template <typename T>
int add_accessor(tinygltf::Model& g, const std::vector<T>& data, int component, int type, int target, bool minmax = false) {
  auto& buf = g.buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buf.size();
  view.byteLength = data.size() * sizeof(T);
  if (target) view.target = target;
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  buf.insert(buf.end(), bytes, bytes + view.byteLength);
  g.bufferViews.push_back(view);
  tinygltf::Accessor acc;
  acc.bufferView = int(g.bufferViews.size() - 1);
  acc.componentType = component;
  acc.type = type;
  acc.count = data.size();
  if (minmax) {
    if constexpr (std::is_same_v<T, glm::vec3>) {
      glm::vec3 lo(1e30f), hi(-1e30f);
      for (const auto& p : data) lo = glm::min(lo, p), hi = glm::max(hi, p);
      acc.minValues = {lo.x, lo.y, lo.z};
      acc.maxValues = {hi.x, hi.y, hi.z};
    } else if constexpr (std::is_same_v<T, float>) {
      auto [lo, hi] = std::minmax_element(data.begin(), data.end());
      acc.minValues = {double(*lo)};
      acc.maxValues = {double(*hi)};
    }
  }
  g.accessors.push_back(acc);
  return int(g.accessors.size() - 1);
}

int run(int argc, char** argv) {
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::printf("usage: make_character MOTION.bvh OUT.glb\n"
                "writes a skinned character built around the first frame's skeleton of MOTION.bvh\n");
    return 0;
  }
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_character MOTION.bvh OUT.glb\n");
    return 2;
  }
  auto clip = assets::bvh_load(argv[1]);
  if (!clip) {
    std::fprintf(stderr, "make_character: error: %s\n", clip.error().message.c_str());
    return 1;
  }
  const auto& s = clip->skeleton;
  const std::size_t n = s.size();
  auto rest = anim::global_positions(s, anim::Pose::rest(s));
  // tube radius by bone (parent -> child), metres
  auto radius = [&](const std::string& parent, const std::string& child) {
    auto has = [](const std::string& x, const char* w) { return x.find(w) != std::string::npos; };
    if (parent == "Hips") return has(child, "Leg") ? 0.08f : 0.12f;
    if (parent == "Spine" || (parent == "Spine1" && child == "Neck")) return 0.12f;
    if (parent == "Spine1") return 0.06f;  // to the shoulders
    if (has(parent, "UpLeg")) return 0.075f;
    if (has(parent, "Leg")) return 0.055f;
    if (has(parent, "Shoulder")) return 0.05f;
    if (has(parent, "ForeArm")) return 0.04f;
    if (has(parent, "Arm")) return 0.045f;
    return 0.045f;
  };
  MeshBuild mesh;
  for (std::size_t j = 0; j < n; ++j) {
    int p = s.parent(j);
    if (p < 0) continue;
    const std::string& pn = s.name(std::size_t(p));
    float r = radius(pn, s.name(j));
    auto kids = s.children(j);
    tube(mesh, rest[std::size_t(p)], rest[j], r, r * 0.9f, p, kids.empty() ? -1 : int(j), 0.5f);
    if (const auto& e = s.end_site(j)) {
      glm::vec3 tip = rest[j] + *e;
      const std::string& jn = s.name(j);
      float er = jn == "Head" ? 0.10f : jn.find("Hand") != std::string::npos ? 0.04f : 0.045f;
      tube(mesh, rest[j], tip, er, er * (jn == "Head" ? 0.8f : 0.7f), int(j), -1, 0.0f);
    }
  }
  // a skeleton with no bone of any length gives no mesh (glTF has no empty accessors), and one
  // whose offsets overflow float gives no usable one
  if (mesh.pos.empty() || mesh.idx.empty()) {
    std::fprintf(stderr, "make_character: error: %s: no bone of any length to build a mesh around (%zu joints)\n", argv[1], n);
    return 1;
  }
  for (std::size_t j = 0; j < n; ++j)
    if (!std::isfinite(rest[j].x) || !std::isfinite(rest[j].y) || !std::isfinite(rest[j].z) || glm::length(rest[j]) > 1e4f) {
      std::fprintf(stderr, "make_character: error: %s: joint '%s' lies %s from the root: offsets out of any body's range\n", argv[1],
                   s.name(j).c_str(), std::isfinite(glm::length(rest[j])) ? "over 10 km" : "at no finite distance");
      return 1;
    }
  for (const auto& p : mesh.pos)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      std::fprintf(stderr, "make_character: error: %s: the mesh has a vertex at no finite position\n", argv[1]);
      return 1;
    }
  tinygltf::Model g;
  g.asset.version = "2.0";
  g.asset.generator = "mosearch make_character";
  g.buffers.resize(1);
  int pos = add_accessor(g, mesh.pos, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  int nrm = add_accessor(g, mesh.nrm, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
  int jts = add_accessor(g, mesh.joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
  int wts = add_accessor(g, mesh.weights, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
  int idx = add_accessor(g, mesh.idx, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  std::vector<glm::mat4> ibm(n);
  for (std::size_t j = 0; j < n; ++j) ibm[j] = glm::translate(glm::mat4(1.0f), -rest[j]);
  int ibm_acc = add_accessor(g, ibm, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, 0);

  tinygltf::Material mat;
  mat.name = "skin";
  mat.pbrMetallicRoughness.baseColorFactor = {0.78, 0.62, 0.50, 1.0};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 0.8;
  g.materials.push_back(mat);
  tinygltf::Primitive prim;
  prim.attributes = {{"POSITION", pos}, {"NORMAL", nrm}, {"JOINTS_0", jts}, {"WEIGHTS_0", wts}};
  prim.indices = idx;
  prim.material = 0;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh gm;
  gm.name = "humanoid";
  gm.primitives.push_back(prim);
  g.meshes.push_back(gm);

  // nodes: the skeleton (node j = joint j), then the mesh node
  for (std::size_t j = 0; j < n; ++j) {
    tinygltf::Node nd;
    nd.name = s.name(j);
    glm::vec3 o = s.offsets()[j];
    nd.translation = {o.x, o.y, o.z};
    for (int c : s.children(j)) nd.children.push_back(c);
    g.nodes.push_back(nd);
  }
  tinygltf::Node mesh_node;
  mesh_node.name = "humanoid_mesh";
  mesh_node.mesh = 0;
  mesh_node.skin = 0;
  g.nodes.push_back(mesh_node);
  tinygltf::Skin skin;
  skin.name = "humanoid_skin";
  for (std::size_t j = 0; j < n; ++j) skin.joints.push_back(int(j));
  skin.skeleton = 0;
  skin.inverseBindMatrices = ibm_acc;
  g.skins.push_back(skin);
  tinygltf::Scene scene;
  scene.nodes = {0, int(n)};
  g.scenes.push_back(scene);
  g.defaultScene = 0;

  // animations: the walk clip (root translation + every joint's rotation), and a one-key idle
  auto add_anim = [&](const std::string& name, const anim::Clip& c, std::size_t frames) {
    tinygltf::Animation a;
    a.name = name;
    std::vector<float> times(frames);
    for (std::size_t f = 0; f < frames; ++f) times[f] = float(double(f) / c.fps);
    int in = add_accessor(g, times, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, 0, true);
    std::vector<glm::vec3> root(frames);
    for (std::size_t f = 0; f < frames; ++f) root[f] = c.local_positions(f, 0);
    tinygltf::AnimationSampler sm;
    sm.input = in;
    sm.output = add_accessor(g, root, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 0);
    sm.interpolation = "LINEAR";
    a.samplers.push_back(sm);
    tinygltf::AnimationChannel ch;
    ch.sampler = 0;
    ch.target_node = 0;
    ch.target_path = "translation";
    a.channels.push_back(ch);
    for (std::size_t j = 0; j < n; ++j) {
      std::vector<glm::vec4> rot(frames);
      for (std::size_t f = 0; f < frames; ++f) {
        glm::quat q = c.local_rotations(f, j);
        rot[f] = {q.x, q.y, q.z, q.w};  // glTF order
      }
      sm.output = add_accessor(g, rot, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, 0);
      a.samplers.push_back(sm);
      ch.sampler = int(a.samplers.size() - 1);
      ch.target_node = int(j);
      ch.target_path = "rotation";
      a.channels.push_back(ch);
    }
    g.animations.push_back(a);
  };
  add_anim("walk", *clip, clip->frames());
  anim::Clip idle = anim::clip_slice(*clip, 0, 1);
  idle.set_pose(0, anim::Pose::rest(s));
  idle.local_positions(0, 0) = clip->local_positions(0, 0);
  add_anim("idle", idle, 1);

  // GLB bytes in memory, then an atomic write (a full disk leaves the old file, never half a new one)
  std::filesystem::path out = argv[2];
  if (auto st = engine::core::refuse_output_over_input(out, std::vector<std::filesystem::path>{argv[1]}); !st) {
    std::fprintf(stderr, "make_character: error: %s\n", st.error().message.c_str());
    return 1;
  }
  std::ostringstream glb;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&g, glb, false, true)) {
    std::fprintf(stderr, "make_character: error: %s: cannot encode the GLB\n", out.c_str());
    return 1;
  }
  if (auto st = engine::core::write_file_atomic(out, glb.str()); !st) {
    std::fprintf(stderr, "make_character: error: %s\n", st.error().message.c_str());
    return 1;
  }
  std::printf("wrote %s: %zu joints, %zu vertices, %zu triangles, 2 animations\n", out.c_str(), n, mesh.pos.size(), mesh.idx.size() / 3);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return engine::core::guarded_main("make_character", [&] { return run(argc, argv); });
}
