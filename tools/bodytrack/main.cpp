// bodytrack: trains and measures the depth body tracker (engine/bodytrack) on depth images the
// Vulkan renderer draws of characters posed by mocap (engine/scene/depth_render.hpp).
//
//   bodytrack train --data ../shared/data --out assets/bodytrack/body_parts.forest
//   bodytrack eval  --data ../shared/data [--model FILE] [--json FILE]
//   bodytrack shots --data ../shared/data --out DIR [--count N]   (PNG: depth, parts, joints)
//
// Who is used for what (fixed, so that eval measures people and a body the forest never saw):
//   training poses:  the embedded library's performers 1-3 and CMU subjects 1, 2, 5, 6 (cmu_bvh_mb)
//   training bodies: the default character at 0.65x (a child), 0.85x, 1.0x and 1.12x, and the VRM
//                    sample with a humanoid skeleton when ../shared/data has it, each shot 0.9-1.35x
//                    as wide (girth)
//   held out:        performer 4 and CMU subjects 7, 8, 9 (poses), CesiumMan (a body) and the
//                    default character at 0.75x
// Every sensor placement, pose time and noise draw comes from --seed: the same command writes
// the same file.

#include <engine/anim/body_map.hpp>
#include <engine/anim/retarget.hpp>
#include <engine/anim/sensor_model.hpp>
#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/labels.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/bodytrack/tracker.hpp>
#include <engine/core/cli_checks.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/main_guard.hpp>
#include <engine/core/text.hpp>
#include <engine/core/time.hpp>
#include <engine/input/openni_source.hpp>
#include <engine/render/renderer.hpp>
#include <engine/scene/depth_render.hpp>
#include <engine/scene/rig.hpp>
#include <motion_search/module.hpp>
#include <motion_search/motion_index.hpp>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using namespace engine;

[[noreturn]] void die(const std::string& message) {
  std::fprintf(stderr, "bodytrack: error: %s\n", message.c_str());
  std::exit(1);
}

template <typename T>
T must(core::Result<T> r) {
  if (!r) die(r.error().message);
  return std::move(*r);
}

struct Body {
  scene::CharacterRig* rig = nullptr;
  render::ModelHandle handle;
  float scale = 1.0f;
  std::string name;
};

struct ClipFile {
  fs::path path;
  std::string key;  // rig clip cache key
};

// The clip files of a split: embedded performers by number, CMU subjects by number.
std::vector<ClipFile> clip_files(const fs::path& data, const std::vector<int>& performers, const std::vector<int>& cmu_subjects) {
  std::vector<ClipFile> out;
  const fs::path lib = core::assets_dir() / "motion";
  auto subject_of = [](const assets::LabelRow& row) {
    auto it = row.columns.find("subject");
    return it == row.columns.end() ? -1 : std::atoi(it->second.c_str());
  };
  for (const auto& row : must(assets::labels_load(lib / "labels.csv")))
    if (std::find(performers.begin(), performers.end(), subject_of(row)) != performers.end())
      out.push_back({row.file, "lib/" + row.file.filename().string()});
  const fs::path cmu = data / "cmu_bvh_mb";
  if (!data.empty() && fs::exists(cmu / "labels.csv"))
    for (const auto& row : must(assets::labels_load(cmu / "labels.csv")))
      if (std::find(cmu_subjects.begin(), cmu_subjects.end(), subject_of(row)) != cmu_subjects.end())
        out.push_back({row.file, "cmu/" + row.file.filename().string()});
  if (out.empty()) die("no clips for this split");
  return out;
}

// The clips of pose folders (each with its labels.csv, as `make_motion_library` writes them).
std::vector<ClipFile> pose_folder_clips(const std::vector<std::string>& folders) {
  std::vector<ClipFile> out;
  for (const auto& folder : folders) {
    const fs::path dir(folder);
    const auto rows = assets::labels_load(dir / "labels.csv");
    if (!rows) die(fmt::format("{}: {}", folder, rows.error().message));
    if (rows->empty()) die(fmt::format("{}: labels.csv lists no clip", folder));
    for (const auto& row : *rows) {
      // every clip is checked now, not minutes into the rendering
      std::error_code ec;
      if (!fs::is_regular_file(row.file, ec)) die(fmt::format("{}: labels.csv lists {}, which is not a file", folder, row.file.string()));
      out.push_back({row.file, "poses:" + row.file.string()});  // the clip cache key: the file itself
    }
  }
  return out;
}

// A folder's own name, also when it is given with a trailing slash ("build/motion_everyday/").
std::string folder_name(const std::string& folder) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::path(folder), ec);
  return (ec ? fs::path(folder) : p).filename().string();
}

// The training poses: the fixed split's, and those of the --poses folders.
std::vector<ClipFile> training_clip_files(const fs::path& data, const std::vector<int>& performers, const std::vector<int>& cmu_subjects,
                                          const std::vector<ClipFile>& more) {
  auto out = clip_files(data, performers, cmu_subjects);
  out.insert(out.end(), more.begin(), more.end());
  return out;
}

const anim::Clip& rig_clip_of(scene::CharacterRig& rig, const ClipFile& f) {
  auto clip = scene::rig_clip(rig, f.key, [&]() -> core::Result<anim::Clip> {
    ENGINE_TRY(clips, assets::motion_load(f.path));
    if (clips.empty()) return core::fail(core::ErrorCode::parse_error, "{}: no clip", f.path.string());
    return std::move(clips.front());
  });
  if (!clip) die(clip.error().message);
  return **clip;
}

// The One Euro filter's settings, where a command sets them.
struct TrackerSmoothing {
  std::optional<double> min_cutoff_hz, beta;
  bool off = false;
};

struct Shots {
  std::vector<bodytrack::PartImage> images;
  std::vector<std::array<glm::vec3, bodytrack::kParts>> joints;
  std::vector<std::size_t> body;  ///< each shot's index in the bodies given to make_shots
  std::vector<bodytrack::DepthFrame> raw;  ///< with keep_raw: each shot's whole frame, before segmentation
  int unsegmented = 0;  ///< with whole_frames: shots in which person_segment finds nobody (kept, and tracked)
};

// Per skeleton joint, the scale of one shot's body of other proportions: the upper body
// 0.88-1.12x, head 0.85-1.4x, arms 0.9-1.12x and legs 0.9-1.12x (each side within 3% of the
// other), each scaling its mesh and everything below it. The characters are few; people's proportions are many.
std::vector<float> random_proportions(const scene::CharacterRig& rig, std::mt19937_64& rng) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto range = [&](float a, float b) { return a + (b - a) * unit(rng); };
  std::vector<float> scale(rig.skeleton.size(), 1.0f);
  const auto& src = rig.retargeter.target_map.sources;
  auto set = [&](anim::BodyJoint j, float f) {
    const int k = src[std::size_t(j)].joint;
    if (k >= 0 && std::size_t(k) < scale.size()) scale[std::size_t(k)] = f;
  };
  // the upper body from the torso joint up (chest, arms, head) against the legs: a longer or
  // shorter trunk; the head and arms below multiply on top of it
  set(anim::BodyJoint::torso, range(0.88f, 1.12f));
  set(anim::BodyJoint::head, range(0.85f, 1.4f));
  const float arms = range(0.9f, 1.12f), legs = range(0.9f, 1.12f);
  set(anim::BodyJoint::left_shoulder, arms * range(0.97f, 1.03f));
  set(anim::BodyJoint::right_shoulder, arms * range(0.97f, 1.03f));
  set(anim::BodyJoint::left_hip, legs * range(0.98f, 1.02f));
  set(anim::BodyJoint::right_hip, legs * range(0.98f, 1.02f));
  return scale;
}

enum class BodyVariety { as_drawn, proportions, proportions_and_girth };

// Per skeleton joint, one shot's thickness across each bone (scene::Drawable::joint_girth), the
// lengths untouched: the arms a shared 0.75-1.35x and the legs 0.8-1.3x, each side's upper bone
// that times 0.95-1.05 and its forearm or shin the upper bone's times 0.9-1.1; the trunk and neck
// 0.9-1.2x, the head 0.9-1.45x (hair, a hood). The characters have one build each; people are thin or heavy limbed,
// slim or broad, on top of the whole body's girth (make_shots). Drawn only with `--part-girth`:
// retrained with it (2026-12-22), validation 0.77 of joints within 10 cm against 0.78 without
// (on its own shots; 0.79 against 0.80 on the shots without), held-out bodies 0.73 against 0.74.
std::vector<float> random_girths(const scene::CharacterRig& rig, std::mt19937_64& rng) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto range = [&](float a, float b) { return a + (b - a) * unit(rng); };
  std::vector<float> girth(rig.skeleton.size(), 1.0f);
  const auto& src = rig.retargeter.target_map.sources;
  auto node = [&](anim::BodyJoint j) { return src[std::size_t(j)].joint; };
  auto set = [&](int k, float f) {
    if (k >= 0 && std::size_t(k) < girth.size()) girth[std::size_t(k)] = f;
  };
  using J = anim::BodyJoint;
  const float trunk = range(0.9f, 1.2f);
  for (int k = node(J::neck); k >= 0; k = rig.skeleton.parent(std::size_t(k))) set(k, trunk);  // neck, chest, spine, hips
  set(node(J::head), range(0.9f, 1.45f));
  const float arms = range(0.75f, 1.35f), legs = range(0.8f, 1.3f);
  for (auto [upper, lower] : {std::pair{J::left_shoulder, J::left_elbow}, std::pair{J::right_shoulder, J::right_elbow}}) {
    const float f = arms * range(0.95f, 1.05f);
    set(node(upper), f), set(node(lower), f * range(0.9f, 1.1f));
  }
  for (auto [upper, lower] : {std::pair{J::left_hip, J::left_knee}, std::pair{J::right_hip, J::right_knee}}) {
    const float f = legs * range(0.95f, 1.05f);
    set(node(upper), f), set(node(lower), f * range(0.9f, 1.1f));
  }
  return girth;
}

// `count` shots of random bodies, clips, times and sensor placements, each seen through the
// sensor artefacts and cut out by the tracker's own segmentation. Every body is drawn equally
// often: a body is kept until one of its shots fits the image (a tall one fits less often, and
// choosing again after each miss gave the smallest body five times the shots of the tallest).
// `variety`: each shot's body as drawn, or with random proportions (random_proportions), and
// also each bone's own girth (random_girths).
// `whole_frames` (evaluation): each image is the whole frame the sensor sees, floor and room
// included, for the tracker to segment itself as it does a sensor's; a shot in which the
// segmentation finds nobody is kept (the tracker then loses that body, and the eval counts it),
// not drawn again as training does.
Shots make_shots(scene::DepthRenderer& renderer, std::vector<Body>& bodies, const std::vector<ClipFile>& clips, int count,
                 std::uint64_t seed, bool verbose, BodyVariety variety = BodyVariety::as_drawn, bool keep_raw = false, bool whole_frames = false) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  auto range = [&](float a, float b) { return a + (b - a) * unit(rng); };
  Shots out;
  int tries = 0;
  const auto& k = renderer.intrinsics();
  std::size_t bi = std::uniform_int_distribution<std::size_t>(0, bodies.size() - 1)(rng);
  int misses = 0;  // in a row, of body bi
  while (int(out.images.size()) < count) {
    if (++tries > count * 20) die("too many shots fell outside the image or were not segmented");
    if (misses > 200) die(fmt::format("{}: 200 shots in a row fell outside the image or were not segmented", bodies[bi].name));
    ++misses;
    Body& b = bodies[bi];
    const ClipFile& cf = clips[std::uniform_int_distribution<std::size_t>(0, clips.size() - 1)(rng)];
    const anim::Clip& clip = rig_clip_of(*b.rig, cf);
    scene::Drawable d;
    d.posed = true;
    d.pose = anim::clip_sample(clip, range(0.0f, float(clip.duration_s())));
    if (variety != BodyVariety::as_drawn) d.joint_scale = random_proportions(*b.rig, rng);
    if (variety == BodyVariety::proportions_and_girth) d.joint_girth = random_girths(*b.rig, rng);
    // girth: 0.9-1.35x across (world x and z), so that bodies wider than the characters' are
    // seen too (an arm held out sideways grows with it: a small price for broader bodies)
    const float girth = range(0.9f, 1.35f);
    d.transform = glm::scale(glm::mat4(1.0f), glm::vec3(b.scale * girth, b.scale, b.scale * girth));
    const auto world = scene::drawable_body(*b.rig, d);
    const glm::vec3 torso = world[std::size_t(anim::BodyJoint::torso)];
    // the performer faces the sensor, give or take 70 degrees; the sensor stands 1.5-3.8 m away
    // at 0.5-1.6 m, aimed near the torso (as a user sets a Kinect up to see the whole body)
    const float heading = anim::body_heading(world) + glm::radians(range(-70.0f, 70.0f));
    const glm::vec3 dir(std::sin(heading), 0.0f, std::cos(heading)), side(dir.z, 0.0f, -dir.x);
    const float dist = range(1.5f, 3.8f);
    scene::SensorPlacement p;
    p.eye = glm::vec3(torso.x, range(0.5f, 1.6f), torso.z) + dist * dir;
    p.target = glm::vec3(torso.x, torso.y + range(-0.3f, 0.3f), torso.z) + range(-0.35f, 0.35f) * side;
    auto shot = must(renderer.render(b.handle, *b.rig, d, p));
    int inside = 0;
    for (const auto& j : shot.joints) {
      glm::vec2 px = bodytrack::camera_to_depth(k, bodytrack::image_from_body(j));
      inside += (j.z > 0.3f && px.x >= 0 && px.y >= 0 && px.x < float(k.width) && px.y < float(k.height)) ? 1 : 0;
    }
    if (inside < int(anim::kBodyJoints)) continue;  // the whole body in view, as a user stands for a Kinect
    bodytrack::depth_sensor_artifacts(shot.depth, rng());
    auto person = bodytrack::person_segment(shot.depth);
    if (!person && !whole_frames) continue;
    out.unsegmented += person ? 0 : 1;
    if (keep_raw) out.raw.push_back(shot.depth);
    bodytrack::PartImage im;
    im.depth = whole_frames ? std::move(shot.depth) : std::move(*person);
    im.labels.assign(im.depth.mm.size(), bodytrack::kNoPart);
    for (std::size_t i = 0; i < im.labels.size(); ++i)
      if (im.depth.mm[i] != 0) im.labels[i] = shot.parts[i];
    out.images.push_back(std::move(im));
    out.joints.push_back(shot.joints);
    out.body.push_back(bi);
    bi = std::uniform_int_distribution<std::size_t>(0, bodies.size() - 1)(rng);
    misses = 0;
    if (verbose && out.images.size() % 200 == 0) std::fprintf(stderr, "bodytrack: %zu of %d shots\n", out.images.size(), count);
  }
  return out;
}

struct World {
  std::deque<scene::CharacterRig> rigs;
  std::unique_ptr<scene::DepthRenderer> renderer;
};

// A character loaded once and uploaded to the depth renderer, at its own size.
core::Result<Body> add_body(World& w, const fs::path& file) {
  ENGINE_TRY(rig, scene::rig_load(file));
  w.rigs.push_back(std::move(rig));
  Body b;
  b.rig = &w.rigs.back();
  ENGINE_TRY(handle, w.renderer->add_rig(*b.rig));
  b.handle = handle;
  b.name = file.filename().string();
  return b;
}

// The same character at another size (one rig, one upload, one retargeted-clip cache).
Body scaled(Body b, float scale) {
  b.scale = scale;
  b.name = fmt::format("{} x{:.2f}", b.name, scale);
  return b;
}

std::vector<Body> training_bodies(World& w) {
  // the default character at four sizes; each shot gives it other proportions and girth
  // (make_shots). Not used: the VRM samples of ../shared/data, which are test cards (a flat quad on
  // a skeleton), and RobotExpressive, whose helmet is twice as wide as its shoulders.
  std::vector<Body> out;
  const Body def = must(add_body(w, core::assets_dir() / "characters" / "humanoid.glb"));
  for (float s : {0.65f, 0.85f, 1.0f, 1.12f}) out.push_back(scaled(def, s));
  return out;
}

std::vector<Body> held_out_bodies(World& w, const fs::path& data) {
  std::vector<Body> out;
  const fs::path cesium = data / "gltf_khronos_samples" / "CesiumMan" / "glTF-Binary" / "CesiumMan.glb";
  std::error_code ec;
  if (!data.empty() && fs::exists(cesium, ec)) out.push_back(scaled(must(add_body(w, cesium)), 1.0f));
  out.push_back(scaled(must(add_body(w, core::assets_dir() / "characters" / "humanoid.glb")), 0.75f));
  return out;
}

// The training bodies (training_bodies' order) that tracked copies are performed by: one, the
// 0.85x character; two, the 0.65x and 1.0x; three, all three.
std::vector<std::size_t> copy_bodies_of(int n) {
  if (n <= 0) return {};
  if (n == 1) return {1};
  if (n == 2) return {0, 2};
  return {0, 1, 2};
}

const std::vector<int> kTrainPerformers = {1, 2, 3}, kTrainCmu = {1, 2, 5, 6};
const std::vector<int> kTestPerformers = {4}, kTestCmu = {7, 8, 9};

struct JointStats {
  std::array<double, bodytrack::kParts> err_sum{}, within{};
  std::array<double, bodytrack::kParts> swapped{};  ///< not within 10 cm, but within 10 cm of the other side's joint
  std::size_t lost = 0;  ///< shots in which the tracker found no body
  // how far the confidences can be believed: joints of found bodies by confidence [0, 0.25),
  // [0.25, 0.5), [0.5, 0.75), [0.75, 1]: how many, how many within 10 cm
  static constexpr std::size_t kConfBins = 4;
  std::array<double, kConfBins> conf_joints{}, conf_within{};
  std::vector<double> errors;  // every joint of every shot, for the median
  std::vector<double> shot_within;  // each shot's share of joints within 10 cm
  // each shot's joint errors in the performer's own frame (x towards their left, y up, z their
  // forward), for the offsets of a rig's own joint placement; empty for a shot with no body found
  std::vector<std::vector<glm::vec3>> local_error;
  std::size_t n = 0;
};

JointStats measure(bodytrack::BodyTracker& tracker, const Shots& shots, std::array<std::array<double, bodytrack::kParts>, bodytrack::kParts>* confusion,
                   double* seconds) {
  JointStats s;
  auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < shots.images.size(); ++i) {
    tracker.reset();
    auto body = tracker.track(shots.images[i].depth);
    if (!body) die(body.error().message);
    ++s.n;
    if (!*body) {
      ++s.lost;
      for (int j = 0; j < bodytrack::kParts; ++j) s.err_sum[std::size_t(j)] += 1.0, s.errors.push_back(1.0);  // not found: 1 m
      s.shot_within.push_back(0.0);
      s.local_error.emplace_back();
      continue;
    }
    {
      const auto& t = shots.joints[i];
      glm::vec3 left = t[std::size_t(anim::BodyJoint::left_hip)] - t[std::size_t(anim::BodyJoint::right_hip)];
      left.y = 0.0f;
      left = glm::length(left) > 1e-4f ? glm::normalize(left) : glm::vec3(-1, 0, 0);
      const glm::vec3 up(0, 1, 0), forward = glm::cross(left, up);
      auto& le = s.local_error.emplace_back(std::size_t(bodytrack::kParts));
      for (std::size_t j = 0; j < std::size_t(bodytrack::kParts); ++j) {
        const glm::vec3 d = (**body).positions[j] - t[j];
        le[j] = glm::vec3(glm::dot(d, left), glm::dot(d, up), glm::dot(d, forward));
      }
    }
    double within = 0;
    for (int j = 0; j < bodytrack::kParts; ++j) {
      double e = glm::length((**body).positions[std::size_t(j)] - shots.joints[i][std::size_t(j)]);
      s.err_sum[std::size_t(j)] += e;
      s.within[std::size_t(j)] += e < 0.10 ? 1.0 : 0.0;
      within += e < 0.10 ? 1.0 : 0.0;
      const std::size_t bin = std::min(JointStats::kConfBins - 1, std::size_t((**body).confidence[std::size_t(j)] * float(JointStats::kConfBins)));
      s.conf_joints[bin] += 1.0;
      s.conf_within[bin] += e < 0.10 ? 1.0 : 0.0;
      const auto m = std::size_t(anim::body_joint_mirror(anim::BodyJoint(j)));
      if (e >= 0.10 && m != std::size_t(j) && glm::length((**body).positions[std::size_t(j)] - shots.joints[i][m]) < 0.10) s.swapped[std::size_t(j)] += 1.0;
      s.errors.push_back(e);
    }
    s.shot_within.push_back(within / bodytrack::kParts);
    if (confusion) {
      const auto& v = tracker.view();
      for (std::size_t p = 0; p < v.parts.size(); ++p) {
        auto truth = shots.images[i].labels[p];
        if (truth < bodytrack::kParts && v.parts[p] >= 0) (*confusion)[truth][std::size_t(v.parts[p])] += 1.0;
      }
    }
  }
  if (seconds) *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

// End to end: held-out performer 4's clips performed by a body in front of a sensor, as depth,
// tracked; each window is queried with the tracked skeleton and with the true one (the same
// joints, exact and fully trusted), against an index of performers 1-3 (shipped settings).
struct RetrievalCounts {
  int windows = 0, truth_top1 = 0, truth_top3 = 0, tracked_top1 = 0, tracked_top3 = 0, tracked_failed = 0;
  double joint_error_sum = 0, joints_within = 0, joints = 0;  // tracked against true, every joint of every tracked frame
  // the true label's vote margin, (its label vote - the best other label's) / (their sum), summed
  // over windows: a finer reading than top-1 where nearly every window is found (validation)
  double truth_margin = 0, tracked_margin = 0;
  RetrievalCounts& operator+=(const RetrievalCounts& o) {
    truth_margin += o.truth_margin, tracked_margin += o.tracked_margin;
    windows += o.windows, truth_top1 += o.truth_top1, truth_top3 += o.truth_top3;
    tracked_top1 += o.tracked_top1, tracked_top3 += o.tracked_top3, tracked_failed += o.tracked_failed;
    joint_error_sum += o.joint_error_sum, joints_within += o.joints_within, joints += o.joints;
    return *this;
  }
};

// A clip performed by `b` in front of a sensor 3 m from the performer (facing it within 25
// degrees at the start; the sensor follows the performer across the floor), drawn as depth at
// the clip's rate and tracked: the tracked frames (only those with a body) and the true ones
// (every frame, exact and fully trusted), camera space.
struct TrackedClip {
  anim::BodyStream tracked, truth;
  double error_sum = 0, within = 0, joints = 0;
};

TrackedClip track_clip(scene::DepthRenderer& renderer, Body& b, const anim::Clip& clip, std::mt19937_64& rng,
                       bodytrack::BodyTracker& tracker, bool varied = false, float distance_m = 3.0f) {
  scene::FilmedPerformance filmed;
  filmed.scale = b.scale;
  filmed.distance_m = distance_m;
  if (varied) {  // random proportions and girth, as the tracker's training shots draw them
    filmed.joint_scale = random_proportions(*b.rig, rng);
    filmed.girth = std::uniform_real_distribution<float>(0.9f, 1.35f)(rng);
  }
  auto seen = must(scene::track_rendered_clip(renderer, b.handle, *b.rig, clip, tracker, filmed, rng));
  TrackedClip out;
  out.tracked = std::move(seen.tracked);
  out.truth = std::move(seen.truth);
  // every tracked frame against the drawn body at its time (the truth holds every frame)
  std::size_t g = 0;
  for (const auto& body : out.tracked.frames) {
    while (g + 1 < out.truth.frames.size() && out.truth.frames[g].time_s < body.time_s) ++g;
    for (std::size_t j = 0; j < anim::kBodyJoints; ++j) {
      double e = glm::length(body.positions[j] - out.truth.frames[g].positions[j]);
      out.error_sum += e;
      out.within += e < 0.1 ? 1 : 0;
      out.joints += 1;
    }
  }
  return out;
}

void retrieval_eval(scene::DepthRenderer& renderer, std::vector<Body>& bodies, std::uint64_t seed, bodytrack::BodyTracker& tracker,
                    const motion_search::MotionIndex& index, const std::vector<ClipFile>& clips, const std::vector<std::string>& labels,
                    bool performer_scale, std::vector<RetrievalCounts>& out, std::string* answers = nullptr, bool varied = false,
                    float distance_m = 3.0f) {
  std::mt19937_64 rng(seed);
  out.assign(bodies.size(), {});
  for (std::size_t bi = 0; bi < bodies.size(); ++bi) {
    Body& b = bodies[bi];
    // one performer per body, performing every clip in turn: the engine module's running size
    // estimate over every frame seen of them so far (truth and tracked each their own)
    motion_search::PerformerScale seen_truth, seen_tracked;
    seen_truth.reset(1), seen_tracked.reset(1);
    for (std::size_t ci = 0; ci < clips.size(); ++ci) {
      const anim::Clip& clip = rig_clip_of(*b.rig, clips[ci]);
      TrackedClip tc = track_clip(renderer, b, clip, rng, tracker, varied, distance_m);
      out[bi].joint_error_sum += tc.error_sum;
      out[bi].joints_within += tc.within;
      out[bi].joints += tc.joints;
      const double T = index.settings.window_s, dur = clip.duration_s();
      std::size_t fed_truth = 0, fed_tracked = 0;
      for (double t0 = 0.0; t0 == 0.0 || t0 + T <= dur + 1e-6; t0 += 1.0) {
        auto grade = [&](const char* skeleton, const std::vector<anim::BodyFrame>& frames, motion_search::PerformerScale& seen, std::size_t& fed,
                         int& top1, int& top3, double& margin) {
          motion_search::QueryOptions qo;
          qo.top = index.clips.size();  // every clip: the margin needs every label's vote
          if (performer_scale) {
            while (fed < frames.size() && frames[fed].time_s < t0 + T) seen.add(frames[fed++]);
            qo.body_scale = seen.current();
            qo.sensor_level = seen.sensor_level();
          }
          auto r = motion_search::index_query(index, frames, t0, qo);
          if (answers) {
            *answers += fmt::format("{},{},{},{:.1f},{}", core::csv_field(b.name), core::csv_field(fs::path(clips[ci].path).filename().string()),
                                    core::csv_field(labels[ci]), t0, skeleton);
            for (std::size_t k = 0; k < 3; ++k)
              *answers += "," + core::csv_field(r && k < r->ranking.size() ? index.clips[r->ranking[k].clip].label : std::string());
            *answers += "\n";
          }
          if (!r) {
            margin -= 1.0;  // no answer counts as the worst margin
            return false;
          }
          double mine = 0, other = 0;
          for (const auto& e : r->ranking) {
            double& best = index.clips[e.clip].label == labels[ci] ? mine : other;
            best = std::max(best, e.label_score);
          }
          margin += mine + other > 0 ? (mine - other) / (mine + other) : 0.0;
          for (std::size_t k = 0; k < r->ranking.size() && k < 3; ++k)
            if (index.clips[r->ranking[k].clip].label == labels[ci]) {
              top3 += 1;
              top1 += k == 0 ? 1 : 0;
              break;
            }
          return true;
        };
        auto& c = out[bi];
        c.windows += 1;
        grade("truth", tc.truth.frames, seen_truth, fed_truth, c.truth_top1, c.truth_top3, c.truth_margin);
        if (!grade("tracked", tc.tracked.frames, seen_tracked, fed_tracked, c.tracked_top1, c.tracked_top3, c.tracked_margin))
          c.tracked_failed += 1;
      }
    }
  }
}

int run(int argc, char** argv) {
  CLI::App app{"bodytrack: train and measure the depth body tracker on rendered depth"};
  app.require_subcommand(1);
  std::string data_arg = "../shared/data", out, model_arg, json_out;
  int images = 4000, count = 300, trees = 3, depth = 20;
  std::uint64_t seed = 1;
  auto* train = app.add_subcommand("train", "render training depth, train the part forest, calibrate it, write it");
  train->add_option("--data", data_arg, "the real-data folder (CMU clips); without it, $ENGINE_DATA_DIR, else this default")->capture_default_str();
  train->add_option("--out", out, "the forest file to write")->required();
  train->add_option("--images", images, "training images")->check(core::whole_in(50, 20000))->capture_default_str();
  train->add_option("--trees", trees, "trees")->check(core::whole_in(1, 16))->capture_default_str();
  train->add_option("--depth", depth, "maximum tree depth")->check(core::whole_in(4, 26))->capture_default_str();
  train->add_option("--seed", seed, "seed of every random draw")->check(core::whole_in(0, std::numeric_limits<std::int64_t>::max()))->capture_default_str();
  bodytrack::ForestTrainOptions fo;
  train->add_option("--pixels", fo.pixels_per_image, "person pixels sampled per shot")->check(core::whole_in(10, 5000))->capture_default_str();
  train->add_option("--candidates", fo.candidate_features, "depth-difference offset pairs tried per node")
      ->check(core::whole_in(1, 20000))
      ->capture_default_str();
  train->add_option("--thresholds", fo.candidate_thresholds, "thresholds tried per offset pair")->check(core::whole_in(1, 1000))->capture_default_str();
  train->add_option("--split-samples", fo.max_split_samples, "samples a node's split is chosen on")
      ->check(core::whole_in(2, 10000000))
      ->capture_default_str();
  int leave_out = 0;
  train->add_option("--leave-out-performer", leave_out,
                    "train without this one of the embedded performers 1-3, for `retrieval --validation-performer` (a validation "
                    "model: the tracker has not seen that performer, as it has not seen performer 4)")
      ->check(core::whole_in(1, 3));
  std::vector<std::string> pose_folders, unseen_pose_folders;
  const char* const poses_help =
      "also pose the training bodies by the clips of this folder (its labels.csv lists them; e.g. build/motion_everyday); repeatable";
  train->add_option("--poses", pose_folders, poses_help)->check(CLI::ExistingDirectory);
  std::string trees_from;
  train->add_option("--trees-from", trees_from, "keep this forest file's trees and only recalibrate them on the shots");
  auto* eval = app.add_subcommand("eval", "measure the tracker on held-out performers and a held-out body");
  eval->add_option("--data", data_arg, "the real-data folder (held-out CMU performers, CesiumMan); without it, $ENGINE_DATA_DIR, else this default")->capture_default_str();
  eval->add_option("--model", model_arg, "the forest file (default: the shipped one)");
  eval->add_option("--count", count, "shots per held-out set")->check(core::whole_in(10, 20000))->capture_default_str();
  eval->add_option("--json", json_out, "also write the figures as JSON");
  bodytrack::TrackerOptions to;
  eval->add_option("--pixel-step", to.pixel_step, "classify every n-th pixel")->check(core::whole_in(1, 8))->capture_default_str();
  eval->add_option("--bandwidth", to.bandwidth_m, "mean shift bandwidth (m)")->check(core::finite_in(0.01, 0.5))->capture_default_str();
  bool no_kinematic = false;
  const char* const no_kinematic_help = "each part's densest mode on its own, not the likeliest skeleton over all parts' modes";
  eval->add_flag("--no-kinematic", no_kinematic, no_kinematic_help);
  bool no_votes = false;
  const char* const no_votes_help = "joints from each part's own pixels, not the leaves' offset votes (the tracker before 2026-12-22)";
  eval->add_flag("--no-votes", no_votes, no_votes_help);
  bool validation = false;
  eval->add_flag("--validation", validation,
                 "measure on the validation set instead: the training performers and bodies, in shots training did not draw "
                 "(where tracker settings are chosen; the held-out sets only report)");
  eval->add_option("--poses", pose_folders, "with --validation: the training poses include this folder's clips, as in `train --poses`")
      ->check(CLI::ExistingDirectory);
  eval->add_option("--unseen-poses", unseen_pose_folders,
                   "with --validation: one more set, the training bodies posed by this folder's clips (poses the model never saw)")
      ->check(CLI::ExistingDirectory);
  auto* shots_cmd = app.add_subcommand("shots", "write a few training shots as PNG (depth, true parts and skeleton)");
  shots_cmd->add_option("--data", data_arg, "the real-data folder; without it, $ENGINE_DATA_DIR, else this default")->capture_default_str();
  shots_cmd->add_option("--out", out, "folder for the PNG files")->required();
  shots_cmd->add_option("--count", count, "shots")->check(core::whole_in(1, 1000))->capture_default_str();
  bool held_out = false;
  shots_cmd->add_flag("--held-out", held_out, "the held-out bodies and performers instead of the training ones");
  bool raw = false;
  shots_cmd->add_flag("--raw", raw, "also each shot's whole depth frame before segmentation (raw_NNN.png)");
  bool track_shots = false;
  shots_cmd->add_flag("--track", track_shots, "also what the tracker makes of each shot: its parts and joints (tracked_NNN.png)");
  shots_cmd->add_option("--model", model_arg, "the forest file for --track (default: the shipped one)");
  auto* retrieval = app.add_subcommand("retrieval", "retrieval from tracked skeletons against the true skeletons of the same windows");
  retrieval->add_option("--data", data_arg, "the real-data folder (CesiumMan); without it, $ENGINE_DATA_DIR, else this default")->capture_default_str();
  retrieval->add_option("--model", model_arg, "the forest file (default: the shipped one)");
  bool tracker_sensor = false;
  retrieval->add_flag("--tracker-sensor", tracker_sensor,
                      "also train the index through a sensor model of this tracker, fitted on the training performers' tracked clips");
  int tracked_copies = 3;
  retrieval->add_option("--tracked-copies", tracked_copies,
                        "the index also trains on its clips as this tracker follows them on depth drawn of this many training bodies "
                        "(as `bodytrack copies --bodies N` and `mosearch index --sensed` make an index for the tracker's queries); 0: "
                        "the simulated sensors only, the protocol before 2026-12-22")
      ->check(core::whole_in(0, 3))
      ->capture_default_str();
  bool varied_copies = false, varied_bodies = false;
  retrieval->add_flag("--varied-copies", varied_copies,
                      "each tracked copy's body with random proportions and girth, as the tracker's training shots draw them");
  retrieval->add_flag("--varied-bodies", varied_bodies,
                      "each queried clip performed by its body with random proportions and girth (people of other builds)");
  double query_distance = 3.0;
  retrieval->add_option("--query-distance", query_distance,
                        "the sensor's distance from the queried performers in metres (the tracked copies are filmed at 3 m)")
      ->check(core::finite_in(1.0, 4.5))
      ->capture_default_str();
  bool retrieval_validation = false;
  retrieval->add_flag("--validation", retrieval_validation,
                      "the validation protocol instead: each of performers 1-3 queried against an index of the other two, "
                      "training bodies only (where settings are chosen; performer 4 only reports)");
  int validation_performer = 0;
  retrieval->add_option("--validation-performer", validation_performer,
                        "with --validation: query only this one of performers 1-3 against the other two (with --model trained "
                        "--leave-out-performer N, the tracker has not seen them either)")
      ->check(core::whole_in(1, 3));
  TrackerSmoothing smoothing;
  retrieval->add_option("--min-cutoff", smoothing.min_cutoff_hz, "One Euro filter: cutoff at rest (Hz)")->check(core::finite_in(0.05, 30.0));
  retrieval->add_option("--beta", smoothing.beta, "One Euro filter: cutoff rise per m/s")->check(core::finite_in(0.0, 100.0));
  retrieval->add_flag("--no-smoothing", smoothing.off, "no temporal filter");
  retrieval->add_flag("--no-kinematic", no_kinematic, no_kinematic_help);
  retrieval->add_flag("--no-votes", no_votes, no_votes_help);
  bool absolute_confidence = false;
  retrieval->add_flag("--absolute-confidence", absolute_confidence,
                      "part confidence against the training bodies' typical part mass, whatever the body's size");
  bool window_scale = false, no_detect = false;
  retrieval->add_flag("--window-scale", window_scale,
                      "measure the body in each query window (as `mosearch query` does) instead of over every frame seen of the "
                      "performer so far (as the engine module does)");
  auto* show = app.add_subcommand("show", "track an OpenNI2 recording (.oni) or device and write each depth frame with the skeleton over it as PNG");
  std::string openni_uri;
  show->add_option("--openni", openni_uri, "an .oni recording or an OpenNI2 device URI")->required();
  show->add_option("--out", out, "folder for the PNG files")->required();
  show->add_option("--model", model_arg, "the forest file (default: the shipped one)");
  const char* no_detect_help =
      "no user detection: a region of a person's size is taken for one whether or not it has moved (by default only once it moves, as the "
      "engine's sensor sources track); the temporal filter and the following of the last body still run";
  show->add_flag("--no-detect", no_detect, no_detect_help);
  retrieval->add_flag("--no-detect", no_detect, no_detect_help);
  std::string retrieval_answers;
  retrieval->add_option("--answers", retrieval_answers, "write each window's answers to this CSV (body,clip,label,start_s,skeleton,first,second,third)");
  auto* copies_cmd = app.add_subcommand(
      "copies", "track motion clips on depth drawn of the training bodies and write each tracked copy as a body stream, for "
                "`mosearch index --sensed DIR` (an index whose queries come from this tracker)");
  std::vector<std::string> copy_inputs, copy_labels;
  copies_cmd->add_option("FILE_OR_DIR", copy_inputs, "motion files or folders, as `mosearch index` takes them")->required();
  copies_cmd->add_option("--labels", copy_labels, "labels.csv (columns file,class[,subject]); repeatable (one file each time)")
      ->allow_extra_args(false);
  copies_cmd->add_option("--out", out, "folder for the copies (one CSV per clip and body)")->required();
  copies_cmd->add_option("--model", model_arg, "the forest file (default: the shipped one)");
  int copy_bodies = 3;
  copies_cmd->add_option("--bodies", copy_bodies, "training bodies each clip is performed by: 1 (the default character at 0.85x), 2 (0.65x, 1.0x) or 3 (all three)")
      ->check(core::whole_in(1, 3))
      ->capture_default_str();
  copies_cmd->add_option("--seed", seed, "seed of the sensor angles and depth noise")
      ->check(core::whole_in(0, std::numeric_limits<std::int64_t>::max()))
      ->capture_default_str();
  int max_frames = 300;
  show->add_option("--frames", max_frames, "at most this many frames")->check(core::whole_in(1, 100000))->capture_default_str();
  bool part_girth = false;
  for (auto* cmd : {train, eval, shots_cmd})
    cmd->add_flag("--part-girth", part_girth,
                  "also vary each bone's own thickness in the training shots and the validation set (not used for the shipped model: docs/BENCHMARKS.md)");
  if (auto rc = engine::core::cli_parse(app, "bodytrack", argc, argv)) return *rc;
  const BodyVariety variety = part_girth ? BodyVariety::proportions_and_girth : BodyVariety::proportions;
  // Paths are checked before any work (a training run takes minutes): none given empty, a --data
  // given is a folder, an output is not a folder, its folder exists, and it is not an input.
  for (const auto* cmd : app.get_subcommands())
    for (const auto* opt : cmd->get_options())
      if (opt->count() > 0 && opt->get_type_size() == 1 && opt->results().size() == 1 && opt->results()[0].empty() &&
          opt->get_name() != "--help")
        die(fmt::format("{}: an empty value", opt->get_name()));
  for (auto* cmd : {train, eval, shots_cmd, retrieval})
    if (cmd->parsed() && cmd->count("--data") > 0 && !fs::is_directory(data_arg))
      die(fmt::format("--data: {} is not a folder", data_arg));
  const auto check_output = [](const std::string& path, const char* option, const std::vector<fs::path>& inputs) {
    if (auto st = core::output_file_check(path, inputs, option); !st) die(st.error().message);
  };
  const auto check_folder = [](const std::string& path, const char* option) {
    std::error_code ec;
    if (fs::exists(path, ec) && !fs::is_directory(path, ec)) die(fmt::format("{}: {} exists and is not a folder", option, path));
  };
  if (train->parsed()) check_output(out, "--out", {fs::path(trees_from)});
  if (train->parsed() && !trees_from.empty())
    for (const char* knob : {"--pixels", "--candidates", "--thresholds", "--split-samples", "--depth", "--trees"})
      if (train->count(knob) > 0) die(fmt::format("{}: not used with --trees-from (its trees are kept as they are)", knob));
  if (eval->parsed() && !json_out.empty()) check_output(json_out, "--json", {fs::path(model_arg), bodytrack::BodyTracker::default_model_path()});
  if (retrieval->parsed() && validation_performer && !retrieval_validation) die("--validation-performer: only with --validation");
  if (train->parsed() && leave_out && !trees_from.empty()) die("--leave-out-performer: not used with --trees-from");
  if (eval->parsed() && !validation && (!pose_folders.empty() || !unseen_pose_folders.empty()))
    die("--poses, --unseen-poses: only with --validation (the held-out sets are fixed)");
  if (part_girth && eval->parsed() && !validation) die("--part-girth: only with --validation (the held-out sets are drawn as they are)");
  if (part_girth && shots_cmd->parsed() && held_out) die("--part-girth: not with --held-out (the held-out bodies are drawn as they are)");
  if (retrieval->parsed() && !retrieval_answers.empty())
    check_output(retrieval_answers, "--answers", {fs::path(model_arg), bodytrack::BodyTracker::default_model_path()});
  if (shots_cmd->parsed() || show->parsed() || copies_cmd->parsed()) check_folder(out, "--out");
  if (copies_cmd->parsed()) {
    // the copies' folder is read whole by `mosearch index --sensed` (every .csv in it): not a
    // clips folder, nor one holding a labels.csv
    std::error_code ec;
    for (const auto& in : copy_inputs) {
      const fs::path holder = fs::is_directory(in, ec) ? fs::path(in) : fs::absolute(in, ec).parent_path();
      if (fs::equivalent(holder, out, ec)) die(fmt::format("--out: {} holds the inputs; the copies need a folder of their own", out));
    }
    if (fs::exists(fs::path(out) / "labels.csv", ec)) die(fmt::format("--out: {} holds a labels.csv; the copies need a folder of their own", out));
    // written whole: copies left from another run (other bodies, model or clips) would be read
    // with these
    std::size_t held = 0;
    if (fs::is_directory(out, ec))
      for (const auto& e : fs::directory_iterator(out, ec)) held += e.path().extension() == ".csv" ? 1 : 0;
    if (held > 0)
      die(fmt::format("--out: {} already holds {} .csv files; give an empty or new folder (`mosearch index --sensed` reads every one)", out, held));
  }
  if (show->parsed()) {
    // the frames written into --out may not replace the recording kept there
    const std::vector<fs::path> inputs{fs::path(openni_uri)};
    const std::vector<std::string_view> written{"depth_*.png"};
    if (auto st = core::refuse_inputs_among_outputs(out, inputs, written); !st) die(st.error().message);
  }
  if (shots_cmd->parsed() && !model_arg.empty() && !track_shots) die("--model: only used with --track");
  if (show->parsed()) {
    // no renderer needed: the depth comes from the sensor
    const fs::path model = model_arg.empty() ? bodytrack::BodyTracker::default_model_path() : fs::path(model_arg);
    bodytrack::TrackerOptions so;
    so.detect_by_motion = !no_detect;  // as the engine's sensor sources track
    auto tracker = must(bodytrack::BodyTracker::load(model, so));
    auto source = must(input::OpenNiDepthSource::open(openni_uri));
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) die(fmt::format("{}: cannot create the folder: {}", out, ec.message()));
    std::vector<bodytrack::DepthFrame> frames;
    int written = 0, bodies = 0;
    // a recording plays at its own pace: step the clock until it ends (or 10 minutes pass)
    for (double now = 0.0; written < max_frames && now < 600.0 && !source->finished(); now += 1.0 / 30.0) {
      frames.clear();
      auto got = source->poll(now, frames);
      if (!got) die(got.error().message);
      for (const auto& f : frames) {
        if (written >= max_frames) break;
        auto body = must(tracker.track(f));
        bodies += body ? 1 : 0;
        if (body) {
          float mean = 0;
          for (float c : body->confidence) mean += c / float(anim::kBodyJoints);
          std::fprintf(stderr, "frame %d: mean joint confidence %.2f\n", written, mean);
        }
        auto png = scene::depth_overlay_image(f, &tracker.view(), body ? &*body : nullptr);
        if (auto st = render::write_png(fs::path(out) / fmt::format("depth_{:04}.png", written), png); !st) die(st.error().message);
        ++written;
      }
    }
    std::printf("%s: %d depth frames, a body in %d of them; PNG in %s\n", source->describe().c_str(), written, bodies, out.c_str());
    return 0;
  }

  // the pose folders' clip lists, before any warning or work (a folder without a labels.csv, or
  // one that lists a missing clip, is one error line)
  const auto extra_poses = pose_folder_clips(pose_folders), unseen_poses = pose_folder_clips(unseen_pose_folders);
  // an explicit --data (checked to be a folder above) wins over ENGINE_DATA_DIR, which wins over
  // the default ../shared/data
  bool data_given = false;
  for (auto* cmd : {train, eval, shots_cmd, retrieval}) data_given = data_given || (cmd->parsed() && cmd->count("--data") > 0);
  std::error_code data_ec;
  const fs::path data = data_given ? fs::weakly_canonical(fs::path(data_arg), data_ec) : core::shared_data_dir(data_arg);
  if (data.empty() && !train->parsed() && !copies_cmd->parsed()) {
    const char* env = std::getenv("ENGINE_DATA_DIR");
    const std::string tried = data_given ? fmt::format("--data {}: {}", data_arg, data_ec.message())
                              : env && *env ? fmt::format("ENGINE_DATA_DIR={} is not a folder", env)
                                            : fmt::format("{} is not a folder; --data or ENGINE_DATA_DIR names one", data_arg);
    std::fprintf(stderr,
                 "bodytrack: warning: no real-data folder (%s): the CMU performers and CesiumMan are left out, so the sets and figures "
                 "are not those of docs/BENCHMARKS.md\n",
                 tried.c_str());
  }
  // the clips to copy, and the model that tracks them, are read before the renderer starts: a
  // missing or damaged one is one error line
  std::optional<std::vector<motion_search::ClipSource>> copy_sources;
  std::optional<bodytrack::BodyTracker> copy_tracker;
  if (copies_cmd->parsed()) {
    std::vector<fs::path> in(copy_inputs.begin(), copy_inputs.end()), lab(copy_labels.begin(), copy_labels.end());
    copy_sources = must(motion_search::load_clip_sources(in, lab));
    const fs::path model = model_arg.empty() ? bodytrack::BodyTracker::default_model_path() : fs::path(model_arg);
    bodytrack::TrackerOptions co;
    co.detect_by_motion = true;  // as the engine's sensor sources track
    copy_tracker = must(bodytrack::BodyTracker::load(model, co));
  }
  // the kept trees are read before the renderer starts (and the minutes of rendering): a missing
  // or damaged file is one error line, with no device opened
  std::optional<bodytrack::PartForest> kept;
  if (train->parsed() && !trees_from.empty()) kept = must(bodytrack::forest_load(trees_from));
  World w;
  w.renderer = must(scene::DepthRenderer::create(bodytrack::DepthIntrinsics::kinect_v1(320, 240), render::renderer_desc_from_environment()));

  if (copies_cmd->parsed()) {
    auto& sources = *copy_sources;
    auto& tracker = *copy_tracker;
    Body def = must(add_body(w, core::assets_dir() / "characters" / "humanoid.glb"));  // the training bodies' character
    std::vector<float> scales;
    for (std::size_t k : copy_bodies_of(copy_bodies)) scales.push_back(scene::kTrackedCopyScales[k]);
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) die(fmt::format("{}: cannot create the folder: {}", out, ec.message()));
    std::mt19937_64 rng(seed + 991);
    std::size_t written = 0, empty = 0;
    std::set<std::string> destinations;
    const bool tty = ::isatty(2) != 0;  // progress on a terminal; a log gets the summary only
    double motion_s = 0;
    const double t0 = core::monotonic_seconds();
    for (std::size_t i = 0; i < sources.size(); ++i) {
      const auto& src = sources[i];
      const fs::path file(src.path);
      const std::string name = src.clip.name.empty() ? file.stem().string() : src.clip.name;
      // a file name of safe characters; the comments name the clip exactly
      std::string base = file.parent_path().filename().string() + "_" + name;
      for (char& ch : base)
        if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_') ch = '_';
      const std::string clip_hash = fmt::format("{:016x}", core::fnv1a64(must(core::read_file(file))));
      auto copies = scene::tracked_copies(*w.renderer, def.handle, *def.rig, "copies:" + src.path + "|" + name, src.clip, tracker, scales, rng, &empty);
      if (!copies) die(fmt::format("{}: {}", src.path, copies.error().message));
      motion_s += src.clip.duration_s() * double(scales.size());
      for (auto& t : *copies) {
        const std::string scale = t.meta_value("scale");
        t.set_meta("source", "bodytrack copies");
        t.set_meta("clip", fs::weakly_canonical(file, ec).string());
        t.set_meta("clip_fnv1a64", clip_hash);  // the file as copied: `--sensed` refuses the copy once it changes
        t.set_meta("animation", name);
        t.set_meta("label", src.label);
        t.set_meta("body", def.name + " x" + scale);
        t.set_meta("fps", "30");
        fs::path dest = fs::path(out) / fmt::format("{}.x{}.csv", base, scale);
        for (int n = 2; !destinations.insert(dest.string()).second; ++n)  // two clips whose safe names agree
          dest = fs::path(out) / fmt::format("{}-{}.x{}.csv", base, n, scale);
        if (auto st = core::write_file_atomic(dest, assets::body_stream_write(t)); !st) die(st.error().message);
        ++written;
      }
      if (tty) std::fprintf(stderr, "\rbodytrack: %zu of %zu clips", i + 1, sources.size());
    }
    if (tty) std::fprintf(stderr, "\n");
    std::printf("wrote %s of %s to %s (%.0f s of motion in %.0f s%s)\n", core::counted(written, "tracked copy", "tracked copies").c_str(),
                core::counted(sources.size(), "clip").c_str(), out.c_str(), motion_s, core::monotonic_seconds() - t0,
                empty ? fmt::format("; {} in which the tracker found nobody, not written", core::counted(empty, "copy", "copies")).c_str() : "");
    return 0;
  }
  if (train->parsed()) {
    if (data.empty()) std::fprintf(stderr, "bodytrack: no real-data folder: training on the embedded library only\n");
    auto bodies = training_bodies(w);
    std::vector<int> performers = kTrainPerformers;
    std::erase(performers, leave_out);
    auto clips = training_clip_files(data, performers, kTrainCmu, extra_poses);
    std::fprintf(stderr, "bodytrack: %zu bodies, %zu clips; rendering %d shots\n", bodies.size(), clips.size(), images);
    auto shots = make_shots(*w.renderer, bodies, clips, images, seed, true, variety);
    bodytrack::ForestTrainOptions o = fo;
    o.trees = trees;
    o.max_depth = depth;
    o.seed = seed;
    if (trees_from.empty()) std::fprintf(stderr, "bodytrack: training %d trees on %zu images\n", trees, shots.images.size());
    auto forest = kept ? std::move(*kept) : must(bodytrack::forest_train(shots.images, o));
    if (auto st = bodytrack::tracker_calibrate(forest, shots.images, shots.joints); !st) die(st.error().message);
    if (auto st = bodytrack::tracker_calibrate_votes(forest, shots.images, shots.joints); !st) die(st.error().message);
    const bodytrack::ForestTrainOptions plain;
    std::string knobs;  // the training options that differ from the defaults, so the provenance names every one
    if (o.pixels_per_image != plain.pixels_per_image) knobs += fmt::format(" --pixels {}", o.pixels_per_image);
    if (o.candidate_features != plain.candidate_features) knobs += fmt::format(" --candidates {}", o.candidate_features);
    if (o.candidate_thresholds != plain.candidate_thresholds) knobs += fmt::format(" --thresholds {}", o.candidate_thresholds);
    if (o.max_split_samples != plain.max_split_samples) knobs += fmt::format(" --split-samples {}", o.max_split_samples);
    for (const auto& f : pose_folders) knobs += fmt::format(" --poses {}", folder_name(f));
    if (leave_out) knobs += fmt::format(" --leave-out-performer {}", leave_out);
    if (kept)  // the trees' own provenance, and how they were calibrated again
      forest.provenance = fmt::format("{}; calibrated again: bodytrack train --trees-from FILE --images {} --seed {}{}", forest.provenance,
                                      images, seed, knobs);
    else
      forest.provenance = fmt::format("bodytrack train --images {} --trees {} --depth {} --seed {}{}; {} bodies, {} clips{}", images,
                                      trees, depth, seed, knobs, bodies.size(), clips.size(), data.empty() ? " (embedded library only)" : "");
    if (auto st = bodytrack::forest_save(out, forest); !st) die(st.error().message);
    std::size_t nodes = 0;
    for (const auto& t : forest.trees) nodes += t.nodes.size();
    std::printf("wrote %s: %zu trees, %zu nodes\n", out.c_str(), forest.trees.size(), nodes);
    return 0;
  }
  if (shots_cmd->parsed()) {
    auto bodies = held_out ? held_out_bodies(w, data) : training_bodies(w);
    auto clips = held_out ? clip_files(data, kTestPerformers, kTestCmu) : clip_files(data, kTrainPerformers, kTrainCmu);
    auto shots = make_shots(*w.renderer, bodies, clips, count, seed, false, held_out ? BodyVariety::as_drawn : variety, raw);  // as training draws them
    std::error_code ec;
    fs::create_directories(out, ec);
    std::optional<bodytrack::BodyTracker> tracker;
    if (track_shots) {
      bodytrack::TrackerOptions sto;
      sto.smooth = false;  // independent shots
      tracker = must(bodytrack::BodyTracker::load(model_arg.empty() ? bodytrack::BodyTracker::default_model_path() : fs::path(model_arg), sto));
    }
    for (std::size_t i = 0; i < shots.images.size(); ++i) {
      // the true parts and joints, drawn as the tracker's own view is
      const auto& im = shots.images[i];
      bodytrack::TrackerView truth;
      truth.width = im.depth.width();
      truth.height = im.depth.height();
      for (auto label : im.labels) truth.parts.push_back(label < bodytrack::kParts ? std::int8_t(label) : std::int8_t(-1));
      anim::BodyFrame joints;
      joints.positions = shots.joints[i];
      joints.confidence.fill(1.0f);
      const auto png = scene::depth_overlay_image(im.depth, &truth, &joints);
      if (auto st = render::write_png(fs::path(out) / fmt::format("shot_{:03}.png", i), png); !st) die(st.error().message);
      if (raw) {
        const auto whole = scene::depth_overlay_image(shots.raw[i], nullptr, &joints);
        if (auto st = render::write_png(fs::path(out) / fmt::format("raw_{:03}.png", i), whole); !st) die(st.error().message);
      }
      if (tracker) {
        tracker->reset();
        auto body = must(tracker->track(im.depth));
        const auto seen = scene::depth_overlay_image(im.depth, &tracker->view(), body ? &*body : nullptr);
        if (auto st = render::write_png(fs::path(out) / fmt::format("tracked_{:03}.png", i), seen); !st) die(st.error().message);
      }
    }
    std::printf("wrote %zu shots to %s\n", shots.images.size(), out.c_str());
    return 0;
  }
  if (retrieval->parsed()) {
    const bool performer_scale = !window_scale;
    const fs::path model = model_arg.empty() ? bodytrack::BodyTracker::default_model_path() : fs::path(model_arg);
    bodytrack::TrackerOptions rto;
    if (smoothing.min_cutoff_hz) rto.smooth_min_cutoff_hz = float(*smoothing.min_cutoff_hz);
    if (smoothing.beta) rto.smooth_beta = float(*smoothing.beta);
    rto.smooth = !smoothing.off;
    rto.kinematic = !no_kinematic;
    rto.offset_votes = !no_votes;
    rto.size_relative_confidence = !absolute_confidence;
    rto.detect_by_motion = !no_detect;  // a clip is a stream of frames, as a sensor's
    auto tracker = must(bodytrack::BodyTracker::load(model, rto));
    const auto sources = must(motion_search::load_clip_sources({core::assets_dir() / "motion" / "clips"}, {core::assets_dir() / "motion" / "labels.csv"}));
    std::string warning;
    const auto shipped = motion_search::shipped_index_settings(&warning);
    if (!warning.empty()) std::fprintf(stderr, "bodytrack: %s\n", warning.c_str());
    std::vector<Body> train_body = training_bodies(w);
    train_body.resize(std::min<std::size_t>(train_body.size(), 3));  // the default character at 0.65x, 0.85x, 1.0x
    std::vector<Body> bodies = train_body;
    if (!retrieval_validation) {  // the held-out bodies only report
      auto test_bodies = held_out_bodies(w, data);
      bodies.insert(bodies.end(), test_bodies.begin(), test_bodies.end());
    }
    // test: performer 4 queried against an index of performers 1-3; validation: each of
    // performers 1-3 in turn queried against an index of the other two (performer 4 never seen)
    const std::vector<std::string> folds = !retrieval_validation ? std::vector<std::string>{"4"}
                                           : validation_performer ? std::vector<std::string>{std::to_string(validation_performer)}
                                                                  : std::vector<std::string>{"1", "2", "3"};
    std::vector<RetrievalCounts> counts(bodies.size());
    std::string answers = "body,clip,label,start_s,skeleton,first,second,third\n";
    // the tracked copies of each indexed clip, made once (validation folds share clips)
    std::map<std::string, std::vector<anim::BodyStream>> tracked_of;
    std::mt19937_64 copy_rng(seed + 991);
    for (std::size_t fold = 0; fold < folds.size(); ++fold) {
      const std::string& query_subject = folds[fold];
      std::vector<motion_search::ClipSource> train_sources;
      std::vector<ClipFile> query_clips;
      std::vector<std::string> query_labels;
      for (const auto& src : sources) {
        if (retrieval_validation && src.subject == "4") continue;  // never seen in validation
        if (src.subject == query_subject) {
          query_clips.push_back({src.path, "lib/" + fs::path(src.path).filename().string()});
          query_labels.push_back(src.label);
        } else {
          train_sources.push_back(src);
        }
      }
      if (query_clips.empty() || train_sources.empty()) die(fmt::format("the embedded library has no performer {} or no others", query_subject));
      auto settings = shipped;
      if (tracker_sensor) {
        // the tracker as a sensor: its output on the indexed performers (default character,
        // 1.0x) against the true joints, fitted like the real recordings' sensor models
        // (anim/sensor_model.hpp)
        Body fit_body = train_body.front();
        fit_body.scale = 1.0f;
        std::vector<anim::BodyStream> tracked, truth;
        std::mt19937_64 rng(seed + 5);
        for (const auto& src : train_sources) {
          ClipFile cf{src.path, "lib/" + fs::path(src.path).filename().string()};
          TrackedClip tc = track_clip(*w.renderer, fit_body, rig_clip_of(*fit_body.rig, cf), rng, tracker);
          tracked.push_back(std::move(tc.tracked));
          truth.push_back(std::move(tc.truth));
        }
        auto model_fit = must(anim::sensor_model_fit(tracked, truth));
        model_fit.name = "bodytrack";
        std::fprintf(stderr, "bodytrack: %s\n", anim::sensor_model_to_text(model_fit).c_str());
        settings.sensor_models.push_back(model_fit);
        settings.sensor_copies += 1;
      }
      if (tracked_copies > 0)
        for (auto& src : train_sources) {
          auto& copies = tracked_of[src.path];
          if (copies.empty())
            for (std::size_t bi : copy_bodies_of(tracked_copies)) {
              Body& tb = train_body[bi];
              ClipFile cf{src.path, "lib/" + fs::path(src.path).filename().string()};
              auto tc = track_clip(*w.renderer, tb, rig_clip_of(*tb.rig, cf), copy_rng, tracker, varied_copies);
              if (!tc.tracked.frames.empty()) copies.push_back(std::move(tc.tracked));  // the tracker found nobody: no copy
            }
          src.sensed = copies;
        }
      auto index = must(motion_search::index_build(std::move(train_sources), settings));
      std::vector<RetrievalCounts> fold_counts;
      retrieval_eval(*w.renderer, bodies, seed + 77 + fold, tracker, index, query_clips, query_labels, performer_scale, fold_counts,
                     retrieval_answers.empty() ? nullptr : &answers, varied_bodies, float(query_distance));
      for (std::size_t i = 0; i < bodies.size(); ++i) counts[i] += fold_counts[i];
    }
    std::printf("| body | windows | true skeleton top-1 | top-3 | tracked from depth top-1 | top-3 | tracked windows with no body | joints within 10 cm | mean joint error cm |\n|---|---|---|---|---|---|---|---|---|\n");
    RetrievalCounts all;
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const auto& c = counts[i];
      std::printf("| %s | %d | %.3f | %.3f | %.3f | %.3f | %d | %.2f | %.1f |\n", bodies[i].name.c_str(), c.windows, double(c.truth_top1) / c.windows,
                  double(c.truth_top3) / c.windows, double(c.tracked_top1) / c.windows, double(c.tracked_top3) / c.windows, c.tracked_failed,
                  c.joints_within / std::max(1.0, c.joints), 100.0 * c.joint_error_sum / std::max(1.0, c.joints));
      all += c;
    }
    std::printf("| all | %d | %.3f | %.3f | %.3f | %.3f | %d |\n", all.windows, double(all.truth_top1) / all.windows,
                double(all.truth_top3) / all.windows, double(all.tracked_top1) / all.windows, double(all.tracked_top3) / all.windows,
                all.tracked_failed);
    std::printf("vote margin of the true label ((its vote - the best other label's) / their sum; mean over windows): true skeletons "
                "%.3f, tracked %.3f\n",
                all.truth_margin / std::max(1, all.windows), all.tracked_margin / std::max(1, all.windows));
    if (!retrieval_answers.empty())
      if (auto st = core::write_file_atomic(retrieval_answers, answers); !st) die(st.error().message);
    return 0;
  }
  // eval
  const fs::path model = model_arg.empty() ? bodytrack::BodyTracker::default_model_path() : fs::path(model_arg);
  to.smooth = false;  // independent shots
  to.kinematic = !no_kinematic;
  auto train_bodies = training_bodies(w);
  to.offset_votes = !no_votes;
  auto tracker = must(bodytrack::BodyTracker::load(model, to));
  std::vector<Body> test_bodies;
  struct Set {
    std::string name;
    std::vector<Body>* bodies;
    std::vector<ClipFile> clips;
    std::uint64_t seed;
    BodyVariety variety;  ///< as drawn, or random proportions (and girths) as training draws them
  };
  std::vector<Set> sets;
  if (validation) {
    sets.push_back({"validation: training performers and bodies, other shots", &train_bodies,
                    training_clip_files(data, kTrainPerformers, kTrainCmu, extra_poses), seed + 5000, variety});
    if (!unseen_pose_folders.empty())
      sets.push_back({"validation: poses the model never saw (--unseen-poses), training bodies", &train_bodies,
                      unseen_poses, seed + 6000, variety});
  } else {
    test_bodies = held_out_bodies(w, data);
    const auto test_clips = clip_files(data, kTestPerformers, kTestCmu);
    sets.push_back({"held-out performers, training bodies", &train_bodies, test_clips, seed + 1000, BodyVariety::as_drawn});
    sets.push_back({"held-out performers, held-out bodies", &test_bodies, test_clips, seed + 1001, BodyVariety::as_drawn});
  }
  std::string json = "{\n  \"model\": \"" + model.filename().string() + "\",\n  \"sets\": [\n";
  for (std::size_t si = 0; si < sets.size(); ++si) {
    // whole frames: the tracker segments each one itself, as it does a sensor's, and a body it
    // does not find counts (every joint 1 m off)
    auto shots = make_shots(*w.renderer, *sets[si].bodies, sets[si].clips, count, sets[si].seed, false, sets[si].variety, false, true);
    std::array<std::array<double, bodytrack::kParts>, bodytrack::kParts> conf{};
    double secs = 0;
    auto s = measure(tracker, shots, &conf, &secs);
    std::printf("\n%s (%zu shots; %.1f frames/s tracking, one core)\n", sets[si].name.c_str(), s.n, double(s.n) / secs);
    std::printf("bodies not found: %zu of %zu shots (%d in which the person segmentation alone finds nobody)\n", s.lost, s.n, shots.unsegmented);
    std::printf("| joint | mean error cm | within 10 cm | on the other side | pixels labelled right |\n|---|---|---|---|---|\n");
    double all_err = 0, all_within = 0, all_swapped = 0, all_right = 0, all_pixels = 0;
    json += fmt::format("    {{\"name\": \"{}\", \"shots\": {}, \"bodies_not_found\": {}, \"joints\": {{", sets[si].name, s.n, s.lost);
    for (int j = 0; j < bodytrack::kParts; ++j) {
      double row = 0;
      for (double v : conf[std::size_t(j)]) row += v;
      double right = row > 0 ? conf[std::size_t(j)][std::size_t(j)] / row : 0;
      all_right += conf[std::size_t(j)][std::size_t(j)];
      all_pixels += row;
      double err = 100.0 * s.err_sum[std::size_t(j)] / double(s.n), within = s.within[std::size_t(j)] / double(s.n);
      double swapped = s.swapped[std::size_t(j)] / double(s.n);
      all_err += err;
      all_within += within;
      all_swapped += swapped;
      std::printf("| %s | %.1f | %.2f | %.2f | %.2f |\n", std::string(anim::body_joint_name(std::size_t(j))).c_str(), err, within, swapped, right);
      json += fmt::format("{}\"{}\": {{\"error_cm\": {:.2f}, \"within_10cm\": {:.3f}, \"other_side\": {:.3f}, \"parts_right\": {:.3f}}}",
                          j ? ", " : "", anim::body_joint_name(std::size_t(j)), err, within, swapped, right);
    }
    std::printf("| all | %.1f | %.2f | %.2f | %.2f |\n", all_err / bodytrack::kParts, all_within / bodytrack::kParts, all_swapped / bodytrack::kParts,
                all_right / std::max(1.0, all_pixels));
    double median_cm = 0;
    if (!s.errors.empty()) {
      std::nth_element(s.errors.begin(), s.errors.begin() + std::ptrdiff_t(s.errors.size() / 2), s.errors.end());
      median_cm = 100.0 * s.errors[s.errors.size() / 2];
    }
    std::printf("median joint error %.1f cm\n", median_cm);
    std::printf("| joint confidence | joints | within 10 cm |\n|---|---|---|\n");
    json += "}, \"by_confidence\": [";
    for (std::size_t b = 0; b < JointStats::kConfBins; ++b) {
      const double lo = double(b) / JointStats::kConfBins, hi = double(b + 1) / JointStats::kConfBins;
      const double share = s.conf_joints[b] > 0 ? s.conf_within[b] / s.conf_joints[b] : 0.0;
      std::printf("| %.2f-%.2f | %.0f | %.2f |\n", lo, hi, s.conf_joints[b], share);
      json += fmt::format("{}{{\"from\": {:.2f}, \"to\": {:.2f}, \"joints\": {:.0f}, \"within_10cm\": {:.3f}}}", b ? ", " : "", lo, hi,
                          s.conf_joints[b], share);
    }
    json += "]";
    // by body: which shape the forest generalises to and which it does not
    json += ", \"bodies\": {";
    for (std::size_t b = 0; b < sets[si].bodies->size(); ++b) {
      double sum = 0, n = 0;
      for (std::size_t i = 0; i < shots.body.size(); ++i)
        if (shots.body[i] == b) sum += s.shot_within[i], n += 1;
      // where this rig puts its joints against where the tracker (trained on the default
      // character) does: each joint's mean error on this body, in the performer's frame, over the
      // shots where it is within 30 cm; then the share within 10 cm with that offset taken away
      std::vector<glm::dvec3> offset(std::size_t(bodytrack::kParts));
      std::vector<double> counted(std::size_t(bodytrack::kParts));
      for (std::size_t i = 0; i < shots.body.size(); ++i)
        if (shots.body[i] == b && !s.local_error[i].empty())
          for (std::size_t j = 0; j < offset.size(); ++j)
            if (glm::length(s.local_error[i][j]) < 0.3f) offset[j] += glm::dvec3(s.local_error[i][j]), counted[j] += 1;
      std::size_t largest = 0;
      for (std::size_t j = 0; j < offset.size(); ++j) {
        if (counted[j] > 0) offset[j] /= counted[j];
        if (glm::length(offset[j]) > glm::length(offset[largest])) largest = j;
      }
      double placed = 0;
      for (std::size_t i = 0; i < shots.body.size(); ++i)
        if (shots.body[i] == b && !s.local_error[i].empty())
          for (std::size_t j = 0; j < offset.size(); ++j) placed += glm::length(glm::dvec3(s.local_error[i][j]) - offset[j]) < 0.10 ? 1.0 : 0.0;
      placed /= std::max(1.0, n * double(bodytrack::kParts));
      const auto& big = offset[largest];
      std::printf("%s: %.2f of joints within 10 cm (%.0f shots); %.2f with each joint's mean offset on this body taken away (the rig's own "
                  "joint placement; the largest: %s %.1f cm, %+.1f left %+.1f up %+.1f forward)\n",
                  (*sets[si].bodies)[b].name.c_str(), n > 0 ? sum / n : 0.0, n, placed, std::string(anim::body_joint_name(largest)).c_str(),
                  100 * glm::length(big), 100 * big.x, 100 * big.y, 100 * big.z);
      json += fmt::format("{}\"{}\": {{\"shots\": {:.0f}, \"within_10cm\": {:.3f}, \"within_10cm_placement_removed\": {:.3f}}}", b ? ", " : "",
                          (*sets[si].bodies)[b].name, n, n > 0 ? sum / n : 0.0, placed);
    }
    // the confusion of parts: row = the true part, column = the most likely one, shares of the row
    json += "}, \"confusion\": [";
    for (int a = 0; a < bodytrack::kParts; ++a) {
      double row = 0;
      for (double v : conf[std::size_t(a)]) row += v;
      json += a ? ", [" : "[";
      for (int b = 0; b < bodytrack::kParts; ++b)
        json += fmt::format("{}{:.3f}", b ? ", " : "", row > 0 ? conf[std::size_t(a)][std::size_t(b)] / row : 0.0);
      json += "]";
    }
    json += "]";
    json += fmt::format(", \"mean_error_cm\": {:.2f}, \"median_error_cm\": {:.2f}, \"within_10cm\": {:.3f}, \"parts_right\": {:.3f}, \"frames_per_s\": {:.1f}}}{}\n",
                        all_err / bodytrack::kParts, median_cm, all_within / bodytrack::kParts, all_right / std::max(1.0, all_pixels),
                        double(s.n) / secs, si + 1 < sets.size() ? "," : "");
  }
  json += "  ]\n}\n";
  if (!json_out.empty())
    if (auto st = core::write_file_atomic(json_out, json); !st) die(st.error().message);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return engine::core::guarded_main("bodytrack", [&] { return run(argc, argv); });
}
