#include <motion_search/feature_layout.hpp>

#include <engine/core/assert.hpp>

#include <fmt/format.h>

#include <algorithm>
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

bool present(const BodyFrame& f, J j) {
  const auto& p = f[j];
  return f.conf(j) > 0.0f && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

}  // namespace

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

// Median length of a - b over frames where both are present, preferring tracked frames.
double segment_length(std::span<const BodyFrame> frames, J a, J b) {
  std::vector<float> good, any;
  for (const auto& f : frames) {
    if (!present(f, a) || !present(f, b)) continue;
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
double chain_height(std::span<const BodyFrame> frames) {
  auto bone = [&](J a, J b) {
    std::vector<float> lengths;
    for (const auto& f : frames)
      if (present(f, a) && present(f, b)) lengths.push_back(glm::length(f[a] - f[b]));
    return median(lengths);
  };
  std::vector<float> trunk;
  for (const auto& f : frames)
    if (present(f, J::torso) && present(f, J::left_hip) && present(f, J::right_hip))
      trunk.push_back(glm::length(f[J::torso] - 0.5f * (f[J::left_hip] + f[J::right_hip])));
  float head = bone(J::head, J::neck), neck = bone(J::neck, J::torso), t = median(trunk);
  float leg_l = bone(J::left_hip, J::left_knee) + bone(J::left_knee, J::left_foot);
  float leg_r = bone(J::right_hip, J::right_knee) + bone(J::right_knee, J::right_foot);
  float leg = std::isfinite(leg_l) && std::isfinite(leg_r) ? 0.5f * (leg_l + leg_r) : std::isfinite(leg_l) ? leg_l : leg_r;
  double h = double(head) + double(neck) + double(t) + double(leg);
  return std::isfinite(h) && h > 0.1 ? h : kNan;
}
}  // namespace

engine::core::Result<BodyScale> body_scale_estimate(std::span<const BodyFrame> frames) {
  BodyScale s;
  for (const auto& f : frames) {
    int seen = 0;
    for (std::size_t j = 0; j < kBodyJoints; ++j) seen += present(f, J(j));
    s.frames_used += seen >= 3;
  }
  const std::array<J, 2> sh = {J::left_shoulder, J::right_shoulder}, el = {J::left_elbow, J::right_elbow},
                         ha = {J::left_hand, J::right_hand}, hi = {J::left_hip, J::right_hip},
                         kn = {J::left_knee, J::right_knee}, fo = {J::left_foot, J::right_foot};
  std::array<double, 2> fore{}, shank{};
  for (int k = 0; k < 2; ++k) {
    s.upper_arm[k] = segment_length(frames, sh[k], el[k]);
    fore[k] = segment_length(frames, el[k], ha[k]);
    s.thigh[k] = segment_length(frames, hi[k], kn[k]);
    shank[k] = segment_length(frames, kn[k], fo[k]);
  }
  for (int k = 0; k < 2; ++k) {  // one side seen: the other is the same length
    s.upper_arm[k] = first_finite({s.upper_arm[k], s.upper_arm[1 - k]});
    fore[k] = first_finite({fore[k], fore[1 - k]});
    s.thigh[k] = first_finite({s.thigh[k], s.thigh[1 - k]});
    shank[k] = first_finite({shank[k], shank[1 - k]});
  }
  double trunk = first_finite({segment_length(frames, J::neck, J::torso) * 2.0,
                               segment_length(frames, J::left_shoulder, J::left_hip),
                               segment_length(frames, J::right_shoulder, J::right_hip)});
  s.head = segment_length(frames, J::neck, J::head);
  double h = chain_height(frames);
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

BodyScale body_scale_mirror(const BodyScale& s) {
  BodyScale m = s;
  for (auto* a : {&m.arm, &m.leg, &m.upper_arm, &m.thigh}) std::swap((*a)[0], (*a)[1]);
  return m;
}

engine::core::Result<double> stream_body_height(std::span<const BodyFrame> frames) {
  double h = chain_height(frames);
  if (std::isfinite(h)) return h;
  auto scale = body_scale_estimate(frames);
  if (!scale) return engine::core::unexpected(scale.error());
  return scale->height;
}

FrameFeatures frame_features(std::span<const BodyFrame> frames, double height_m) {
  BodyScale s;
  s.height = height_m;
  return frame_features(frames, s, Normalise::height);
}

FrameFeatures frame_features(std::span<const BodyFrame> frames, const BodyScale& scale, Normalise normalise) {
  const std::size_t n = frames.size();
  const auto& table = frame_feature_table();
  FrameFeatures ff;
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
  glm::vec3 right(1, 0, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const BodyFrame& f = frames[i];
    ff.times[i] = f.time_s;
    ff.weights[i] = f.weight;
    std::array<bool, kBodyJoints> here{};
    for (std::size_t j = 0; j < kBodyJoints; ++j) {
      here[j] = present(f, J(j));
      ff.joint_conf(i, j) = here[j] ? f.confidence[j] : 0.0f;
    }
    auto has = [&](J j) { return here[std::size_t(j)]; };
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
    for (std::size_t k = 0; k < kFrameFeatures; ++k) {
      const auto& d = table[k];
      bool ok = true;
      float c = 1.0f;
      for (J j : d.joints) {
        ok = ok && has(j);
        c = std::min(c, f.conf(j));
      }
      if (!ok) continue;
      ff.confidence(i, k) = c;
      J a = d.joints[0], b = d.joints[1];
      float v;
      if (k < 15 || k >= kPaperFrameFeatures) {
        v = body(f[a] - f[b])[int((k - (k < 15 ? 0 : kPaperFrameFeatures)) % 3)] * inv_len[k];
      } else if (k < 19) {
        v = glm::length(f[a] - f[b]) * inv_len[k];
      } else {
        // tilt: angle between +y and (second - first) for torso->neck, neck->head, elbow->hand, knee->foot
        v = tilt(f[b] - f[a]);
      }
      ff.values(i, k) = v;
    }
    if (has(J::torso))
      for (std::size_t e = 0; e < kEffectors.size(); ++e)
        if (has(kEffectors[e])) ff.effectors(i, e) = body(f[kEffectors[e]] - f[J::torso]) * inv_eff[e];
  }
  return ff;
}

std::array<float, kBodyJoints> window_joint_confidence(const FrameFeatures& ff, std::size_t first, std::size_t count) {
  std::array<float, kBodyJoints> out{};
  if (count == 0) return out;
  for (std::size_t i = first; i < first + count; ++i)
    for (std::size_t j = 0; j < kBodyJoints; ++j) out[j] += ff.joint_conf(i, j);
  for (auto& c : out) c /= float(count);
  return out;
}

void window_features(std::span<float> out_values, std::span<float> out_conf, const FrameFeatures& ff, std::size_t first,
                     std::size_t count, const WindowOptions& options) {
  const auto& table = feature_table(options.layout);
  ENGINE_ASSERT(out_values.size() == table.size() && out_conf.size() == table.size(), "window_features: output size");
  ENGINE_ASSERT(first + count <= ff.times.size() && count > 0, "window_features: window out of range");
  ENGINE_ASSERT(ff.normalise == layout_normalise(options.layout), "window_features: frame features normalised for another layout");
  const double t0 = ff.times[first];
  // time weight of each frame (eq. 3): interval weight if inside one, else the stream's weight
  std::vector<float> w(count);
  for (std::size_t i = 0; i < count; ++i) {
    double t = ff.times[first + i] - t0;
    float wi = ff.weights[first + i];
    for (const auto& tc : options.time_confidence)
      if (t >= tc.begin_s && t <= tc.end_s) wi = tc.weight;
    w[i] = wi;
  }
  const std::size_t half = count / 2;
  struct Stats {
    double mean = 0, stddev = 0, trend = 0, conf = 0;
    bool valid = false;
  };
  std::array<Stats, kFrameFeatures> stats{};
  const std::size_t per_frame = options.layout == Layout::limbs ? kFrameFeatures : kPaperFrameFeatures;
  for (std::size_t k = 0; k < per_frame; ++k) {
    double sw = 0, swv = 0, sw1 = 0, swv1 = 0, sw2 = 0, swv2 = 0, sc = 0;
    double plain_sum = 0;
    std::size_t plain_n = 0;
    for (std::size_t i = 0; i < count; ++i) {
      float v = ff.values(first + i, k);
      sc += ff.confidence(first + i, k);
      if (!std::isfinite(v)) continue;
      plain_sum += v;
      ++plain_n;
      sw += w[i];
      swv += w[i] * v;
      (i < half ? sw1 : sw2) += w[i];
      (i < half ? swv1 : swv2) += w[i] * v;
    }
    Stats& s = stats[k];
    s.conf = sc / double(count);
    if (options.literal_eq3) {
      // p~ = mean - sum_j (1 - w_j) * mean over interval j   (the printed, unnormalised form)
      if (plain_n == 0) continue;
      s.mean = plain_sum / double(plain_n);
      for (const auto& tc : options.time_confidence) {
        double isum = 0;
        std::size_t in = 0;
        for (std::size_t i = 0; i < count; ++i) {
          double t = ff.times[first + i] - t0;
          float v = ff.values(first + i, k);
          if (t >= tc.begin_s && t <= tc.end_s && std::isfinite(v)) isum += v, ++in;
        }
        if (in > 0) s.mean -= (1.0 - tc.weight) * isum / double(in);
      }
      s.valid = true;
    } else {
      if (sw <= 0) continue;
      s.mean = swv / sw;
      s.valid = true;
    }
    double var = 0;
    for (std::size_t i = 0; i < count; ++i) {
      float v = ff.values(first + i, k);
      if (std::isfinite(v)) var += w[i] * (v - s.mean) * (v - s.mean);
    }
    s.stddev = sw > 0 ? std::sqrt(var / sw) : 0.0;
    s.trend = (sw1 > 0 && sw2 > 0) ? swv2 / sw2 - swv1 / sw1 : 0.0;
  }
  for (std::size_t f = 0; f < table.size(); ++f) {
    const auto& d = table[f];
    if (d.kind == FeatureKind::speed) {
      // median of three consecutive positions (jitter-robust), then mean speed in heights/s
      std::size_t e = std::size_t(std::find(kEffectors.begin(), kEffectors.end(), J(d.speed_joint)) - kEffectors.begin());
      auto filtered = [&](std::size_t i) {
        glm::vec3 a = ff.effectors(i, e);
        if (i == 0 || i + 1 >= ff.times.size()) return a;
        glm::vec3 p = ff.effectors(i - 1, e), q = ff.effectors(i + 1, e), out;
        for (int c = 0; c < 3; ++c) out[c] = std::max(std::min(p[c], q[c]), std::min(std::max(p[c], q[c]), a[c]));
        return out;
      };
      double dist = 0, time = 0, sc = 0;
      for (std::size_t i = first; i + 1 < first + count; ++i) {
        glm::vec3 a = filtered(i), b = filtered(i + 1);
        double dt = ff.times[i + 1] - ff.times[i];
        float wi = w[i - first];
        if (!std::isfinite(a.x) || !std::isfinite(b.x) || dt <= 0) continue;
        dist += wi * (d.speed_axis < 0 ? glm::length(b - a) : std::abs(b[d.speed_axis] - a[d.speed_axis]));
        time += wi * dt;
      }
      for (std::size_t i = first; i < first + count; ++i)
        sc += std::min(ff.joint_conf(i, std::size_t(d.speed_joint)), ff.joint_conf(i, std::size_t(J::torso)));
      out_values[f] = time > 0 ? float(dist / time) : 0.0f;
      out_conf[f] = time > 0 ? float(sc / double(count)) : 0.0f;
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
