#include <motion_search/feature_layout.hpp>

#include <engine/core/assert.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace motion_search {
namespace {

using J = BodyJoint;
constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

std::array<FeatureDef, kFrameFeatures> build_frame_table() {
  std::array<FeatureDef, kFrameFeatures> t{};
  std::size_t i = 0;
  auto add = [&](std::string name, std::vector<J> joints, std::vector<Part> parts) {
    t[i].name = std::move(name);
    t[i].kind = FeatureKind::mean;
    t[i].frame_feature = int(i);
    t[i].joints = std::move(joints);
    t[i].parts = std::move(parts);
    ++i;
  };
  // Position (15): 3 + 3 + 3 + 3 + 3
  for (const char* axis : {"x", "y", "z"}) add(std::string("lhand_pos_") + axis, {J::left_hand, J::left_shoulder}, {Part::left_arm});
  for (const char* axis : {"x", "y", "z"}) add(std::string("rhand_pos_") + axis, {J::right_hand, J::right_shoulder}, {Part::right_arm});
  for (const char* axis : {"x", "y", "z"}) add(std::string("lfoot_pos_") + axis, {J::left_foot, J::left_hip}, {Part::left_leg});
  for (const char* axis : {"x", "y", "z"}) add(std::string("rfoot_pos_") + axis, {J::right_foot, J::right_hip}, {Part::right_leg});
  for (const char* axis : {"x", "y", "z"}) add(std::string("head_pos_") + axis, {J::head, J::neck}, {Part::head});
  // Distance (4)
  add("hand_hand", {J::left_hand, J::right_hand}, {Part::left_arm, Part::right_arm});
  add("foot_foot", {J::left_foot, J::right_foot}, {Part::left_leg, Part::right_leg});
  add("elbow_elbow", {J::left_elbow, J::right_elbow}, {Part::left_arm, Part::right_arm});
  add("knee_knee", {J::left_knee, J::right_knee}, {Part::left_leg, Part::right_leg});
  // Tilt (6)
  add("chest_tilt", {J::torso, J::neck}, {Part::torso});
  add("head_tilt", {J::neck, J::head}, {Part::head});
  add("lhand_tilt", {J::left_elbow, J::left_hand}, {Part::left_arm});
  add("rhand_tilt", {J::right_elbow, J::right_hand}, {Part::right_arm});
  add("lfoot_tilt", {J::left_knee, J::left_foot}, {Part::left_leg});
  add("rfoot_tilt", {J::right_knee, J::right_foot}, {Part::right_leg});
  ENGINE_ASSERT(i == kPaperFrameFeatures, "the paper's frame feature table has 25 entries");
  // Ours (12): elbows relative to their shoulder, knees relative to their hip
  for (const char* axis : {"x", "y", "z"}) add(std::string("lelbow_pos_") + axis, {J::left_elbow, J::left_shoulder}, {Part::left_arm});
  for (const char* axis : {"x", "y", "z"}) add(std::string("relbow_pos_") + axis, {J::right_elbow, J::right_shoulder}, {Part::right_arm});
  for (const char* axis : {"x", "y", "z"}) add(std::string("lknee_pos_") + axis, {J::left_knee, J::left_hip}, {Part::left_leg});
  for (const char* axis : {"x", "y", "z"}) add(std::string("rknee_pos_") + axis, {J::right_knee, J::right_hip}, {Part::right_leg});
  ENGINE_ASSERT(i == kFrameFeatures, "frame feature table size");
  return t;
}

constexpr std::array<J, 5> kEffectors = {J::head, J::left_hand, J::right_hand, J::left_foot, J::right_foot};
constexpr std::array<Part, 5> kEffectorParts = {Part::head, Part::left_arm, Part::right_arm, Part::left_leg, Part::right_leg};

std::vector<FeatureDef> build_table(Layout layout) {
  const auto& all = frame_feature_table();
  const std::size_t per_frame = layout == Layout::limbs ? kFrameFeatures : kPaperFrameFeatures;
  std::vector<FeatureDef> base(all.begin(), all.begin() + long(per_frame));
  std::vector<FeatureDef> t(base.begin(), base.end());
  if (layout == Layout::paper) return t;
  for (const auto& b : base) {
    FeatureDef d = b;
    d.kind = FeatureKind::stddev;
    d.name = b.name + "_std";
    t.push_back(d);
  }
  for (const auto& b : base) {
    FeatureDef d = b;
    d.kind = FeatureKind::trend;
    d.name = b.name + "_trend";
    t.push_back(d);
  }
  for (std::size_t k = 0; k < kEffectors.size(); ++k) {
    FeatureDef d;
    d.kind = FeatureKind::speed;
    d.name = std::string(engine::anim::body_joint_name(kEffectors[k])) + "_speed";
    d.speed_joint = int(kEffectors[k]);
    d.joints = {kEffectors[k], J::torso};
    d.parts = {kEffectorParts[k]};
    t.push_back(d);
  }
  if (layout == Layout::limbs) {
    // which way each end effector moves: a punch goes forward, a wave sideways, a raise up
    for (std::size_t k = 0; k < kEffectors.size(); ++k)
      for (int axis = 0; axis < 3; ++axis) {
        FeatureDef d;
        d.kind = FeatureKind::speed;
        d.name = fmt::format("{}_speed_{}", engine::anim::body_joint_name(kEffectors[k]), "xyz"[axis]);
        d.speed_joint = int(kEffectors[k]);
        d.speed_axis = axis;
        d.joints = {kEffectors[k], J::torso};
        d.parts = {kEffectorParts[k]};
        t.push_back(d);
      }
  }
  return t;
}

float median(std::vector<float>& v) {
  if (v.empty()) return kNan;
  auto mid = v.begin() + long(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

bool joint_present(const BodyFrame& f, BodyJoint j) {
  const auto& p = f[j];
  return f.conf(j) > 0.0f && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

bool frame_has_body(const BodyFrame& f) {
  int seen = 0;
  for (std::size_t j = 0; j < kBodyJoints; ++j) seen += joint_present(f, BodyJoint(j));
  return seen >= kBodyMinJoints;
}

std::string_view part_name(Part p) {
  constexpr std::array<std::string_view, kParts> names = {"head", "torso", "left_arm", "right_arm", "left_leg", "right_leg"};
  return names[std::size_t(p)];
}

std::optional<Part> part_parse(std::string_view name) {
  for (std::size_t i = 0; i < kParts; ++i)
    if (part_name(Part(i)) == name) return Part(i);
  return std::nullopt;
}

std::string_view layout_name(Layout l) { return l == Layout::paper ? "paper" : l == Layout::motion ? "motion" : "limbs"; }
std::optional<Layout> layout_parse(std::string_view s) {
  for (Layout l : {Layout::paper, Layout::motion, Layout::limbs})
    if (layout_name(l) == s) return l;
  return std::nullopt;
}

Normalise layout_normalise(Layout layout) { return layout == Layout::limbs ? Normalise::limbs : Normalise::height; }

const std::array<FeatureDef, kFrameFeatures>& frame_feature_table() {
  static const auto table = build_frame_table();
  return table;
}

const std::vector<FeatureDef>& feature_table(Layout layout) {
  static const auto paper = build_table(Layout::paper);
  static const auto motion = build_table(Layout::motion);
  static const auto limbs = build_table(Layout::limbs);
  return layout == Layout::paper ? paper : layout == Layout::motion ? motion : limbs;
}

namespace {
// Body proportions used only to fill a length that is never seen from one that is, as fractions
// of the head-to-foot height that stream_body_height measures (medians of the CMU, Bandai and
// Kinect skeletons in ../shared/data: legs 0.55-0.62, arms 0.32-0.38, upper arm 0.15-0.22,
// thigh 0.26-0.35, neck-head 0.05-0.17).
constexpr double kLegPerHeight = 0.58, kArmPerHeight = 0.35, kUpperArmPerArm = 0.57, kThighPerLeg = 0.49,
                 kHeadPerHeight = 0.12, kTrunkPerHeight = 0.30;
constexpr float kTracked = 0.5f;  ///< NiTE's 'inferred' is 0.5: lengths prefer frames better than that

// Which joints of each frame are present (bit j: conf > 0 and a finite position), computed once
// per body_scale_estimate / stream_body_height call.
using Presence = std::uint16_t;
Presence presence(const BodyFrame& f) {
  Presence m = 0;
  for (std::size_t j = 0; j < kBodyJoints; ++j) m = Presence(m | (Presence(joint_present(f, J(j))) << j));
  return m;
}
constexpr Presence bit(J j) { return Presence(Presence(1) << std::size_t(j)); }

// Per-thread buffers of the body-size estimate, reused between calls (a warm query allocates none).
struct ScaleScratch {
  std::vector<Presence> mask;
  std::vector<float> good, any;
};
ScaleScratch& scale_scratch() {
  thread_local ScaleScratch s;
  return s;
}
void fill_presence(std::span<const BodyFrame> frames, std::vector<Presence>& mask) {
  mask.resize(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) mask[i] = presence(frames[i]);
}

// Median length of a - b over frames where both are present, preferring tracked frames.
double segment_length(std::span<const BodyFrame> frames, std::span<const Presence> mask, J a, J b) {
  auto& sc = scale_scratch();
  auto& good = sc.good;
  auto& any = sc.any;
  good.clear();
  any.clear();
  const Presence both = Presence(bit(a) | bit(b));
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if ((mask[i] & both) != both) continue;
    const auto& f = frames[i];
    float len = glm::length(f[a] - f[b]);
    if (!(len > 1e-4f)) continue;
    any.push_back(len);
    if (f.conf(a) >= kTracked && f.conf(b) >= kTracked) good.push_back(len);
  }
  // a few tracked frames are worth more than many inferred ones
  if (good.size() >= 3 || (good.size() > 0 && good.size() * 4 >= any.size())) return median(good);
  return any.empty() ? kNan : median(any);
}

double first_finite(std::initializer_list<double> v) {
  for (double x : v)
    if (std::isfinite(x) && x > 0) return x;
  return kNan;
}

// The paper's height chain: head-neck + neck-torso + torso-hip centre + mean leg; NaN when a piece is never seen.
double chain_height(std::span<const BodyFrame> frames, std::span<const Presence> mask) {
  auto& lengths = scale_scratch().good;
  auto bone = [&](J a, J b) {
    lengths.clear();
    const Presence both = Presence(bit(a) | bit(b));
    for (std::size_t i = 0; i < frames.size(); ++i)
      if ((mask[i] & both) == both) lengths.push_back(glm::length(frames[i][a] - frames[i][b]));
    return median(lengths);
  };
  lengths.clear();
  const Presence trunk_joints = Presence(bit(J::torso) | bit(J::left_hip) | bit(J::right_hip));
  for (std::size_t i = 0; i < frames.size(); ++i)
    if ((mask[i] & trunk_joints) == trunk_joints) {
      const auto& f = frames[i];
      lengths.push_back(glm::length(f[J::torso] - 0.5f * (f[J::left_hip] + f[J::right_hip])));
    }
  const float t = median(lengths);
  float head = bone(J::head, J::neck), neck = bone(J::neck, J::torso);
  float leg_l = bone(J::left_hip, J::left_knee) + bone(J::left_knee, J::left_foot);
  float leg_r = bone(J::right_hip, J::right_knee) + bone(J::right_knee, J::right_foot);
  float leg = std::isfinite(leg_l) && std::isfinite(leg_r) ? 0.5f * (leg_l + leg_r) : std::isfinite(leg_l) ? leg_l : leg_r;
  double h = double(head) + double(neck) + double(t) + double(leg);
  return std::isfinite(h) && h > 0.1 ? h : kNan;
}

engine::core::Result<BodyScale> body_scale_from(std::span<const BodyFrame> frames, std::span<const Presence> mask) {
  BodyScale s;
  for (Presence m : mask) s.frames_used += std::popcount(m) >= kBodyMinJoints;
  const std::array<J, 2> sh = {J::left_shoulder, J::right_shoulder}, el = {J::left_elbow, J::right_elbow},
                         ha = {J::left_hand, J::right_hand}, hi = {J::left_hip, J::right_hip},
                         kn = {J::left_knee, J::right_knee}, fo = {J::left_foot, J::right_foot};
  std::array<double, 2> fore{}, shank{};
  for (int k = 0; k < 2; ++k) {
    s.upper_arm[k] = segment_length(frames, mask, sh[k], el[k]);
    fore[k] = segment_length(frames, mask, el[k], ha[k]);
    s.thigh[k] = segment_length(frames, mask, hi[k], kn[k]);
    shank[k] = segment_length(frames, mask, kn[k], fo[k]);
  }
  for (int k = 0; k < 2; ++k) {  // one side seen: the other is the same length
    s.upper_arm[k] = first_finite({s.upper_arm[k], s.upper_arm[1 - k]});
    fore[k] = first_finite({fore[k], fore[1 - k]});
    s.thigh[k] = first_finite({s.thigh[k], s.thigh[1 - k]});
    shank[k] = first_finite({shank[k], shank[1 - k]});
  }
  double trunk = first_finite({segment_length(frames, mask, J::neck, J::torso) * 2.0,
                               segment_length(frames, mask, J::left_shoulder, J::left_hip),
                               segment_length(frames, mask, J::right_shoulder, J::right_hip)});
  s.head = segment_length(frames, mask, J::neck, J::head);
  double h = chain_height(frames, mask);
  for (int k = 0; k < 2; ++k) {
    s.arm[k] = s.upper_arm[k] + fore[k];
    s.leg[k] = s.thigh[k] + shank[k];
  }
  double arm = first_finite({0.5 * (s.arm[0] + s.arm[1])}), leg = first_finite({0.5 * (s.leg[0] + s.leg[1])});
  if (!std::isfinite(h)) h = first_finite({leg / kLegPerHeight, arm / kArmPerHeight, trunk / kTrunkPerHeight});
  if (!std::isfinite(h) || h < 0.2)
    return engine::core::fail(engine::core::ErrorCode::invalid_argument,
                              "no usable body: no arm, leg or trunk is ever tracked in these {} frames", frames.size());
  s.height = h;
  // limbs never seen: from the height (their features are missing anyway; the length only scales them)
  for (int k = 0; k < 2; ++k) {
    if (!std::isfinite(s.arm[k]))
      s.arm[k] = std::isfinite(s.upper_arm[k]) ? s.upper_arm[k] / kUpperArmPerArm : first_finite({arm, h * kArmPerHeight});
    if (!std::isfinite(s.leg[k]))
      s.leg[k] = std::isfinite(s.thigh[k]) ? s.thigh[k] / kThighPerLeg : first_finite({leg, h * kLegPerHeight});
    if (!std::isfinite(s.upper_arm[k])) s.upper_arm[k] = s.arm[k] * kUpperArmPerArm;
    if (!std::isfinite(s.thigh[k])) s.thigh[k] = s.leg[k] * kThighPerLeg;
  }
  if (!std::isfinite(s.head)) s.head = h * kHeadPerHeight;
  return s;
}
}  // namespace

engine::core::Result<BodyScale> body_scale_estimate(std::span<const BodyFrame> frames) {
  auto& mask = scale_scratch().mask;
  fill_presence(frames, mask);
  return body_scale_from(frames, mask);
}

BodyScale body_scale_mirror(const BodyScale& s) {
  BodyScale m = s;
  for (auto* a : {&m.arm, &m.leg, &m.upper_arm, &m.thigh}) std::swap((*a)[0], (*a)[1]);
  return m;
}

engine::core::Result<double> stream_body_height(std::span<const BodyFrame> frames) {
  auto& mask = scale_scratch().mask;
  fill_presence(frames, mask);
  double h = chain_height(frames, mask);
  if (std::isfinite(h)) return h;
  auto scale = body_scale_from(frames, mask);
  if (!scale) return engine::core::unexpected(scale.error());
  return scale->height;
}

namespace {
// The two joints of each per-frame feature (the table's `joints`: a, b), as plain values.
struct JointPair {
  J a, b;
};
std::array<JointPair, kFrameFeatures> build_pairs() {
  std::array<JointPair, kFrameFeatures> p{};
  const auto& t = frame_feature_table();
  for (std::size_t k = 0; k < kFrameFeatures; ++k) {
    ENGINE_ASSERT(t[k].joints.size() == 2, "each per-frame feature depends on two joints");
    p[k] = {t[k].joints[0], t[k].joints[1]};
  }
  return p;
}
const std::array<JointPair, kFrameFeatures>& joint_pairs() {
  static const auto p = build_pairs();
  return p;
}
}  // namespace

FrameFeatures frame_features(std::span<const BodyFrame> frames, double height_m) {
  BodyScale s;
  s.height = height_m;
  return frame_features(frames, s, Normalise::height);
}

FrameFeatures frame_features(std::span<const BodyFrame> frames, const BodyScale& scale, Normalise normalise) {
  FrameFeatures ff;
  frame_features_into(ff, frames, scale, normalise);
  return ff;
}

void frame_features_into(FrameFeatures& ff, std::span<const BodyFrame> frames, const BodyScale& scale, Normalise normalise) {
  const std::size_t n = frames.size();
  ff.values.resize(n, kFrameFeatures, kNan);
  ff.confidence.resize(n, kFrameFeatures, 0.0f);
  ff.joint_conf.resize(n, kBodyJoints, 0.0f);
  ff.effectors.resize(n, kEffectors.size(), glm::vec3(kNan));
  ff.times.resize(n);
  ff.weights.resize(n);
  ff.normalise = normalise;
  const float inv_h = float(1.0 / scale.height);
  // the length each per-frame feature is divided by, and each effector's
  std::array<float, kFrameFeatures> inv_len{};
  std::array<float, 5> inv_eff{};
  inv_len.fill(inv_h);
  inv_eff.fill(inv_h);
  if (normalise == Normalise::limbs) {
    const float arm_l = float(scale.arm[0]), arm_r = float(scale.arm[1]), leg_l = float(scale.leg[0]), leg_r = float(scale.leg[1]);
    for (int a = 0; a < 3; ++a) {
      inv_len[std::size_t(0 + a)] = 1.0f / arm_l;
      inv_len[std::size_t(3 + a)] = 1.0f / arm_r;
      inv_len[std::size_t(6 + a)] = 1.0f / leg_l;
      inv_len[std::size_t(9 + a)] = 1.0f / leg_r;
      inv_len[std::size_t(12 + a)] = float(1.0 / scale.head);
      inv_len[std::size_t(25 + a)] = float(1.0 / scale.upper_arm[0]);
      inv_len[std::size_t(28 + a)] = float(1.0 / scale.upper_arm[1]);
      inv_len[std::size_t(31 + a)] = float(1.0 / scale.thigh[0]);
      inv_len[std::size_t(34 + a)] = float(1.0 / scale.thigh[1]);
    }
    inv_len[15] = inv_len[17] = 1.0f / (arm_l + arm_r);  // hand-hand, elbow-elbow
    inv_len[16] = inv_len[18] = 1.0f / (leg_l + leg_r);  // foot-foot, knee-knee
    inv_eff = {2.0f / (arm_l + arm_r), 1.0f / arm_l, 1.0f / arm_r, 1.0f / leg_l, 1.0f / leg_r};
  }
  const auto& pairs = joint_pairs();
  const std::size_t stride = ff.values.cols();
  glm::vec3 right(1, 0, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const BodyFrame& f = frames[i];
    ff.times[i] = f.time_s;
    ff.weights[i] = f.weight;
    const Presence here = presence(f);
    float* jc = ff.joint_conf.data() + i * kBodyJoints;
    for (std::size_t j = 0; j < kBodyJoints; ++j) jc[j] = (here >> j) & 1u ? f.confidence[j] : 0.0f;
    auto has = [&](J j) { return (here & bit(j)) != 0; };
    // Heading from hips and shoulders (whichever are there); kept from the last frame otherwise.
    glm::vec3 r(0.0f);
    if (has(J::left_hip) && has(J::right_hip)) r += f[J::right_hip] - f[J::left_hip];
    if (has(J::left_shoulder) && has(J::right_shoulder)) r += f[J::right_shoulder] - f[J::left_shoulder];
    r.y = 0.0f;
    if (glm::length(r) > 1e-4f) right = glm::normalize(r);
    const glm::vec3 fwd = glm::cross(glm::vec3(0, 1, 0), right);
    auto body = [&](glm::vec3 v) { return glm::vec3(glm::dot(v, right), v.y, glm::dot(v, fwd)); };
    auto tilt = [](glm::vec3 v) {
      float len = glm::length(v);
      return len > 1e-6f ? std::acos(std::clamp(v.y / len, -1.0f, 1.0f)) : kNan;
    };
    float* values = ff.values.data() + i * stride;
    float* conf = ff.confidence.data() + i * stride;
    for (std::size_t k = 0; k < kFrameFeatures;) {
      const J a = pairs[k].a, b = pairs[k].b;
      const bool ok = has(a) && has(b);
      // the confidence is the minimum of the joints' (and of 1)
      const float c = std::min(std::min(1.0f, f.conf(a)), f.conf(b));
      if (k < 15 || k >= kPaperFrameFeatures) {
        // position: three features (x, y, z) from one body-frame vector
        if (ok) {
          const glm::vec3 v = body(f[a] - f[b]);
          for (std::size_t axis = 0; axis < 3; ++axis) {
            values[k + axis] = v[int(axis)] * inv_len[k + axis];
            conf[k + axis] = c;
          }
        }
        k += 3;
        continue;
      }
      if (ok) {
        conf[k] = c;
        // distance, or tilt: angle between +y and (second - first) for torso->neck, neck->head,
        // elbow->hand, knee->foot
        values[k] = k < 19 ? glm::length(f[a] - f[b]) * inv_len[k] : tilt(f[b] - f[a]);
      }
      ++k;
    }
    if (has(J::torso))
      for (std::size_t e = 0; e < kEffectors.size(); ++e)
        if (has(kEffectors[e])) ff.effectors(i, e) = body(f[kEffectors[e]] - f[J::torso]) * inv_eff[e];
  }
}

std::array<float, kBodyJoints> window_joint_confidence(const FrameFeatures& ff, std::size_t first, std::size_t count) {
  std::array<float, kBodyJoints> out{};
  if (count == 0) return out;
  for (std::size_t i = first; i < first + count; ++i) {
    const float* row = ff.joint_conf.data() + i * kBodyJoints;
    for (std::size_t j = 0; j < kBodyJoints; ++j) out[j] += row[j];
  }
  for (auto& c : out) c /= float(count);
  return out;
}

namespace {
// Per-thread buffers of window_features, reused between calls (a warm query allocates none).
struct WindowScratch {
  std::vector<float> w;
  std::vector<glm::vec3> filtered;
};
WindowScratch& window_scratch() {
  thread_local WindowScratch s;
  return s;
}
}  // namespace

void window_features(std::span<float> out_values, std::span<float> out_conf, const FrameFeatures& ff, std::size_t first,
                     std::size_t count, const WindowOptions& options) {
  const auto& table = feature_table(options.layout);
  ENGINE_ASSERT(out_values.size() == table.size() && out_conf.size() == table.size(), "window_features: output size");
  ENGINE_ASSERT(first + count <= ff.times.size() && count > 0, "window_features: window out of range");
  ENGINE_ASSERT(ff.normalise == layout_normalise(options.layout), "window_features: frame features normalised for another layout");
  auto& scratch = window_scratch();
  const double t0 = ff.times[first];
  // time weight of each frame (eq. 3): interval weight if inside one, else the stream's weight
  auto& w = scratch.w;
  w.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    double t = ff.times[first + i] - t0;
    float wi = ff.weights[first + i];
    for (const auto& tc : options.time_confidence)
      if (t >= tc.begin_s && t <= tc.end_s) wi = tc.weight;
    w[i] = wi;
  }
  const std::size_t half = count / 2;
  const std::size_t per_frame = options.layout == Layout::limbs ? kFrameFeatures : kPaperFrameFeatures;
  const std::size_t stride = ff.values.cols();
  const float* values = ff.values.data() + first * stride;
  const float* confidence = ff.confidence.data() + first * stride;
  // One walk along the frames (rows) for every feature's sums; each sum still adds its frames in
  // time order, so the results are those of one feature at a time.
  // Missing values add exactly 0 (a sum of non-negative weights never is -0), so the loops have
  // no branch and vectorise.
  alignas(16) std::array<double, kFrameFeatures> sw{}, swv{}, sw1{}, swv1{}, sw2{}, swv2{}, sc{};
  auto sums = [&](std::size_t lo, std::size_t hi, double* __restrict sw_half, double* __restrict swv_half) {
    double* __restrict sw_all = sw.data();
    double* __restrict swv_all = swv.data();
    double* __restrict sc_all = sc.data();
    for (std::size_t i = lo; i < hi; ++i) {
      const float* __restrict v_row = values + i * stride;
      const float* __restrict c_row = confidence + i * stride;
      const float wi = w[i];
      for (std::size_t k = 0; k < per_frame; ++k) {
        sc_all[k] += c_row[k];
        const float v = v_row[k];
        const bool finite = std::fabs(v) <= std::numeric_limits<float>::max();
        const float wk = finite ? wi : 0.0f;
        const float wv = finite ? wi * v : 0.0f;
        sw_all[k] += wk;
        swv_all[k] += wv;
        sw_half[k] += wk;
        swv_half[k] += wv;
      }
    }
  };
  sums(0, half, sw1.data(), swv1.data());
  sums(half, count, sw2.data(), swv2.data());
  struct Stats {
    double mean = 0, stddev = 0, trend = 0, conf = 0;
    bool valid = false;
  };
  std::array<Stats, kFrameFeatures> stats{};
  for (std::size_t k = 0; k < per_frame; ++k) {
    Stats& s = stats[k];
    s.conf = sc[k] / double(count);
    if (options.literal_eq3) {
      // p~ = mean - sum_j (1 - w_j) * mean over interval j   (the printed, unnormalised form)
      double plain_sum = 0;
      std::size_t plain_n = 0;
      for (std::size_t i = 0; i < count; ++i) {
        float v = values[i * stride + k];
        if (std::isfinite(v)) plain_sum += v, ++plain_n;
      }
      if (plain_n == 0) continue;
      s.mean = plain_sum / double(plain_n);
      for (const auto& tc : options.time_confidence) {
        double isum = 0;
        std::size_t in = 0;
        for (std::size_t i = 0; i < count; ++i) {
          double t = ff.times[first + i] - t0;
          float v = values[i * stride + k];
          if (t >= tc.begin_s && t <= tc.end_s && std::isfinite(v)) isum += v, ++in;
        }
        if (in > 0) s.mean -= (1.0 - tc.weight) * isum / double(in);
      }
      s.valid = true;
    } else {
      if (sw[k] <= 0) continue;
      s.mean = swv[k] / sw[k];
      s.valid = true;
    }
    s.trend = (sw1[k] > 0 && sw2[k] > 0) ? swv2[k] / sw2[k] - swv1[k] / sw1[k] : 0.0;
  }
  const bool spread = options.layout != Layout::paper;  // the paper layout has no stddev features
  if (spread) {
    std::array<double, kFrameFeatures> mean{}, var{};
    for (std::size_t k = 0; k < per_frame; ++k) mean[k] = stats[k].mean;
    for (std::size_t i = 0; i < count; ++i) {
      const float* v_row = values + i * stride;
      const float wi = w[i];
      for (std::size_t k = 0; k < per_frame; ++k) {
        const float v = v_row[k];
        const bool finite = std::fabs(v) <= std::numeric_limits<float>::max();
        const double d = finite ? double(v) - mean[k] : 0.0;
        var[k] += finite ? wi * d * d : 0.0;
      }
    }
    for (std::size_t k = 0; k < per_frame; ++k) stats[k].stddev = sw[k] > 0 ? std::sqrt(var[k] / sw[k]) : 0.0;
  }
  // Speeds: per effector, the median of three consecutive positions (jitter-robust; the stream's
  // first and last frames as they are), then the mean speed and its x/y/z parts, in lengths/s.
  struct Speed {
    std::array<double, 4> dist{};  ///< [0] the speed, [1..3] its x/y/z parts
    double time = 0, conf = 0;
  };
  std::array<Speed, kEffectors.size()> speeds{};
  if (spread) {
    auto& filt = scratch.filtered;
    filt.resize(count);
    const std::size_t n = ff.times.size();
    for (std::size_t e = 0; e < kEffectors.size(); ++e) {
      for (std::size_t i = first; i < first + count; ++i) {
        glm::vec3 a = ff.effectors(i, e);
        if (i == 0 || i + 1 >= n) {
          filt[i - first] = a;
          continue;
        }
        glm::vec3 p = ff.effectors(i - 1, e), q = ff.effectors(i + 1, e), out;
        for (int c = 0; c < 3; ++c) out[c] = std::max(std::min(p[c], q[c]), std::min(std::max(p[c], q[c]), a[c]));
        filt[i - first] = out;
      }
      Speed& sp = speeds[e];
      for (std::size_t i = 0; i + 1 < count; ++i) {
        const glm::vec3 a = filt[i], b = filt[i + 1];
        double dt = ff.times[first + i + 1] - ff.times[first + i];
        float wi = w[i];
        if (!std::isfinite(a.x) || !std::isfinite(b.x) || dt <= 0) continue;
        sp.dist[0] += wi * glm::length(b - a);
        for (int axis = 0; axis < 3; ++axis) sp.dist[std::size_t(axis) + 1] += wi * std::abs(b[axis] - a[axis]);
        sp.time += wi * dt;
      }
      const std::size_t joint = std::size_t(kEffectors[e]);
      double c = 0;
      for (std::size_t i = first; i < first + count; ++i)
        c += std::min(ff.joint_conf(i, joint), ff.joint_conf(i, std::size_t(J::torso)));
      sp.conf = c;
    }
  }
  for (std::size_t f = 0; f < table.size(); ++f) {
    const auto& d = table[f];
    if (d.kind == FeatureKind::speed) {
      std::size_t e = std::size_t(std::find(kEffectors.begin(), kEffectors.end(), J(d.speed_joint)) - kEffectors.begin());
      const Speed& sp = speeds[e];
      const double dist = sp.dist[std::size_t(d.speed_axis + 1)];
      out_values[f] = sp.time > 0 ? float(dist / sp.time) : 0.0f;
      out_conf[f] = sp.time > 0 ? float(sp.conf / double(count)) : 0.0f;
      continue;
    }
    const Stats& s = stats[std::size_t(d.frame_feature)];
    out_conf[f] = s.valid ? float(s.conf) : 0.0f;
    double v = d.kind == FeatureKind::mean ? s.mean : d.kind == FeatureKind::stddev ? s.stddev : s.trend;
    out_values[f] = s.valid ? float(v) : 0.0f;
  }
}

std::vector<BodyFrame> mirror_frames(std::span<const BodyFrame> frames) {
  std::vector<BodyFrame> out(frames.begin(), frames.end());
  for (auto& f : out) {
    BodyFrame m = f;
    for (std::size_t j = 0; j < kBodyJoints; ++j) {
      auto src = std::size_t(engine::anim::body_joint_mirror(J(j)));
      m.positions[j] = f.positions[src] * glm::vec3(-1, 1, 1);
      m.confidence[j] = f.confidence[src];
    }
    f = m;
  }
  return out;
}

}  // namespace motion_search
