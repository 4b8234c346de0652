#include <engine/anim/body.hpp>

namespace engine::anim {
namespace {
constexpr std::array<std::string_view, kBodyJoints> kNames = {
    "head",      "neck",     "left_shoulder", "right_shoulder", "left_elbow", "right_elbow", "left_hand", "right_hand",
    "torso",     "left_hip", "right_hip",     "left_knee",      "right_knee", "left_foot",   "right_foot"};
using J = BodyJoint;
constexpr std::array<std::pair<J, J>, 14> kBones = {{
    {J::head, J::neck},           {J::neck, J::left_shoulder},   {J::neck, J::right_shoulder},
    {J::left_shoulder, J::left_elbow},   {J::left_elbow, J::left_hand},   {J::right_shoulder, J::right_elbow},
    {J::right_elbow, J::right_hand},     {J::neck, J::torso},             {J::torso, J::left_hip},
    {J::torso, J::right_hip},            {J::left_hip, J::left_knee},     {J::left_knee, J::left_foot},
    {J::right_hip, J::right_knee},       {J::right_knee, J::right_foot},
}};
}  // namespace

std::string_view body_joint_name(BodyJoint j) { return kNames[std::size_t(j)]; }

std::optional<BodyJoint> body_joint_parse(std::string_view name) {
  for (std::size_t i = 0; i < kBodyJoints; ++i)
    if (kNames[i] == name) return BodyJoint(i);
  return std::nullopt;
}

BodyJoint body_joint_mirror(BodyJoint j) {
  switch (j) {
    case J::left_shoulder: return J::right_shoulder;
    case J::right_shoulder: return J::left_shoulder;
    case J::left_elbow: return J::right_elbow;
    case J::right_elbow: return J::left_elbow;
    case J::left_hand: return J::right_hand;
    case J::right_hand: return J::left_hand;
    case J::left_hip: return J::right_hip;
    case J::right_hip: return J::left_hip;
    case J::left_knee: return J::right_knee;
    case J::right_knee: return J::left_knee;
    case J::left_foot: return J::right_foot;
    case J::right_foot: return J::left_foot;
    default: return j;
  }
}

std::span<const std::pair<BodyJoint, BodyJoint>> body_bones() { return kBones; }

std::string BodyStream::meta_value(std::string_view key) const {
  for (const auto& [k, v] : meta)
    if (k == key) return v;
  return {};
}

void BodyStream::set_meta(std::string key, std::string value) {
  for (auto& [k, v] : meta)
    if (k == key) {
      v = std::move(value);
      return;
    }
  meta.emplace_back(std::move(key), std::move(value));
}

}  // namespace engine::anim
