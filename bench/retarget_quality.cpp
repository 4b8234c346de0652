// Retargeting quality per character (issue 13 item 3): every clip of the embedded library and a
// real CMU walk retargeted at 30 fps onto each character, without and with foot pinning.
//   foot slide: how far a foot the source has planted (foot_contacts on the source's own feet)
//               travels over the floor during the contact, cm of the character, mean per phase;
//   direction:  the angle between each of the ten limb and spine bones of the character and the
//               same bone of the source (heading aligned), degrees, mean over bones and frames;
//   off-hinge:  how far each bent elbow's and knee's turn axis is from its hinge (degrees);
//   hand roll:  the character's hand roll about its forearm against the source's (degrees).
// "before" is swing-only retargeting (no foot pinning, upper-limb twist or hand roll); "after" the default.
// Deterministic (no timing). Usage: bench_retarget_quality [DATA_DIR]  (default ENGINE_DATA_DIR
// or ../shared/data; characters and the CMU clip there are skipped with a note when absent).

#include <engine/anim/body_map.hpp>
#include <engine/anim/clip.hpp>
#include <engine/anim/retarget.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/core/main_guard.hpp>
#include <engine/core/fs.hpp>
#include <engine/scene/rig.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

using namespace engine;
using J = anim::BodyJoint;

namespace {

struct Quality {
  double slide_cm = 0, direction_deg = 0, hinge_twist_deg = 0, hand_roll_deg = 0;
  std::size_t phases = 0;
};

constexpr std::array<std::array<J, 2>, 10> kBones = {{{J::torso, J::neck},
                                                      {J::neck, J::head},
                                                      {J::left_shoulder, J::left_elbow},
                                                      {J::left_elbow, J::left_hand},
                                                      {J::right_shoulder, J::right_elbow},
                                                      {J::right_elbow, J::right_hand},
                                                      {J::left_hip, J::left_knee},
                                                      {J::left_knee, J::left_foot},
                                                      {J::right_hip, J::right_knee},
                                                      {J::right_knee, J::right_foot}}};

std::vector<glm::vec3> track(const anim::BodyStream& s, J j) {
  std::vector<glm::vec3> out;
  for (const auto& f : s.frames) out.push_back(f[j]);
  return out;
}

// One clip onto one character: foot slide over the source's contact phases, and the bone
// direction error.
core::Result<Quality> measure(const anim::Retargeter& rt, const anim::Clip& source, bool pin) {
  // pin: this change's retargeting (feet pinned, upper limbs twisted); else swing only
  anim::RetargetOptions o;
  o.fps = 30.0;
  o.pin_feet = pin;
  o.hinge_twist = pin;
  o.hand_roll = pin;
  ENGINE_TRY(target, anim::retarget_clip(rt, source, o));
  const anim::Clip src = anim::clip_resample(source, 30.0);
  ENGINE_TRY(src_map, anim::body_map_auto(src.skeleton, source.name));
  const auto sb = anim::clip_to_body_stream(src, src_map);
  const auto tb = anim::clip_to_body_stream(target, rt.target_map);
  Quality q;
  double slide = 0;
  for (J foot : {J::left_foot, J::right_foot}) {
    const auto phases = anim::foot_contacts(track(sb, foot), 30.0);
    slide += anim::foot_slide_cm(track(tb, foot), phases) * double(phases.size());
    q.phases += phases.size();
  }
  q.slide_cm = q.phases ? slide / double(q.phases) : 0.0;
  const std::size_t n = std::min(sb.frames.size(), tb.frames.size());
  if (n == 0) return q;
  const glm::quat align = glm::angleAxis(-anim::body_heading(sb.frames[0].positions), glm::vec3(0, 1, 0));
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (const auto& b : kBones) {
      const glm::vec3 s = align * (sb.frames[i][b[1]] - sb.frames[i][b[0]]), t = tb.frames[i][b[1]] - tb.frames[i][b[0]];
      if (glm::length(s) < 1e-6f || glm::length(t) < 1e-6f) continue;
      sum += std::acos(std::clamp(double(glm::dot(glm::normalize(s), glm::normalize(t))), -1.0, 1.0)) * 180.0 / M_PI;
      ++count;
    }
  q.direction_deg = count ? sum / double(count) : 0.0;
  q.hinge_twist_deg = anim::hinge_off_axis_deg(rt, target);
  // hand roll: the character's hand roll about its forearm against the source's (degrees, mean
  // over hands and frames)
  double roll = 0;
  const std::size_t frames = std::min(src.frames(), target.frames());
  for (std::size_t f = 0; f < frames; ++f)
    for (bool left : {true, false}) {
      double d = double(anim::body_hand_roll(target.skeleton, rt.target_map, target.pose(f), left)) -
                 double(anim::body_hand_roll(src.skeleton, src_map, src.pose(f), left));
      d = std::remainder(d, 2.0 * M_PI);
      roll += std::abs(d) * 180.0 / M_PI;
    }
  q.hand_roll_deg = frames ? roll / double(2 * frames) : 0.0;
  return q;
}

core::Status report(const std::filesystem::path& data) {
  std::vector<std::pair<std::string, std::filesystem::path>> characters = {
      {"default (humanoid.glb)", core::assets_dir() / "characters" / "humanoid.glb"},
      {"RobotExpressive", data / "gltf_humanoids/RobotExpressive/RobotExpressive.glb"},
      {"CesiumMan", data / "gltf_khronos_samples/CesiumMan/glTF-Binary/CesiumMan.glb"},
  };
  std::vector<anim::Clip> library;
  for (const auto& e : std::filesystem::directory_iterator(core::assets_dir() / "motion" / "clips")) {
    if (e.path().extension() != ".bvh") continue;
    ENGINE_TRY(clips, assets::motion_load(e.path()));
    for (auto& c : clips) library.push_back(std::move(c));
  }
  std::sort(library.begin(), library.end(), [](const anim::Clip& a, const anim::Clip& b) { return a.name < b.name; });
  std::vector<anim::Clip> cmu;
  const auto walk = data / "cmu_bvh_mb" / "02_01.bvh";
  if (std::filesystem::exists(walk)) {
    ENGINE_TRY(clips, assets::motion_load(walk));
    cmu = std::move(clips);
  } else {
    std::fprintf(stderr, "note: %s not found: the CMU row is left out\n", walk.string().c_str());
  }
  std::printf("| character | clips | contact phases | foot slide cm before | after | bone direction error deg before | after | elbow/knee off-hinge deg before | after | hand roll error deg before | after |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [name, path] : characters) {
    if (!std::filesystem::exists(path)) {
      std::fprintf(stderr, "note: %s not found: left out\n", path.string().c_str());
      continue;
    }
    ENGINE_TRY(rig, scene::rig_load(path));
    for (const auto* set : {&library, &cmu}) {
      if (set->empty()) continue;
      Quality before, after;
      for (const auto& clip : *set) {
        ENGINE_TRY(b, measure(rig.retargeter, clip, false));
        ENGINE_TRY(a, measure(rig.retargeter, clip, true));
        before.slide_cm += b.slide_cm * double(b.phases), before.direction_deg += b.direction_deg, before.phases += b.phases;
        after.slide_cm += a.slide_cm * double(a.phases), after.direction_deg += a.direction_deg, after.phases += a.phases;
        after.hinge_twist_deg += a.hinge_twist_deg, before.hinge_twist_deg += b.hinge_twist_deg;
        after.hand_roll_deg += a.hand_roll_deg, before.hand_roll_deg += b.hand_roll_deg;
      }
      const double k = double(set->size());
      std::printf("| %s | %s | %zu | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |\n", name.c_str(),
                  set == &library ? fmt::format("embedded library ({})", set->size()).c_str() : "CMU 02_01 (walk)", before.phases,
                  before.phases ? before.slide_cm / double(before.phases) : 0.0, after.phases ? after.slide_cm / double(after.phases) : 0.0,
                  before.direction_deg / k, after.direction_deg / k, before.hinge_twist_deg / k, after.hinge_twist_deg / k,
                  before.hand_roll_deg / k, after.hand_roll_deg / k);
    }
  }
  return {};
}

int run(int argc, char** argv) {
  const std::filesystem::path data = argc > 1 ? std::filesystem::path(argv[1]) : core::shared_data_dir();
  if (auto st = report(data); !st) {
    std::fprintf(stderr, "bench_retarget_quality: error: %s\n", st.error().message.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return core::guarded_main("bench_retarget_quality", [&] { return run(argc, argv); }); }
