// DeepMimic motions and characters (deepmimic_parse, which deepmimic_load reads files through).
// Input: a motion JSON, read with a built-in humanoid character; or CHARACTER NUL MOTION, both fuzzed.
#include <engine/assets/motion_import.hpp>

#include "fuzz_support.hpp"

using namespace engine;

namespace {
// The joints the motion layout names, DeepMimic's humanoid3d hierarchy and joint types.
const char* kCharacter = R"({"Skeleton": {"Joints": [
  {"Name": "root", "Parent": -1, "AttachX": 0, "AttachY": 0, "AttachZ": 0, "Type": "none"},
  {"Name": "chest", "Parent": 0, "AttachX": 0, "AttachY": 0.236, "AttachZ": 0, "Type": "spherical"},
  {"Name": "neck", "Parent": 1, "AttachX": 0, "AttachY": 0.224, "AttachZ": 0, "Type": "spherical"},
  {"Name": "right_hip", "Parent": 0, "AttachX": 0, "AttachY": 0, "AttachZ": 0.085, "Type": "spherical"},
  {"Name": "right_knee", "Parent": 3, "AttachX": 0, "AttachY": -0.422, "AttachZ": 0, "Type": "revolute"},
  {"Name": "right_ankle", "Parent": 4, "AttachX": 0, "AttachY": -0.409, "AttachZ": 0, "Type": "spherical"},
  {"Name": "right_shoulder", "Parent": 1, "AttachX": -0.024, "AttachY": 0.241, "AttachZ": 0.183, "Type": "spherical"},
  {"Name": "right_elbow", "Parent": 6, "AttachX": 0, "AttachY": -0.275, "AttachZ": 0, "Type": "revolute"},
  {"Name": "left_hip", "Parent": 0, "AttachX": 0, "AttachY": 0, "AttachZ": -0.085, "Type": "spherical"},
  {"Name": "left_knee", "Parent": 8, "AttachX": 0, "AttachY": -0.422, "AttachZ": 0, "Type": "revolute"},
  {"Name": "left_ankle", "Parent": 9, "AttachX": 0, "AttachY": -0.409, "AttachZ": 0, "Type": "spherical"},
  {"Name": "left_shoulder", "Parent": 1, "AttachX": -0.024, "AttachY": 0.241, "AttachZ": -0.183, "Type": "spherical"},
  {"Name": "left_elbow", "Parent": 11, "AttachX": 0, "AttachY": -0.275, "AttachZ": 0, "Type": "revolute"}]}})";
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string motion_name = "fuzz_motion.txt", character_name = "fuzz_humanoid3d.txt";
  auto [first, second] = fuzz::split_at_nul(fuzz::as_text(data, size));
  std::string_view character = second ? first : std::string_view(kCharacter);
  std::string_view motion = second ? *second : first;
  auto clip = assets::deepmimic_parse(motion, motion_name, character, character_name);
  if (!clip) {
    fuzz::check_error(clip.error(), motion_name, character_name);
    return 0;
  }
  for (const auto& n : clip->skeleton.names()) fuzz::check_name(n);
  return 0;
}
