#include <motion_search/feature_layout.hpp>

#include <engine/core/assert.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace motion_search {
namespace {

using J = BodyJoint;
constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

using M = FrameMeasure;
using L = LimbLength;

// The per-frame features, in order: the paper's Table 1 (25), then ours (12). An `offset` row
// stands for three features, its x, y and z. Each row: what is measured between joints a and b,
// the length it is divided by when a layout normalises over limbs, and the body parts it uses.
struct FrameRow {
  const char* name;
  M measure;
  J a, b;
  L length;
  std::array<Part, 2> parts;
  int part_count;
};
constexpr FrameRow kFrameRows[] = {
    // position (15): hands relative to their shoulder, feet to their hip, head to neck
    {"lhand_pos", M::offset, J::left_hand, J::left_shoulder, L::arm_left, {Part::left_arm}, 1},
    {"rhand_pos", M::offset, J::right_hand, J::right_shoulder, L::arm_right, {Part::right_arm}, 1},
    {"lfoot_pos", M::offset, J::left_foot, J::left_hip, L::leg_left, {Part::left_leg}, 1},
    {"rfoot_pos", M::offset, J::right_foot, J::right_hip, L::leg_right, {Part::right_leg}, 1},
    {"head_pos", M::offset, J::head, J::neck, L::head, {Part::head}, 1},
    // distance (4)
    {"hand_hand", M::distance, J::left_hand, J::right_hand, L::arms, {Part::left_arm, Part::right_arm}, 2},
    {"foot_foot", M::distance, J::left_foot, J::right_foot, L::legs, {Part::left_leg, Part::right_leg}, 2},
    {"elbow_elbow", M::distance, J::left_elbow, J::right_elbow, L::arms, {Part::left_arm, Part::right_arm}, 2},
    {"knee_knee", M::distance, J::left_knee, J::right_knee, L::legs, {Part::left_leg, Part::right_leg}, 2},
    // tilt (6): the angle from +y of torso->neck, neck->head, elbow->hand, knee->foot
    {"chest_tilt", M::tilt, J::torso, J::neck, L::height, {Part::torso}, 1},
    {"head_tilt", M::tilt, J::neck, J::head, L::height, {Part::head}, 1},
    {"lhand_tilt", M::tilt, J::left_elbow, J::left_hand, L::height, {Part::left_arm}, 1},
    {"rhand_tilt", M::tilt, J::right_elbow, J::right_hand, L::height, {Part::right_arm}, 1},
    {"lfoot_tilt", M::tilt, J::left_knee, J::left_foot, L::height, {Part::left_leg}, 1},
    {"rfoot_tilt", M::tilt, J::right_knee, J::right_foot, L::height, {Part::right_leg}, 1},
    // ours (12): elbows relative to their shoulder, knees relative to their hip
    {"lelbow_pos", M::offset, J::left_elbow, J::left_shoulder, L::upper_arm_left, {Part::left_arm}, 1},
    {"relbow_pos", M::offset, J::right_elbow, J::right_shoulder, L::upper_arm_right, {Part::right_arm}, 1},
    {"lknee_pos", M::offset, J::left_knee, J::left_hip, L::thigh_left, {Part::left_leg}, 1},
    {"rknee_pos", M::offset, J::right_knee, J::right_hip, L::thigh_right, {Part::right_leg}, 1},
};

std::array<FeatureDef, kFrameFeatures> build_frame_table() {
  std::array<FeatureDef, kFrameFeatures> t{};
  std::size_t i = 0;
  for (const auto& row : kFrameRows) {
    const int axes = row.measure == M::offset ? 3 : 1;
    for (int axis = 0; axis < axes; ++axis, ++i) {
      ENGINE_ASSERT(i < kFrameFeatures, "frame feature table size");
      auto& d = t[i];
      d.name = row.measure == M::offset ? fmt::format("{}_{}", row.name, "xyz"[axis]) : std::string(row.name);
      d.kind = FeatureKind::mean;
      d.frame_feature = int(i);
      d.measure = row.measure;
      d.axis = row.measure == M::offset ? axis : -1;
      d.length = row.length;
      d.joints = {row.a, row.b};
      d.parts.assign(row.parts.begin(), row.parts.begin() + row.part_count);
    }
    if (i == kPaperFrameFeatures) ENGINE_ASSERT(std::string_view(row.name) == "rfoot_tilt", "the paper's 25 come first");
  }
  ENGINE_ASSERT(i == kFrameFeatures, "frame feature table size");
  return t;
}

// The end effectors whose speed (relative to the torso) the motion layouts add, and the length
// their motion is divided by when a layout normalises over limbs.
struct EffectorRow {
  J joint;
  Part part;
  L length;
};
constexpr std::array<EffectorRow, 5> kEffectorRows = {{{J::head, Part::head, L::arms_mean},
                                                       {J::left_hand, Part::left_arm, L::arm_left},
                                                       {J::right_hand, Part::right_arm, L::arm_right},
                                                       {J::left_foot, Part::left_leg, L::leg_left},
                                                       {J::right_foot, Part::right_leg, L::leg_right}}};
constexpr std::array<J, 5> kEffectors = {kEffectorRows[0].joint, kEffectorRows[1].joint, kEffectorRows[2].joint,
                                         kEffectorRows[3].joint, kEffectorRows[4].joint};

// The layouts: one row each (a new layout is a new row and its Layout value).
constexpr std::array<LayoutDesc, 3> kLayouts = {{
    {Layout::paper, "paper", kPaperFrameFeatures, Normalise::height, false, false, false},
    {Layout::motion, "motion", kPaperFrameFeatures, Normalise::height, true, true, false},
    {Layout::limbs, "limbs", kFrameFeatures, Normalise::limbs, true, true, true},
}};
static_assert(kLayouts.size() == std::size_t(kLastLayout) + 1);

// 1 / the length, computed as the features always have been (float or double division), so the
// values stay bit-identical.
float inv_length(L length, const BodyScale& s) {
  const float arm_l = float(s.arm[0]), arm_r = float(s.arm[1]), leg_l = float(s.leg[0]), leg_r = float(s.leg[1]);
  switch (length) {
    case L::height: return float(1.0 / s.height);
    case L::arm_left: return 1.0f / arm_l;
    case L::arm_right: return 1.0f / arm_r;
    case L::leg_left: return 1.0f / leg_l;
    case L::leg_right: return 1.0f / leg_r;
    case L::head: return float(1.0 / s.head);
    case L::upper_arm_left: return float(1.0 / s.upper_arm[0]);
    case L::upper_arm_right: return float(1.0 / s.upper_arm[1]);
    case L::thigh_left: return float(1.0 / s.thigh[0]);
    case L::thigh_right: return float(1.0 / s.thigh[1]);
    case L::arms: return 1.0f / (arm_l + arm_r);
    case L::legs: return 1.0f / (leg_l + leg_r);
    case L::arms_mean: return 2.0f / (arm_l + arm_r);
  }
  return float(1.0 / s.height);
}

std::vector<FeatureDef> build_table(Layout layout) {
  const LayoutDesc& desc = layout_desc(layout);
  const auto& all = frame_feature_table();
  std::vector<FeatureDef> base(all.begin(), all.begin() + long(desc.frame_features));
  std::vector<FeatureDef> t(base.begin(), base.end());
  if (desc.spread_and_trend) {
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
  }
  auto speed = [&](const EffectorRow& e, int axis) {
    FeatureDef d;
    d.kind = FeatureKind::speed;
    d.name = axis < 0 ? std::string(engine::anim::body_joint_name(e.joint)) + "_speed"
                      : fmt::format("{}_speed_{}", engine::anim::body_joint_name(e.joint), "xyz"[axis]);
    d.speed_joint = int(e.joint);
    d.speed_axis = axis;
    d.joints = {e.joint, J::torso};
    d.parts = {e.part};
    t.push_back(d);
  };
  if (desc.speeds)
    for (const auto& e : kEffectorRows) speed(e, -1);
  // which way each end effector moves: a punch goes forward, a wave sideways, a raise up
  if (desc.speed_axes)
    for (const auto& e : kEffectorRows)
      for (int axis = 0; axis < 3; ++axis) speed(e, axis);
  return t;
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

const LayoutDesc& layout_desc(Layout layout) {
  for (const auto& d : kLayouts)
    if (d.id == layout) return d;
  ENGINE_ASSERT(false, "a Layout value without a row in kLayouts");
  return kLayouts.front();
}
std::string_view layout_name(Layout l) { return layout_desc(l).name; }
std::optional<Layout> layout_parse(std::string_view s) {
  for (const auto& d : kLayouts)
    if (d.name == s) return d.id;
  return std::nullopt;
}

std::vector<std::string> layout_names() {
  std::vector<std::string> out;
  for (const auto& d : kLayouts) out.emplace_back(d.name);
  return out;
}

Normalise layout_normalise(Layout layout) { return layout_desc(layout).normalise; }

const std::array<FeatureDef, kFrameFeatures>& frame_feature_table() {
  static const auto table = build_frame_table();
  return table;
}

const std::vector<FeatureDef>& feature_table(Layout layout) {
  static const auto tables = [] {
    std::array<std::vector<FeatureDef>, kLayouts.size()> t;
    for (std::size_t i = 0; i < kLayouts.size(); ++i) t[i] = build_table(kLayouts[i].id);
    return t;
  }();
  for (std::size_t i = 0; i < kLayouts.size(); ++i)
    if (kLayouts[i].id == layout) return tables[i];
  ENGINE_ASSERT(false, "a Layout value without a row in kLayouts");
  return tables.front();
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

// The segments whose lengths the body-size estimate measures, each in one walk over the frames.
enum Seg : std::uint8_t {
  upper_arm_l, upper_arm_r, forearm_l, forearm_r, thigh_l, thigh_r, shank_l, shank_r, neck_torso, neck_head, kSegs
};
constexpr std::array<std::array<J, 2>, kSegs> kSegJoints = {{{J::left_shoulder, J::left_elbow},
                                                            {J::right_shoulder, J::right_elbow},
                                                            {J::left_elbow, J::left_hand},
                                                            {J::right_elbow, J::right_hand},
                                                            {J::left_hip, J::left_knee},
                                                            {J::right_hip, J::right_knee},
                                                            {J::left_knee, J::left_foot},
                                                            {J::right_knee, J::right_foot},
                                                            {J::neck, J::torso},
                                                            {J::neck, J::head}}};

// Per-thread buffers of the body-size estimate, reused between calls (a warm query allocates none).
// For each segment, three lists of its lengths over the frames where both joints are present: every
// one (`all`, the height chain's), those over 0.1 mm (`any`), and of those the tracked (`good`).
struct ScaleScratch {
  std::vector<Presence> mask;
  std::vector<float> lengths;  ///< (3 * kSegs + 1) lists of frames.size(): all, any, good per segment, then the trunk
  std::vector<float> good, any;
  std::size_t stride = 0;
  std::array<std::uint32_t, kSegs> n_all{}, n_any{}, n_good{};
  std::uint32_t n_trunk = 0;
  std::array<float, kSegs> all_median{};       ///< median of `all`, where chain_height took it
  std::array<bool, kSegs> has_all_median{};
  float* list(std::size_t k) { return lengths.data() + k * stride; }
};
ScaleScratch& scale_scratch() {
  thread_local ScaleScratch s;
  return s;
}
void fill_presence(std::span<const BodyFrame> frames, std::vector<Presence>& mask) {
  mask.resize(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) mask[i] = presence(frames[i]);
}

// The k-th smallest (k = size / 2) of a list, reordering it; NaN for none.
float median(float* v, std::size_t n) {
  if (n == 0) return kNan;
  std::nth_element(v, v + n / 2, v + n);
  return v[n / 2];
}

// One walk over the frames: every segment's three length lists and the trunk's (torso to the hip
// centre, for the height chain).
void measure_segments(std::span<const BodyFrame> frames, std::span<const Presence> mask, ScaleScratch& sc) {
  const std::size_t n = frames.size();
  sc.stride = n;
  sc.lengths.resize((3 * kSegs + 1) * n);
  sc.n_all.fill(0), sc.n_any.fill(0), sc.n_good.fill(0);
  sc.n_trunk = 0;
  sc.has_all_median.fill(false);
  const Presence trunk_joints = Presence(bit(J::torso) | bit(J::left_hip) | bit(J::right_hip));
  float* trunk = sc.list(3 * kSegs);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& f = frames[i];
    for (std::size_t s = 0; s < kSegs; ++s) {
      const J a = kSegJoints[s][0], b = kSegJoints[s][1];
      const Presence both = Presence(bit(a) | bit(b));
      if ((mask[i] & both) != both) continue;
      const float len = glm::length(f[a] - f[b]);
      sc.list(3 * s)[sc.n_all[s]++] = len;
      if (!(len > 1e-4f)) continue;
      sc.list(3 * s + 1)[sc.n_any[s]++] = len;
      if (f.conf(a) >= kTracked && f.conf(b) >= kTracked) sc.list(3 * s + 2)[sc.n_good[s]++] = len;
    }
    if ((mask[i] & trunk_joints) == trunk_joints) trunk[sc.n_trunk++] = glm::length(f[J::torso] - 0.5f * (f[J::left_hip] + f[J::right_hip]));
  }
}

// Whether a length's median is taken over its tracked frames alone (ng of them) rather than over
// every frame it is seen in (na): a few tracked frames are worth more than many inferred ones.
bool prefer_tracked(std::size_t ng, std::size_t na) { return ng >= 3 || (ng > 0 && ng * 4 >= na); }

// A segment's median length over frames where both joints are present, preferring tracked frames.
// Reorders its lists.
double segment_median(ScaleScratch& sc, Seg s) {
  const std::size_t ng = sc.n_good[s], na = sc.n_any[s];
  // every present frame tracked and over 0.1 mm: the three lists hold the same lengths
  if (ng == sc.n_all[s] && sc.has_all_median[s]) return ng > 0 ? sc.all_median[s] : kNan;
  if (prefer_tracked(ng, na)) return median(sc.list(3 * s + 2), ng);
  return median(sc.list(3 * s + 1), na);
}

// The same for a pair of joints outside the table, with its own walk (rarely needed).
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
  if (prefer_tracked(good.size(), any.size())) return median(good.data(), good.size());
  return median(any.data(), any.size());
}

double first_finite(std::initializer_list<double> v) {
  for (double x : v)
    if (std::isfinite(x) && x > 0) return x;
  return kNan;
}

// The paper's height chain: head-neck + neck-torso + torso-hip centre + mean leg; NaN when a piece
// is never seen. Each bone is the median over every frame where both joints are present. Call
// before segment_median (which reorders the lists; a median does not depend on the order).
double chain_height(ScaleScratch& sc) {
  auto bone = [&](Seg s) {
    sc.has_all_median[s] = true;
    return sc.all_median[s] = median(sc.list(3 * s), sc.n_all[s]);
  };
  const float t = median(sc.list(3 * kSegs), sc.n_trunk);
  float head = bone(neck_head), neck = bone(neck_torso);
  float leg_l = bone(thigh_l) + bone(shank_l);
  float leg_r = bone(thigh_r) + bone(shank_r);
  float leg = std::isfinite(leg_l) && std::isfinite(leg_r) ? 0.5f * (leg_l + leg_r) : std::isfinite(leg_l) ? leg_l : leg_r;
  double h = double(head) + double(neck) + double(t) + double(leg);
  return std::isfinite(h) && h > 0.1 ? h : kNan;
}

engine::core::Result<BodyScale> body_scale_from(std::span<const BodyFrame> frames, std::span<const Presence> mask,
                                                double h) {
  auto& sc = scale_scratch();
  BodyScale s;
  for (Presence m : mask) s.frames_used += std::popcount(m) >= kBodyMinJoints;
  std::array<double, 2> fore{}, shank{};
  for (int k = 0; k < 2; ++k) {
    s.upper_arm[k] = segment_median(sc, Seg(upper_arm_l + k));
    fore[k] = segment_median(sc, Seg(forearm_l + k));
    s.thigh[k] = segment_median(sc, Seg(thigh_l + k));
    shank[k] = segment_median(sc, Seg(shank_l + k));
  }
  for (int k = 0; k < 2; ++k) {  // one side seen: the other is the same length
    s.upper_arm[k] = first_finite({s.upper_arm[k], s.upper_arm[1 - k]});
    fore[k] = first_finite({fore[k], fore[1 - k]});
    s.thigh[k] = first_finite({s.thigh[k], s.thigh[1 - k]});
    shank[k] = first_finite({shank[k], shank[1 - k]});
  }
  // the trunk from the neck, else from either side (walked only when the neck is never seen)
  double trunk = first_finite({segment_median(sc, neck_torso) * 2.0});
  if (!std::isfinite(trunk)) trunk = first_finite({segment_length(frames, mask, J::left_shoulder, J::left_hip)});
  if (!std::isfinite(trunk)) trunk = first_finite({segment_length(frames, mask, J::right_shoulder, J::right_hip)});
  s.head = segment_median(sc, neck_head);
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
  auto& sc = scale_scratch();
  fill_presence(frames, sc.mask);
  measure_segments(frames, sc.mask, sc);
  const double h = chain_height(sc);
  return body_scale_from(frames, sc.mask, h);
}

BodyScale body_scale_mirror(const BodyScale& s) {
  BodyScale m = s;
  for (auto* a : {&m.arm, &m.leg, &m.upper_arm, &m.thigh}) std::swap((*a)[0], (*a)[1]);
  return m;
}

engine::core::Result<double> stream_body_height(std::span<const BodyFrame> frames) {
  auto& sc = scale_scratch();
  fill_presence(frames, sc.mask);
  measure_segments(frames, sc.mask, sc);
  const double h = chain_height(sc);
  if (std::isfinite(h)) return h;
  auto scale = body_scale_from(frames, sc.mask, h);
  if (!scale) return engine::core::unexpected(scale.error());
  return scale->height;
}

namespace {
// The per-frame table's rows grouped by what they measure, for the per-frame loop: joints a and b
// and the row's first feature (an offset's x; y and z follow it).
struct RowSpec {
  J a, b;
  std::uint8_t k;
};
struct RowSpecs {
  std::vector<RowSpec> offsets, distances, tilts;
};
RowSpecs build_row_specs() {
  RowSpecs r;
  const auto& t = frame_feature_table();
  for (std::size_t k = 0; k < kFrameFeatures; ++k) {
    ENGINE_ASSERT(t[k].joints.size() == 2, "each per-frame feature depends on two joints");
    const RowSpec spec{t[k].joints[0], t[k].joints[1], std::uint8_t(k)};
    switch (t[k].measure) {
      case M::offset:
        if (t[k].axis == 0) r.offsets.push_back(spec);
        break;
      case M::distance: r.distances.push_back(spec); break;
      case M::tilt: r.tilts.push_back(spec); break;
    }
  }
  return r;
}
const RowSpecs& row_specs() {
  static const RowSpecs r = build_row_specs();
  return r;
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
  ff.values.resize(n, kFrameFeatures, kNan);  // (every feature of every frame is written below)
  ff.confidence.resize(n, kFrameFeatures, 0.0f);
  ff.joint_conf.resize(n, kBodyJoints, 0.0f);
  ff.effectors.resize(n, kEffectors.size(), glm::vec3(kNan));
  ff.times.resize(n);
  ff.weights.resize(n);
  ff.normalise = normalise;
  const auto& rows = row_specs();
  const auto& table = frame_feature_table();
  // the length each per-frame feature is divided by, and each effector's
  std::array<float, kFrameFeatures> inv_len{};
  std::array<float, kEffectorRows.size()> inv_eff{};
  const bool limbs = normalise == Normalise::limbs;
  for (std::size_t k = 0; k < kFrameFeatures; ++k) inv_len[k] = inv_length(limbs ? table[k].length : L::height, scale);
  for (std::size_t e = 0; e < kEffectorRows.size(); ++e) inv_eff[e] = inv_length(limbs ? kEffectorRows[e].length : L::height, scale);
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
    float* values = ff.values.data() + i * stride;
    float* conf = ff.confidence.data() + i * stride;
    // Each feature is computed whether or not its joints are there, then kept or replaced by
    // NaN at confidence 0 (a missing joint's position is whatever the source left there, maybe
    // not finite: only the kept values are read). No branch on presence, so the loops pipeline.
    // The confidence is the minimum of the joints' (and of 1).
    auto both = [&](const RowSpec& sp) {
      const Presence m = Presence(bit(sp.a) | bit(sp.b));
      return (here & m) == m;
    };
    auto joint_conf = [&](const RowSpec& sp) { return std::min(std::min(1.0f, f.conf(sp.a)), f.conf(sp.b)); };
    for (const RowSpec& sp : rows.offsets) {
      const bool ok = both(sp);
      const glm::vec3 v = body(f[sp.a] - f[sp.b]);
      const float c = ok ? joint_conf(sp) : 0.0f;
      for (int axis = 0; axis < 3; ++axis) {
        values[sp.k + axis] = ok ? v[axis] * inv_len[sp.k + axis] : kNan;
        conf[sp.k + axis] = c;
      }
    }
    for (const RowSpec& sp : rows.distances) {
      const bool ok = both(sp);
      const float d = glm::length(f[sp.a] - f[sp.b]) * inv_len[sp.k];
      values[sp.k] = ok ? d : kNan;
      conf[sp.k] = ok ? joint_conf(sp) : 0.0f;
    }
    for (const RowSpec& sp : rows.tilts) {
      // the angle of b - a from +y
      const bool ok = both(sp);
      const glm::vec3 v = f[sp.b] - f[sp.a];
      const float len = glm::length(v);
      const bool long_enough = len > 1e-6f;
      const float t = tilt_acos(std::clamp(v.y / (long_enough ? len : 1.0f), -1.0f, 1.0f));
      values[sp.k] = ok && long_enough ? t : kNan;
      conf[sp.k] = ok ? joint_conf(sp) : 0.0f;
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
  // One walk along the frames (rows) for every feature's sums, in float (a window holds tens of
  // frames: float's 24 bits keep a mean to about 1e-6 of its size) and per half window (the
  // whole window's sums are the halves' sums). Missing values add exactly 0 (a sum of
  // non-negative weights never is -0), so the loops have no branch and vectorise.
  alignas(16) std::array<float, kFrameFeatures> sw1{}, swv1{}, sw2{}, swv2{}, sc{};
  auto sums = [&](std::size_t lo, std::size_t hi, float* __restrict sw_half, float* __restrict swv_half) {
    float* __restrict sc_all = sc.data();
    for (std::size_t i = lo; i < hi; ++i) {
      const float* __restrict v_row = values + i * stride;
      const float* __restrict c_row = confidence + i * stride;
      const float wi = w[i];
      for (std::size_t k = 0; k < per_frame; ++k) {
        sc_all[k] += c_row[k];
        const float v = v_row[k];
        // finite by its exponent bits, and the weights kept or zeroed by a bit mask: integer
        // operations only, where a float compare or select is control flow under
        // -ftrapping-math and the loop does not vectorise
        const std::uint32_t keep = (std::bit_cast<std::uint32_t>(v) & 0x7f800000u) != 0x7f800000u ? ~0u : 0u;
        sw_half[k] += std::bit_cast<float>(std::bit_cast<std::uint32_t>(wi) & keep);
        swv_half[k] += std::bit_cast<float>(std::bit_cast<std::uint32_t>(wi * v) & keep);
      }
    }
  };
  sums(0, half, sw1.data(), swv1.data());
  sums(half, count, sw2.data(), swv2.data());
  std::array<double, kFrameFeatures> sw{}, swv{};
  for (std::size_t k = 0; k < per_frame; ++k) sw[k] = double(sw1[k]) + double(sw2[k]), swv[k] = double(swv1[k]) + double(swv2[k]);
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
    s.trend = (sw1[k] > 0 && sw2[k] > 0) ? double(swv2[k]) / double(sw2[k]) - double(swv1[k]) / double(sw1[k]) : 0.0;
  }
  const bool spread = options.layout != Layout::paper;  // the paper layout has no stddev features
  if (spread) {
    alignas(16) std::array<float, kFrameFeatures> mean{}, var{};
    for (std::size_t k = 0; k < per_frame; ++k) mean[k] = float(stats[k].mean);
    for (std::size_t i = 0; i < count; ++i) {
      const float* __restrict v_row = values + i * stride;
      float* __restrict var_all = var.data();
      const float wi = w[i];
      for (std::size_t k = 0; k < per_frame; ++k) {
        // a missing value adds +0 (a bit mask, no branch, as the sums above)
        const float v = v_row[k];
        const std::uint32_t keep = (std::bit_cast<std::uint32_t>(v) & 0x7f800000u) != 0x7f800000u ? ~0u : 0u;
        const float d = v - mean[k];
        var_all[k] += std::bit_cast<float>(std::bit_cast<std::uint32_t>(wi * d * d) & keep);
      }
    }
    for (std::size_t k = 0; k < per_frame; ++k) stats[k].stddev = sw[k] > 0 ? std::sqrt(double(var[k]) / sw[k]) : 0.0;
  }
  // Speeds: per effector, the median of three consecutive positions (jitter-robust; the stream's
  // first and last frames as they are), then the mean speed and its x/y/z parts, in lengths/s.
  // All effectors of a frame side by side (a frame's row of ff.effectors), one walk over the frames.
  constexpr std::size_t E = kEffectors.size();
  struct Speed {
    std::array<float, 4> dist{};  ///< [0] the speed, [1..3] its x/y/z parts
    float time = 0, conf = 0;
  };
  std::array<Speed, E> speeds{};
  if (spread) {
    auto& filt = scratch.filtered;
    filt.resize(count * E);
    const std::size_t n = ff.times.size();
    for (std::size_t i = first; i < first + count; ++i) {
      const glm::vec3* a = &ff.effectors(i, 0);
      glm::vec3* out = filt.data() + (i - first) * E;
      if (i == 0 || i + 1 >= n) {
        std::copy(a, a + E, out);
        continue;
      }
      const glm::vec3* p = &ff.effectors(i - 1, 0);
      const glm::vec3* q = &ff.effectors(i + 1, 0);
      for (std::size_t e = 0; e < E; ++e)
        for (int c = 0; c < 3; ++c) out[e][c] = std::max(std::min(p[e][c], q[e][c]), std::min(std::max(p[e][c], q[e][c]), a[e][c]));
    }
    for (std::size_t i = 0; i + 1 < count; ++i) {
      const float dt = float(ff.times[first + i + 1] - ff.times[first + i]);
      if (!(dt > 0)) continue;
      const float wi = w[i];
      const glm::vec3* a = filt.data() + i * E;
      const glm::vec3* b = a + E;
      for (std::size_t e = 0; e < E; ++e) {
        if (!std::isfinite(a[e].x) || !std::isfinite(b[e].x)) continue;
        const glm::vec3 d = b[e] - a[e];
        Speed& sp = speeds[e];
        sp.dist[0] += wi * glm::length(d);
        for (int axis = 0; axis < 3; ++axis) sp.dist[std::size_t(axis) + 1] += wi * std::abs(d[axis]);
        sp.time += wi * dt;
      }
    }
    for (std::size_t i = first; i < first + count; ++i) {
      const float* jc = ff.joint_conf.data() + i * kBodyJoints;
      const float torso = jc[std::size_t(J::torso)];
      for (std::size_t e = 0; e < E; ++e) speeds[e].conf += std::min(jc[std::size_t(kEffectors[e])], torso);
    }
  }
  for (std::size_t f = 0; f < table.size(); ++f) {
    const auto& d = table[f];
    if (d.kind == FeatureKind::speed) {
      std::size_t e = std::size_t(std::find(kEffectors.begin(), kEffectors.end(), J(d.speed_joint)) - kEffectors.begin());
      const Speed& sp = speeds[e];
      const float dist = sp.dist[std::size_t(d.speed_axis + 1)];
      out_values[f] = sp.time > 0 ? dist / sp.time : 0.0f;
      out_conf[f] = sp.time > 0 ? sp.conf / float(count) : 0.0f;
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
