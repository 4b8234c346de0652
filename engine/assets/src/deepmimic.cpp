#include <engine/assets/limits.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/assets/text.hpp>
#include <engine/core/fs.hpp>

#include "json_depth.hpp"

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

core::Result<nlohmann::json> parse_json(std::string_view text, const std::string& name) {
  if (auto line = detail::json_too_deep(text, kMaxJsonDepth))
    return core::fail(core::ErrorCode::parse_error, "{}:{}: JSON nested more than {} deep", name, *line, kMaxJsonDepth);
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return core::fail(core::ErrorCode::parse_error, "{}: not valid JSON", name);
  return j;
}

core::Result<std::vector<DmJoint>> parse_character(std::string_view text, const std::string& name) {
  auto parsed = parse_json(text, name);
  if (!parsed) return core::unexpected(parsed.error());
  const nlohmann::json& j = *parsed;
  if (!j.is_object() || !j.contains("Skeleton") || !j["Skeleton"].is_object() || !j["Skeleton"].contains("Joints") ||
      !j["Skeleton"]["Joints"].is_array())
    return core::fail(core::ErrorCode::parse_error, "{}: missing Skeleton.Joints", name);
  const auto& list = j["Skeleton"]["Joints"];
  if (list.size() > kMaxJoints)
    return core::fail(core::ErrorCode::parse_error, "{}: Skeleton.Joints has {} joints (at most {})", name, list.size(), kMaxJoints);
  std::vector<DmJoint> out;
  std::size_t i = 0;
  for (const auto& jj : list) {
    DmJoint d;
    try {
      d.name = name_sanitize(jj.at("Name").get<std::string>());
      const auto& parent = jj.at("Parent");
      // an index, -1 for the root (get<int> of 1e30 or 3.5 would be a silent, undefined cast)
      if (!parent.is_number_integer() || parent.get<std::int64_t>() < -1 || parent.get<std::int64_t>() >= std::int64_t(list.size()))
        return core::fail(core::ErrorCode::parse_error, "{}: Skeleton.Joints[{}].Parent must be -1 or a joint index, found {}",
                          name, i, excerpt(parent.dump()));
      if (parent.get<std::int64_t>() >= std::int64_t(i))
        return core::fail(core::ErrorCode::parse_error, "{}: Skeleton.Joints[{}].Parent {} is not an earlier joint", name, i,
                          parent.get<std::int64_t>());
      d.parent = parent.get<int>();
      for (int k = 0; k < 3; ++k) {
        const auto& a = jj.at(std::string("Attach") + "XYZ"[k]);
        if (!a.is_number() || !std::isfinite(a.get<double>()) || std::abs(a.get<double>()) > 1e6)
          return core::fail(core::ErrorCode::parse_error, "{}: Skeleton.Joints[{}].Attach{} must be a number of at most 1e6, found {}",
                            name, i, "XYZ"[k], excerpt(a.dump()));
        d.attach[k] = float(a.get<double>());
      }
      d.type = jj.value("Type", "spherical");
    } catch (const nlohmann::json::exception& e) {
      return core::fail(core::ErrorCode::parse_error, "{}: Skeleton.Joints[{}]: {}", name, i, excerpt(e.what(), 200));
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
      if (std::error_code ec; std::filesystem::exists(cand, ec)) {
        char_path = cand;
        break;
      }
    if (char_path.empty())
      return core::fail(core::ErrorCode::not_found,
                        "{}: DeepMimic character file not found (looked for ../characters/humanoid3d.txt and "
                        "./humanoid3d.txt beside it; name it with --character FILE, or put it in one of those places)",
                        path.string());
  }
  auto character = core::read_file(char_path);
  if (!character) return core::unexpected(character.error());
  auto text = core::read_file(path);
  if (!text) return core::unexpected(text.error());
  auto clip = deepmimic_parse(*text, path.string(), *character, char_path.string(), options.fps);
  if (clip) clip->name = path.stem().string();
  return clip;
}

core::Result<anim::Clip> deepmimic_parse(std::string_view motion_text, const std::string& motion_name,
                                         std::string_view character_text, const std::string& character_name, double fps) {
  if (!(fps >= kMinFrameRate && fps <= kMaxFrameRate))
    return core::fail(core::ErrorCode::invalid_argument, "{}: fps {} is outside [{}, {}]", motion_name, fps, kMinFrameRate,
                      kMaxFrameRate);
  auto joints = parse_character(character_text, character_name);
  if (!joints) return core::unexpected(joints.error());
  auto parsed = parse_json(motion_text, motion_name);
  if (!parsed) return core::unexpected(parsed.error());
  nlohmann::json& j = *parsed;
  const auto path = std::filesystem::path(motion_name);
  if (!j.is_object() || !j.contains("Frames") || !j["Frames"].is_array() || j["Frames"].empty())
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
  if (!skeleton) return core::fail(core::ErrorCode::parse_error, "{}: {}", character_name, excerpt(skeleton.error().message, 300));
  std::vector<int> index;
  std::vector<bool> hinge;
  std::size_t expect = 1 + 3 + 4;
  for (const char* name : layout) {
    int i = skeleton->find(name);
    if (i < 0) return core::fail(core::ErrorCode::not_found, "{}: character has no joint '{}'", character_name, name);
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
      if (!x.is_number() || !std::isfinite(x.get<double>()) || std::abs(x.get<double>()) > 1e6)
        return core::fail(core::ErrorCode::parse_error, "{}: Frames[{}]: a value is not a number of at most 1e6: {}",
                          path.string(), fi, excerpt(x.dump()));
      v.push_back(x.get<double>());
    }
    if (v[0] < 0.0) return core::fail(core::ErrorCode::parse_error, "{}: Frames[{}]: negative duration", path.string(), fi);
    if (t + v[0] > kMaxClipDurationS)
      return core::fail(core::ErrorCode::parse_error, "{}: Frames[{}]: the keyframes last over {} s", path.string(), fi,
                        kMaxClipDurationS);
    anim::Pose p = anim::Pose::rest(*skeleton);
    p.local_positions[0] = glm::vec3(float(v[1]), float(v[2]), float(v[3]));
    auto quat_at = [&](std::size_t k) {
      glm::quat q{float(v[k]), float(v[k + 1]), float(v[k + 2]), float(v[k + 3])};  // w, x, y, z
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
  clip.fps = fps;
  double duration = key_times.back();
  if (!(duration > 0.0))
    return core::fail(core::ErrorCode::parse_error, "{}: the motion takes no time (every keyframe lies at 0 s: one frame, or durations of 0)", path.string());
  std::size_t frames = std::size_t(std::floor(duration * fps + 1e-6)) + 1;
  if (frames > kMaxClipJointFrames / clip.skeleton.size())
    return core::fail(core::ErrorCode::parse_error, "{}: {:.1f} s at {} fps of {} joints is more than the {} joint-frames a clip may have",
                      path.string(), duration, fps, clip.skeleton.size(), kMaxClipJointFrames);
  clip.resize(frames);
  std::size_t seg = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    double tf = double(f) / fps;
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
