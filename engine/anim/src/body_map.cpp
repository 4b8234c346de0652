#include "body_map_internal.hpp"

#include <engine/anim/body_map.hpp>
#include <engine/core/text.hpp>
#include <engine/core/log.hpp>
#include <engine/core/fs.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <charconv>
#include <optional>
#include <string_view>
#include <vector>

#include <fmt/format.h>

namespace engine::anim {
namespace {

// Lower-case, strip separators and the usual rig prefixes, so "mixamorig:LeftArm",
// "J_Bip_L_UpperArm", "UpperArm_L", "left_shoulder" all compare on their core words.
std::string normalise(std::string_view name) {
  std::string s;
  for (char c : name)
    if (std::isalnum(static_cast<unsigned char>(c))) s += char(std::tolower(static_cast<unsigned char>(c)));
  for (std::string_view prefix : {"mixamorig", "jbip", "bip01", "bip001", "def", "cc_base_"}) {
    if (s.size() > prefix.size() && s.compare(0, prefix.size(), prefix) == 0) {
      s.erase(0, prefix.size());
      break;
    }
  }
  return s;
}

std::vector<std::string> sided(int side, std::initializer_list<std::string_view> bases) {
  std::vector<std::string> out;
  std::string_view word = side < 0 ? "left" : "right";
  std::string_view letter = side < 0 ? "l" : "r";
  for (auto b : bases) {
    std::string base(b);
    for (auto form : {std::string(word) + base, std::string(letter) + base, base + std::string(letter),
                      base + std::string(word)})
      out.push_back(form);
  }
  return out;
}

// Candidate names in priority order. Shoulder: the upper-arm joint (CMU MB and Mixamo call the
// clavicle "LeftShoulder", so "arm" words come first). Foot: the ankle.
std::vector<std::string> candidates(BodyJoint j) {
  using J = BodyJoint;
  auto side_of = [](J x) { return std::string_view(body_joint_name(x)).substr(0, 4) == "left" ? -1 : 1; };
  switch (j) {
    case J::head: return {"head"};
    case J::neck: return {"neck", "lowerneck", "neck1", "neckbase", "upperneck"};
    case J::torso: return {"torso"};
    case J::left_shoulder:
    case J::right_shoulder:
      return sided(side_of(j), {"upperarm", "arm", "shldr", "humerus", "shoulder"});
    case J::left_elbow:
    case J::right_elbow: return sided(side_of(j), {"forearm", "lowerarm", "elbow", "radius"});
    case J::left_hand:
    case J::right_hand: return sided(side_of(j), {"hand", "wrist"});
    case J::left_hip:
    case J::right_hip: return sided(side_of(j), {"upleg", "upperleg", "thigh", "femur", "hip"});
    case J::left_knee:
    case J::right_knee: return sided(side_of(j), {"leg", "lowerleg", "shin", "tibia", "knee", "calf"});
    case J::left_foot:
    case J::right_foot: return sided(side_of(j), {"foot", "ankle"});
  }
  return {};
}

std::vector<glm::vec3> rest_positions(const Skeleton& s) { return global_positions(s, Pose::rest(s)); }

// Map-file text quoted in an error message: printable ASCII as it is, other bytes as \xNN, cut
// after 40 characters (so a binary file gives a short printable line).
std::string quoted(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < 40; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7F) out += char(c);
    else out += fmt::format("\\x{:02x}", c);
  }
  if (text.size() > 40) out += "...";
  return out;
}

std::vector<std::string_view> tokens(std::string_view text) {
  std::vector<std::string_view> out;
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; };
  for (std::size_t i = 0; i < text.size();) {
    while (i < text.size() && space(text[i])) ++i;
    std::size_t start = i;
    while (i < text.size() && !space(text[i])) ++i;
    if (i > start) out.push_back(text.substr(start, i - start));
  }
  return out;
}

// An offset coordinate: the whole token a finite number within 100 m.
std::optional<float> offset_number(std::string_view s) {
  float v = 0.0f;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v) || std::abs(v) > 100.0f) return std::nullopt;
  return v;
}

// By names alone; `missing` gets every body joint left unmapped.
BodyMapping map_by_names(const Skeleton& skeleton, std::vector<std::string>& missing) {
  std::vector<std::string> norm;
  for (const auto& n : skeleton.names()) norm.push_back(normalise(n));
  BodyMapping m;
  for (std::size_t b = 0; b < kBodyJoints; ++b) {
    auto joint = BodyJoint(b);
    if (joint == BodyJoint::torso) continue;
    for (const auto& cand : candidates(joint)) {
      auto it = std::find(norm.begin(), norm.end(), cand);
      if (it != norm.end()) {
        m.sources[b].joint = int(it - norm.begin());
        break;
      }
    }
  }
  auto src = [&](BodyJoint j) -> BodyJointSource& { return m.sources[std::size_t(j)]; };
  auto rest = rest_positions(skeleton);
  // A rig with no head joint (DeepMimic) carries the head on the neck: take a point above the
  // neck by 0.9 of the neck's own bone, the usual head-centre height.
  if (src(BodyJoint::head).joint < 0 && src(BodyJoint::neck).joint >= 0) {
    int neck = src(BodyJoint::neck).joint;
    src(BodyJoint::head) = {neck, 0.9f * skeleton.offsets()[std::size_t(neck)]};
  } else if (int head = src(BodyJoint::head).joint; head >= 0 && skeleton.end_site(std::size_t(head))) {
    // The NiTE head is the head's centre: halfway to the head's end site (top of the skull).
    src(BodyJoint::head).local_offset = 0.5f * *skeleton.end_site(std::size_t(head));
  }
  int t = norm.end() != std::find(norm.begin(), norm.end(), "torso")
              ? int(std::find(norm.begin(), norm.end(), "torso") - norm.begin())
              : -1;
  if (t < 0 && src(BodyJoint::neck).joint >= 0 && src(BodyJoint::left_hip).joint >= 0 &&
      src(BodyJoint::right_hip).joint >= 0)
    t = detail::body_pick_torso(skeleton, src(BodyJoint::neck).joint, src(BodyJoint::left_hip).joint,
                                src(BodyJoint::right_hip).joint, rest);
  src(BodyJoint::torso).joint = t;
  // A name is only the body joint when it lies on the body's chain: the knee below the hip, the
  // foot below the knee, the hand below the elbow, the neck below the torso. Rigs also name IK
  // controls and mesh holders "LegL", "FootL", "HandL", "Torso" beside or outside the bones
  // (RobotExpressive); those are left to the structure.
  auto below = [&](int parent, int child) { return parent >= 0 && child >= 0 && (parent == child || skeleton.is_ancestor(parent, child)); };
  using B = BodyJoint;
  const std::array<std::array<B, 3>, 5> chains = {{{B::left_hip, B::left_knee, B::left_foot},
                                                   {B::right_hip, B::right_knee, B::right_foot},
                                                   {B::left_shoulder, B::left_elbow, B::left_hand},
                                                   {B::right_shoulder, B::right_elbow, B::right_hand},
                                                   {B::torso, B::neck, B::head}}};
  for (const auto& c : chains)
    for (std::size_t k = 1; k < c.size(); ++k)
      if (src(c[k]).joint >= 0 && src(c[k - 1]).joint >= 0 && !below(src(c[k - 1]).joint, src(c[k]).joint)) {
        if (c[k - 1] == B::torso) {  // a torso off the spine: the spine joint the rule would pick
          src(B::torso).joint = -1;
          break;
        }
        for (std::size_t r = k; r < c.size(); ++r) {
          // a bone named for the chain's end (foot, hand) beside the chain follows its end
          if (r + 1 == c.size() && src(c[r]).joint >= 0 && !skeleton.is_ancestor(src(c[r]).joint, src(c[k - 1]).joint))
            m.followers[std::size_t(c[r])] = src(c[r]).joint;
          src(c[r]) = {};
        }
        break;
      }
  if (src(B::torso).joint < 0 && src(B::neck).joint >= 0 && src(B::left_hip).joint >= 0 && src(B::right_hip).joint >= 0)
    src(B::torso).joint = detail::body_pick_torso(skeleton, src(B::neck).joint, src(B::left_hip).joint, src(B::right_hip).joint, rest);
  for (std::size_t b = 0; b < kBodyJoints; ++b)
    if (m.sources[b].joint < 0) missing.emplace_back(body_joint_name(b));
  return m;
}

// Names found some joints, the structure all: a named joint stays when it lies on the same chain
// as the structure's pick for that body joint (one is the other's ancestor: "LeftHand" against
// the structure's wrist, a clavicle named "LeftShoulder" against the upper arm); one that does
// not (names that say left for the structure's right) means the names cannot be trusted, and
// the structure's mapping is taken whole. The torso is picked again for the merged neck and hips.
BodyMapping merge_names_into_structure(const Skeleton& skeleton, const BodyMapping& named, const BodyMapping& structural) {
  BodyMapping merged = structural;
  for (std::size_t b = 0; b < kBodyJoints; ++b) {
    if (BodyJoint(b) == BodyJoint::torso) continue;
    const int n = named.sources[b].joint, s = structural.sources[b].joint;
    if (n < 0) continue;
    if (!skeleton.is_ancestor(n, s) && !skeleton.is_ancestor(s, n)) return structural;
    merged.sources[b] = named.sources[b];
  }
  auto joint = [&](BodyJoint j) { return merged.sources[std::size_t(j)].joint; };
  int t = detail::body_pick_torso(skeleton, joint(BodyJoint::neck), joint(BodyJoint::left_hip), joint(BodyJoint::right_hip),
                                  rest_positions(skeleton));
  if (t >= 0) merged.sources[std::size_t(BodyJoint::torso)] = {t, glm::vec3(0.0f)};
  merged.method = BodyMapMethod::names_and_structure;
  return merged;
}

}  // namespace

int detail::body_pick_torso(const Skeleton& s, int neck, int lhip, int rhip, const std::vector<glm::vec3>& rest) {
  int common = -1;
  for (int a = lhip; a >= 0; a = s.parent(std::size_t(a)))
    if (s.is_ancestor(a, rhip)) {
      common = a;
      break;
    }
  if (common < 0) return -1;
  glm::vec3 mid = 0.5f * (0.5f * (rest[std::size_t(lhip)] + rest[std::size_t(rhip)]) + rest[std::size_t(neck)]);
  int best = -1;
  float best_d = 1e30f;
  for (int j = s.parent(std::size_t(neck)); j >= 0; j = s.parent(std::size_t(j))) {
    float d = glm::length(rest[std::size_t(j)] - mid);
    if (d < best_d) best_d = d, best = j;
    if (j == common) break;
  }
  return best;
}

std::string_view body_map_method_name(BodyMapMethod method) {
  switch (method) {
    case BodyMapMethod::names: return "names";
    case BodyMapMethod::structure: return "structure";
    case BodyMapMethod::names_and_structure: return "names and structure";
    case BodyMapMethod::map_file: return "map file";
  }
  return "?";
}

core::Result<BodyMapping> body_map_auto(const Skeleton& skeleton, std::string_view source) {
  std::vector<std::string> missing;
  BodyMapping named = map_by_names(skeleton, missing);
  if (missing.empty()) return named;
  const std::string who = source.empty() ? std::string() : fmt::format("{}: ", source);
  auto structural = body_map_structure(skeleton);
  if (!structural) {
    std::string list;
    for (const auto& s : missing) list += (list.empty() ? "" : ", ") + s;
    return core::fail(core::ErrorCode::not_found,
                      "{}cannot map body joints onto this skeleton: no joint names for {}, and by structure: {} (give a map file "
                      "with lines like 'left_hand = MyLeftWrist')",
                      who, list, structural.error().message);
  }
  BodyMapping m = missing.size() == kBodyJoints ? *structural : merge_names_into_structure(skeleton, named, *structural);
  for (std::size_t b = 0; b < kBodyJoints; ++b)  // a follower is never a joint the body is mapped to
    if (int f = named.followers[b]; f >= 0 && std::none_of(m.sources.begin(), m.sources.end(), [&](const BodyJointSource& s) { return s.joint == f; }))
      m.followers[b] = f;
  core::log_info("{}body joints mapped by {} ({} of the {} body joints have no standard joint name to go by)", who,
                 body_map_method_name(m.method), missing.size(), kBodyJoints);
  return m;
}

core::Result<BodyMapping> body_map_parse(std::string_view text, const std::string& file_name, const Skeleton& skeleton,
                                         const BodyMapping* base) {
  text = core::without_bom(text);
  BodyMapping m;
  if (base) m = *base;
  std::array<bool, kBodyJoints> given{};
  int line_no = 0;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    auto eq = line.find('=');
    auto left = tokens(line.substr(0, eq == std::string_view::npos ? line.size() : eq));
    if (left.empty() && eq == std::string_view::npos) continue;
    auto error = [&](const std::string& what) {
      return core::fail(core::ErrorCode::parse_error, "{}:{}: {}", file_name, line_no, what);
    };
    if (eq == std::string_view::npos) return error("expected 'body_joint = skeleton_joint'");
    if (left.size() != 1) return error(fmt::format("expected one body joint before '=', found '{}'", quoted(line.substr(0, eq))));
    auto bj = body_joint_parse(left[0]);
    if (!bj) return error(fmt::format("'{}' is not one of the 15 body joints", quoted(left[0])));
    auto right = tokens(line.substr(eq + 1));
    if (right.empty()) return error("no skeleton joint after '='");
    int idx = skeleton.find(right[0]);
    if (idx < 0)
      return core::fail(core::ErrorCode::not_found, "{}:{}: skeleton has no joint '{}'", file_name, line_no, quoted(right[0]));
    glm::vec3 off(0.0f);
    if (right.size() != 1 && right.size() != 4) return error("offset needs three numbers (x y z, metres)");
    for (std::size_t k = 1; k < right.size(); ++k) {
      auto v = offset_number(right[k]);
      if (!v) return error(fmt::format("offset value '{}' is not a number of at most 100 m", quoted(right[k])));
      off[int(k - 1)] = *v;
    }
    m.sources[std::size_t(*bj)] = {idx, off};
    m.method = BodyMapMethod::map_file;
    given[std::size_t(*bj)] = true;
  }
  if (!base) {
    for (std::size_t b = 0; b < kBodyJoints; ++b)
      if (!given[b])
        return core::fail(core::ErrorCode::parse_error, "{}: body joint '{}' is not mapped", file_name,
                          body_joint_name(b));
  }
  return m;
}

core::Result<BodyMapping> body_map_load(const std::filesystem::path& path, const Skeleton& skeleton) {
  auto text = core::read_file(path);
  if (!text) return core::unexpected(text.error());
  auto automatic = body_map_auto(skeleton);
  return body_map_parse(*text, path.string(), skeleton, automatic ? &*automatic : nullptr);
}

std::array<glm::vec3, kBodyJoints> body_positions(const BodyMapping& mapping, std::span<const glm::vec3> global_positions,
                                                  std::span<const glm::quat> global_rotations) {
  std::array<glm::vec3, kBodyJoints> out{};
  for (std::size_t b = 0; b < kBodyJoints; ++b) {
    const auto& s = mapping.sources[b];
    auto j = std::size_t(s.joint);
    out[b] = global_positions[j] + global_rotations[j] * s.local_offset;
  }
  return out;
}

BodyStream clip_to_body_stream(const Clip& clip, const BodyMapping& mapping) {
  BodyStream stream;
  stream.set_meta("source", "mocap");
  stream.set_meta("clip", clip.name);
  stream.set_meta("fps", std::to_string(clip.fps));
  const std::size_t n = clip.skeleton.size();
  std::vector<glm::vec3> gp(n);
  std::vector<glm::quat> gr(n);
  for (std::size_t f = 0; f < clip.frames(); ++f) {
    forward_kinematics(gp, gr, clip.skeleton, clip.pose(f));
    BodyFrame frame;
    frame.time_s = double(f) / clip.fps;
    frame.positions = body_positions(mapping, gp, gr);
    frame.confidence.fill(1.0f);
    stream.frames.push_back(frame);
  }
  return stream;
}

double body_standing_height(const Skeleton& skeleton, const BodyMapping& mapping) {
  // Sum bone lengths from the head point down the spine to the hip centre, then down the longer
  // leg; add the ankle's height above the sole (the foot joint's lowest descendant or end site,
  // measured vertically in the rest pose). Lateral hip offsets are not height: only the part of
  // the pelvis-to-hip bone along the leg's direction counts.
  const auto& src = mapping.sources;
  std::vector<glm::vec3> gp(skeleton.size());
  std::vector<glm::quat> gr(skeleton.size());
  forward_kinematics(gp, gr, skeleton, Pose::rest(skeleton));
  auto point = [&](BodyJoint j) {
    const auto& s = src[std::size_t(j)];
    return gp[std::size_t(s.joint)] + gr[std::size_t(s.joint)] * s.local_offset;
  };
  auto path_length = [&](int from, int to_ancestor) {
    double len = 0.0;
    for (int j = from; j != to_ancestor && j >= 0; j = skeleton.parent(std::size_t(j)))
      len += glm::length(skeleton.offsets()[std::size_t(j)]);
    return len;
  };
  int neck = src[std::size_t(BodyJoint::neck)].joint;
  int head_joint = src[std::size_t(BodyJoint::head)].joint;
  double head_above_neck = glm::length(point(BodyJoint::head) - gp[std::size_t(neck)]);
  if (head_joint != neck) head_above_neck = path_length(head_joint, neck) + glm::length(src[0].local_offset);
  glm::vec3 hip_centre = 0.5f * (point(BodyJoint::left_hip) + point(BodyJoint::right_hip));
  double trunk = glm::length(gp[std::size_t(neck)] - hip_centre);
  double best_leg = 0.0;
  for (auto [hip, knee, foot] : {std::tuple{BodyJoint::left_hip, BodyJoint::left_knee, BodyJoint::left_foot},
                                 std::tuple{BodyJoint::right_hip, BodyJoint::right_knee, BodyJoint::right_foot}}) {
    double leg = glm::length(point(knee) - point(hip)) + glm::length(point(foot) - point(knee));
    // sole below the ankle: lowest point among the foot's descendants and end sites, along the
    // thigh's direction (the leg's "down" in this rest pose)
    glm::vec3 down = glm::normalize(point(knee) - point(hip));
    int fj = src[std::size_t(foot)].joint;
    double sole = 0.0;
    for (std::size_t j = 0; j < skeleton.size(); ++j) {
      if (!skeleton.is_ancestor(fj, int(j))) continue;
      sole = std::max(sole, double(glm::dot(gp[j] - gp[std::size_t(fj)], down)));
      if (const auto& e = skeleton.end_site(j))
        sole = std::max(sole, double(glm::dot(gp[j] + gr[j] * *e - gp[std::size_t(fj)], down)));
    }
    best_leg = std::max(best_leg, leg + sole);
  }
  return head_above_neck + trunk + best_leg;
}

}  // namespace engine::anim
