#include <engine/assets/motion_import.hpp>
#include <engine/core/fs.hpp>

#include <nlohmann/json.hpp>

#include <cmath>

namespace engine::assets {
namespace {

struct DmJoint {
  std::string name;
  int parent = -1;
  glm::vec3 attach{0.0f};
  std::string type;
};

core::Result<std::vector<DmJoint>> load_character(const std::filesystem::path& path) {
  auto text = core::read_file(path);
  if (!text) return core::unexpected(text.error());
  nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
  if (j.is_discarded()) return core::fail(core::ErrorCode::parse_error, "{}: not valid JSON", path.string());
  if (!j.contains("Skeleton") || !j["Skeleton"].contains("Joints") || !j["Skeleton"]["Joints"].is_array())
    return core::fail(core::ErrorCode::parse_error, "{}: missing Skeleton.Joints", path.string());
  std::vector<DmJoint> out;
  std::size_t i = 0;
  for (const auto& jj : j["Skeleton"]["Joints"]) {
    DmJoint d;
    try {
      d.name = jj.at("Name").get<std::string>();
      d.parent = jj.at("Parent").get<int>();
      d.attach = {jj.at("AttachX").get<float>(), jj.at("AttachY").get<float>(), jj.at("AttachZ").get<float>()};
      d.type = jj.value("Type", "spherical");
    } catch (const nlohmann::json::exception& e) {
      return core::fail(core::ErrorCode::parse_error, "{}: Skeleton.Joints[{}]: {}", path.string(), i, e.what());
    }
    out.push_back(d);
    ++i;
  }
  return out;
}

}  // namespace

core::Result<anim::Clip> deepmimic_load(const std::filesystem::path& path, const DeepMimicOptions& options) {
  auto char_path = options.character;
  if (char_path.empty()) {
    for (auto cand : {path.parent_path() / ".." / "characters" / "humanoid3d.txt", path.parent_path() / "humanoid3d.txt"})
      if (std::filesystem::exists(cand)) {
        char_path = cand;
        break;
      }
    if (char_path.empty())
      return core::fail(core::ErrorCode::not_found,
                        "{}: DeepMimic character file not found (looked for ../characters/humanoid3d.txt and "
                        "./humanoid3d.txt; pass it explicitly)",
                        path.string());
  }
  auto joints = load_character(char_path);
  if (!joints) return core::unexpected(joints.error());

  auto text = core::read_file(path);
  if (!text) return core::unexpected(text.error());
  nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
  if (j.is_discarded()) return core::fail(core::ErrorCode::parse_error, "{}: not valid JSON", path.string());
  if (!j.contains("Frames") || !j["Frames"].is_array() || j["Frames"].empty())
    return core::fail(core::ErrorCode::parse_error, "{}: missing or empty 'Frames' array", path.string());

  // Motion layout after duration, root pos, root rot: these joints in this order.
  const char* layout[] = {"chest",          "neck",       "right_hip",    "right_knee",    "right_ankle", "right_shoulder",
                          "right_elbow",    "left_hip",   "left_knee",    "left_ankle",    "left_shoulder", "left_elbow"};
  anim::SkeletonDesc desc;
  for (const auto& d : *joints) {
    desc.names.push_back(d.name);
    desc.parents.push_back(d.parent);
    desc.offsets.push_back(d.attach);
  }
  auto skeleton = anim::Skeleton::create(desc);
  if (!skeleton) return core::fail(core::ErrorCode::parse_error, "{}: {}", char_path.string(), skeleton.error().message);
  std::vector<int> index;
  std::vector<bool> hinge;
  std::size_t expect = 1 + 3 + 4;
  for (const char* name : layout) {
    int i = skeleton->find(name);
    if (i < 0) return core::fail(core::ErrorCode::not_found, "{}: character has no joint '{}'", char_path.string(), name);
    index.push_back(i);
    bool h = (*joints)[std::size_t(i)].type == "revolute";
    hinge.push_back(h);
    expect += h ? 1 : 4;
  }

  // Keyframes with their start times.
  std::vector<double> key_times;
  std::vector<anim::Pose> keys;
  double t = 0.0;
  std::size_t fi = 0;
  for (const auto& fr : j["Frames"]) {
    if (!fr.is_array() || fr.size() != expect)
      return core::fail(core::ErrorCode::parse_error, "{}: Frames[{}]: expected {} numbers, found {}", path.string(), fi,
                        expect, fr.is_array() ? fr.size() : 0);
    std::vector<double> v;
    for (const auto& x : fr) {
      if (!x.is_number() || !std::isfinite(x.get<double>()))
        return core::fail(core::ErrorCode::parse_error, "{}: Frames[{}]: non-numeric or non-finite value", path.string(), fi);
      v.push_back(x.get<double>());
    }
    if (v[0] < 0.0) return core::fail(core::ErrorCode::parse_error, "{}: Frames[{}]: negative duration", path.string(), fi);
    anim::Pose p = anim::Pose::rest(*skeleton);
    p.local_positions[0] = glm::vec3(float(v[1]), float(v[2]), float(v[3]));
    auto quat_at = [&](std::size_t k) {
      glm::quat q(float(v[k]), float(v[k + 1]), float(v[k + 2]), float(v[k + 3]));  // w, x, y, z
      float len = glm::length(q);
      return len > 1e-6f ? q / len : glm::quat(1, 0, 0, 0);
    };
    p.local_rotations[0] = quat_at(4);
    std::size_t k = 8;
    for (std::size_t l = 0; l < index.size(); ++l) {
      if (hinge[l]) {
        p.local_rotations[std::size_t(index[l])] = glm::angleAxis(float(v[k]), glm::vec3(0, 0, 1));
        k += 1;
      } else {
        p.local_rotations[std::size_t(index[l])] = quat_at(k);
        k += 4;
      }
    }
    key_times.push_back(t);
    keys.push_back(std::move(p));
    t += v[0];
    ++fi;
  }
  // Resample the variable-duration keyframes to a fixed rate.
  anim::Clip clip;
  clip.name = path.stem().string();
  clip.skeleton = std::move(*skeleton);
  clip.fps = options.fps;
  double duration = key_times.back();
  std::size_t frames = std::size_t(std::floor(duration * options.fps + 1e-6)) + 1;
  clip.resize(frames);
  std::size_t seg = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    double tf = double(f) / options.fps;
    while (seg + 1 < key_times.size() && key_times[seg + 1] <= tf) ++seg;
    if (seg + 1 >= key_times.size()) {
      clip.set_pose(f, keys.back());
      continue;
    }
    double span = key_times[seg + 1] - key_times[seg];
    float a = span > 0 ? float((tf - key_times[seg]) / span) : 0.0f;
    clip.set_pose(f, anim::pose_lerp(keys[seg], keys[seg + 1], a));
  }
  return clip;
}

}  // namespace engine::assets
