// Window features and body scale of the embedded library against a plain reference written here
// from the formulas documented in feature_layout.hpp, so that speed work on feature_layout.cpp
// cannot change what the searcher sees. The reference is deliberately naive: double precision,
// one feature at a time, nothing reused.
//
// FEATURES_SPEED_DUMP=FILE additionally writes every library output these tests compute (frame
// features, window features, body scales) as raw bytes to FILE, so two builds can be compared bit
// for bit (`cmp`).

#include <motion_search/feature_layout.hpp>
#include <motion_search/motion_index.hpp>

#include <engine/anim/body_map.hpp>
#include <engine/anim/clip.hpp>
#include <engine/assets/body_stream_io.hpp>

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <thread>

using namespace motion_search;
using engine::anim::BodyFrame;
using J = engine::anim::BodyJoint;

namespace {

// ---------------------------------------------------------------------------------------------
// Optional raw dump of library outputs.
struct Dump {
  std::FILE* f = nullptr;
  Dump() {
    if (const char* p = std::getenv("FEATURES_SPEED_DUMP")) f = std::fopen(p, "wb");
  }
  ~Dump() {
    if (f) std::fclose(f);
  }
  template <class T>
  void add(const T* p, std::size_t n) {
    if (f && n) std::fwrite(p, sizeof(T), n, f);
  }
  void add_scale(const BodyScale& s) {
    add(&s.height, 1), add(s.arm.data(), 2), add(s.leg.data(), 2), add(s.upper_arm.data(), 2), add(s.thigh.data(), 2);
    add(&s.head, 1), add(&s.frames_used, 1);
  }
  void add_ff(const FrameFeatures& ff) {
    add(ff.values.data(), ff.values.rows() * ff.values.cols());
    add(ff.confidence.data(), ff.confidence.rows() * ff.confidence.cols());
    add(ff.joint_conf.data(), ff.joint_conf.rows() * ff.joint_conf.cols());
    add(ff.effectors.data(), ff.effectors.rows() * ff.effectors.cols());
    add(ff.times.data(), ff.times.size());
    add(ff.weights.data(), ff.weights.size());
  }
};
Dump& dump() {
  static Dump d;
  return d;
}

// ---------------------------------------------------------------------------------------------
// Inputs: the embedded streams and clips, and damaged copies of them.
struct Stream {
  std::string name;
  std::vector<BodyFrame> frames;
};

std::filesystem::path library() { return engine::test::source_dir() / "assets" / "motion"; }

// Missing joints (confidence 0, or NaN positions), low confidences (0.3, NiTE's 0.5), a limb never
// seen, varying stream weights.
std::vector<BodyFrame> damage(std::vector<BodyFrame> frames, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  const int never = int(seed % 4);  // a joint that is never tracked in this copy
  const std::array<J, 4> never_joint = {J::left_hand, J::right_knee, J::head, J::left_shoulder};
  for (auto& f : frames) {
    for (std::size_t j = 0; j < engine::anim::kBodyJoints; ++j) {
      float r = u(rng);
      if (r < 0.08f) f.confidence[j] = 0.0f;
      else if (r < 0.12f) f.positions[j] = glm::vec3(std::numeric_limits<float>::quiet_NaN());
      else if (r < 0.25f) f.confidence[j] = 0.3f;
      else if (r < 0.45f) f.confidence[j] = 0.5f;
    }
    f.confidence[std::size_t(never_joint[std::size_t(never)])] = 0.0f;
    if (u(rng) < 0.03f) f.confidence.fill(0.0f);  // a frame with no body
    f.weight = u(rng) < 0.2f ? u(rng) : 1.0f;
  }
  return frames;
}

const std::vector<Stream>& streams() {
  static const std::vector<Stream> all = [] {
    std::vector<Stream> out;
    std::vector<std::filesystem::path> csv;
    for (const auto& e : std::filesystem::directory_iterator(library() / "streams"))
      if (e.path().extension() == ".csv" && e.path().filename() != "labels.csv") csv.push_back(e.path());
    std::sort(csv.begin(), csv.end());
    for (const auto& p : csv) out.push_back({p.filename().string(), engine::assets::body_stream_load(p).value().frames});
    auto sources = load_clip_sources({library() / "clips"}, {}).value();
    std::sort(sources.begin(), sources.end(), [](const ClipSource& a, const ClipSource& b) { return a.path < b.path; });
    for (std::size_t i = 0; i < sources.size(); i += 2) {  // every other clip: all classes and performers
      const auto& clip = sources[i].clip;
      out.push_back({sources[i].path, engine::anim::clip_to_body_stream(clip, engine::anim::body_map_auto(clip.skeleton).value()).frames});
    }
    const std::size_t clean = out.size();
    for (std::size_t i = 0; i < clean; ++i) out.push_back({out[i].name + " (damaged)", damage(out[i].frames, unsigned(i + 1))});
    return out;
  }();
  return all;
}

// ---------------------------------------------------------------------------------------------
// Reference: per-frame features.
bool present(const BodyFrame& f, J j) {
  glm::vec3 p = f[j];
  return f.conf(j) > 0.0f && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}
glm::dvec3 pos(const BodyFrame& f, J j) { return glm::dvec3(f[j]); }

enum class Kind { position, distance, tilt };
struct RefDef {
  Kind kind;
  J a, b;   // value from b to a (position a - b, distance |a - b|, tilt of a - b)
  int axis;
};
std::array<RefDef, kFrameFeatures> ref_defs() {
  std::array<RefDef, kFrameFeatures> d{};
  std::size_t k = 0;
  auto pos3 = [&](J a, J b) {
    for (int ax = 0; ax < 3; ++ax) d[k++] = {Kind::position, a, b, ax};
  };
  pos3(J::left_hand, J::left_shoulder);
  pos3(J::right_hand, J::right_shoulder);
  pos3(J::left_foot, J::left_hip);
  pos3(J::right_foot, J::right_hip);
  pos3(J::head, J::neck);
  d[k++] = {Kind::distance, J::left_hand, J::right_hand, -1};
  d[k++] = {Kind::distance, J::left_foot, J::right_foot, -1};
  d[k++] = {Kind::distance, J::left_elbow, J::right_elbow, -1};
  d[k++] = {Kind::distance, J::left_knee, J::right_knee, -1};
  d[k++] = {Kind::tilt, J::neck, J::torso, -1};
  d[k++] = {Kind::tilt, J::head, J::neck, -1};
  d[k++] = {Kind::tilt, J::left_hand, J::left_elbow, -1};
  d[k++] = {Kind::tilt, J::right_hand, J::right_elbow, -1};
  d[k++] = {Kind::tilt, J::left_foot, J::left_knee, -1};
  d[k++] = {Kind::tilt, J::right_foot, J::right_knee, -1};
  pos3(J::left_elbow, J::left_shoulder);
  pos3(J::right_elbow, J::right_shoulder);
  pos3(J::left_knee, J::left_hip);
  pos3(J::right_knee, J::right_hip);
  return d;
}

struct RefFrames {
  std::vector<std::array<double, kFrameFeatures>> value;  // NaN where missing
  std::vector<std::array<double, kFrameFeatures>> conf;
  std::vector<std::array<double, engine::anim::kBodyJoints>> joint_conf;
  std::vector<std::array<glm::dvec3, 5>> eff;  // NaN where missing
};
constexpr std::array<J, 5> kEff = {J::head, J::left_hand, J::right_hand, J::left_foot, J::right_foot};

RefFrames ref_frame_features(const std::vector<BodyFrame>& frames, const BodyScale& s, Normalise norm) {
  const auto defs = ref_defs();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::array<double, kFrameFeatures> len{};
  std::array<double, 5> eff_len{};
  for (std::size_t k = 0; k < kFrameFeatures; ++k) len[k] = s.height;
  eff_len.fill(s.height);
  if (norm == Normalise::limbs) {
    for (int a = 0; a < 3; ++a) {
      len[std::size_t(a)] = s.arm[0], len[std::size_t(3 + a)] = s.arm[1];
      len[std::size_t(6 + a)] = s.leg[0], len[std::size_t(9 + a)] = s.leg[1];
      len[std::size_t(12 + a)] = s.head;
      len[std::size_t(25 + a)] = s.upper_arm[0], len[std::size_t(28 + a)] = s.upper_arm[1];
      len[std::size_t(31 + a)] = s.thigh[0], len[std::size_t(34 + a)] = s.thigh[1];
    }
    len[15] = len[17] = s.arm[0] + s.arm[1];
    len[16] = len[18] = s.leg[0] + s.leg[1];
    eff_len = {0.5 * (s.arm[0] + s.arm[1]), s.arm[0], s.arm[1], s.leg[0], s.leg[1]};
  }
  RefFrames r;
  glm::dvec3 right(1, 0, 0);
  for (const auto& f : frames) {
    std::array<double, kFrameFeatures> v{}, c{};
    std::array<double, engine::anim::kBodyJoints> jc{};
    for (std::size_t j = 0; j < jc.size(); ++j) jc[j] = present(f, J(j)) ? f.confidence[j] : 0.0;
    glm::dvec3 hr(0.0);
    if (present(f, J::left_hip) && present(f, J::right_hip)) hr += pos(f, J::right_hip) - pos(f, J::left_hip);
    if (present(f, J::left_shoulder) && present(f, J::right_shoulder)) hr += pos(f, J::right_shoulder) - pos(f, J::left_shoulder);
    hr.y = 0;
    if (glm::length(hr) > 1e-4) right = glm::normalize(hr);
    const glm::dvec3 fwd(right.z, 0.0, -right.x);  // up x right
    auto body = [&](glm::dvec3 x) { return glm::dvec3(glm::dot(x, right), x.y, glm::dot(x, fwd)); };
    for (std::size_t k = 0; k < kFrameFeatures; ++k) {
      const auto& d = defs[k];
      if (!present(f, d.a) || !present(f, d.b)) {
        v[k] = nan, c[k] = 0;
        continue;
      }
      c[k] = std::min({1.0, double(f.conf(d.a)), double(f.conf(d.b))});
      glm::dvec3 x = pos(f, d.a) - pos(f, d.b);
      if (d.kind == Kind::position) v[k] = body(x)[d.axis] / len[k];
      else if (d.kind == Kind::distance) v[k] = glm::length(x) / len[k];
      else v[k] = glm::length(x) > 1e-6 ? std::acos(std::clamp(x.y / glm::length(x), -1.0, 1.0)) : nan;
    }
    std::array<glm::dvec3, 5> e{};
    for (std::size_t i = 0; i < 5; ++i)
      e[i] = present(f, J::torso) && present(f, kEff[i]) ? body(pos(f, kEff[i]) - pos(f, J::torso)) / eff_len[i] : glm::dvec3(nan);
    r.value.push_back(v), r.conf.push_back(c), r.joint_conf.push_back(jc), r.eff.push_back(e);
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// Reference: window features from a stream's frame features.
struct RefWindow {
  std::vector<double> value, conf;
};

RefWindow ref_window(const FrameFeatures& ff, std::size_t first, std::size_t count, const WindowOptions& o) {
  const auto& table = feature_table(o.layout);
  RefWindow r;
  r.value.assign(table.size(), 0.0);
  r.conf.assign(table.size(), 0.0);
  auto t_rel = [&](std::size_t i) { return ff.times[first + i] - ff.times[first]; };
  auto in = [&](const TimeConfidence& tc, std::size_t i) { return t_rel(i) >= tc.begin_s && t_rel(i) <= tc.end_s; };
  std::vector<double> w(count);
  for (std::size_t i = 0; i < count; ++i) {
    w[i] = ff.weights[first + i];
    for (const auto& tc : o.time_confidence)  // the last interval holding the frame wins
      if (in(tc, i)) w[i] = tc.weight;
  }
  auto x = [&](std::size_t i, std::size_t k) { return double(ff.values(first + i, k)); };
  // weighted mean over frames [lo, hi) where the value is there; NaN when their weight is 0
  auto wmean = [&](std::size_t k, std::size_t lo, std::size_t hi) {
    double sw = 0, s = 0;
    for (std::size_t i = lo; i < hi; ++i)
      if (std::isfinite(x(i, k))) sw += w[i], s += w[i] * x(i, k);
    return sw > 0 ? s / sw : std::numeric_limits<double>::quiet_NaN();
  };
  for (std::size_t f = 0; f < table.size(); ++f) {
    const auto& d = table[f];
    if (d.kind == FeatureKind::speed) {
      const std::size_t e = std::size_t(std::find(kEff.begin(), kEff.end(), J(d.speed_joint)) - kEff.begin());
      // 3-frame median per coordinate (the stream's first and last frames unfiltered); the
      // max(min, min(max, a)) form fixes what a missing neighbour does
      auto filt = [&](std::size_t i) {
        glm::vec3 a = ff.effectors(i, e);
        if (i == 0 || i + 1 >= ff.times.size()) return glm::dvec3(a);
        glm::vec3 p = ff.effectors(i - 1, e), q = ff.effectors(i + 1, e);
        glm::dvec3 m;
        for (int c = 0; c < 3; ++c) m[c] = std::max(std::min(p[c], q[c]), std::min(std::max(p[c], q[c]), a[c]));
        return m;
      };
      double dist = 0, time = 0;
      for (std::size_t i = first; i + 1 < first + count; ++i) {
        glm::dvec3 a = filt(i), b = filt(i + 1);
        double dt = ff.times[i + 1] - ff.times[i];
        if (!std::isfinite(a.x) || !std::isfinite(b.x) || dt <= 0) continue;
        double step = d.speed_axis < 0 ? glm::length(b - a) : std::abs(b[d.speed_axis] - a[d.speed_axis]);
        dist += w[i - first] * step;
        time += w[i - first] * dt;
      }
      double sc = 0;
      for (std::size_t i = first; i < first + count; ++i)
        sc += std::min(ff.joint_conf(i, std::size_t(d.speed_joint)), ff.joint_conf(i, std::size_t(J::torso)));
      if (time > 0) r.value[f] = dist / time, r.conf[f] = sc / double(count);
      continue;
    }
    const std::size_t k = std::size_t(d.frame_feature);
    double mean;
    if (o.literal_eq3) {
      // the printed eq. 3: plain mean minus, per interval, (1 - weight) times the interval's plain mean
      double s = 0;
      std::size_t n = 0;
      for (std::size_t i = 0; i < count; ++i)
        if (std::isfinite(x(i, k))) s += x(i, k), ++n;
      if (n == 0) continue;
      mean = s / double(n);
      for (const auto& tc : o.time_confidence) {
        double is = 0;
        std::size_t in_n = 0;
        for (std::size_t i = 0; i < count; ++i)
          if (in(tc, i) && std::isfinite(x(i, k))) is += x(i, k), ++in_n;
        if (in_n > 0) mean -= (1.0 - tc.weight) * is / double(in_n);
      }
    } else {
      mean = wmean(k, 0, count);
      if (!std::isfinite(mean)) continue;
    }
    double conf = 0;
    for (std::size_t i = 0; i < count; ++i) conf += ff.confidence(first + i, k);
    r.conf[f] = conf / double(count);
    if (d.kind == FeatureKind::mean) {
      r.value[f] = mean;
    } else if (d.kind == FeatureKind::stddev) {
      double sw = 0, var = 0;
      for (std::size_t i = 0; i < count; ++i)
        if (std::isfinite(x(i, k))) sw += w[i], var += w[i] * (x(i, k) - mean) * (x(i, k) - mean);
      r.value[f] = sw > 0 ? std::sqrt(var / sw) : 0.0;
    } else {
      double m1 = wmean(k, 0, count / 2), m2 = wmean(k, count / 2, count);
      r.value[f] = std::isfinite(m1) && std::isfinite(m2) ? m2 - m1 : 0.0;
    }
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// Reference: body scale (feature_layout.hpp's rules; the fill-in proportions are the library's).
double upper_median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double seg(const std::vector<BodyFrame>& frames, J a, J b) {
  std::vector<double> good, any;
  for (const auto& f : frames) {
    if (!present(f, a) || !present(f, b)) continue;
    float l = glm::length(f[a] - f[b]);
    if (!(l > 1e-4f)) continue;
    any.push_back(l);
    if (f.conf(a) >= 0.5f && f.conf(b) >= 0.5f) good.push_back(l);
  }
  if (good.size() >= 3 || (!good.empty() && good.size() * 4 >= any.size())) return upper_median(good);
  return upper_median(any);
}
double pos_or_nan(std::initializer_list<double> v) {
  for (double x : v)
    if (std::isfinite(x) && x > 0) return x;
  return std::numeric_limits<double>::quiet_NaN();
}
double ref_chain_height(const std::vector<BodyFrame>& frames) {
  auto bone = [&](J a, J b) {
    std::vector<double> l;
    for (const auto& f : frames)
      if (present(f, a) && present(f, b)) l.push_back(glm::length(f[a] - f[b]));
    return float(upper_median(l));
  };
  std::vector<double> trunk;
  for (const auto& f : frames)
    if (present(f, J::torso) && present(f, J::left_hip) && present(f, J::right_hip))
      trunk.push_back(glm::length(f[J::torso] - 0.5f * (f[J::left_hip] + f[J::right_hip])));
  float head = bone(J::head, J::neck), neck = bone(J::neck, J::torso), t = float(upper_median(trunk));
  float ll = bone(J::left_hip, J::left_knee) + bone(J::left_knee, J::left_foot);
  float lr = bone(J::right_hip, J::right_knee) + bone(J::right_knee, J::right_foot);
  float leg = std::isfinite(ll) && std::isfinite(lr) ? 0.5f * (ll + lr) : std::isfinite(ll) ? ll : lr;
  double h = double(head) + double(neck) + double(t) + double(leg);
  return std::isfinite(h) && h > 0.1 ? h : std::numeric_limits<double>::quiet_NaN();
}
std::optional<BodyScale> ref_body_scale(const std::vector<BodyFrame>& frames) {
  BodyScale s;
  for (const auto& f : frames) {
    int seen = 0;
    for (std::size_t j = 0; j < engine::anim::kBodyJoints; ++j) seen += present(f, J(j));
    s.frames_used += seen >= 3;
  }
  const J sh[2] = {J::left_shoulder, J::right_shoulder}, el[2] = {J::left_elbow, J::right_elbow},
          ha[2] = {J::left_hand, J::right_hand}, hi[2] = {J::left_hip, J::right_hip}, kn[2] = {J::left_knee, J::right_knee},
          fo[2] = {J::left_foot, J::right_foot};
  double fore[2], shank[2];
  for (int k = 0; k < 2; ++k) {
    s.upper_arm[k] = seg(frames, sh[k], el[k]);
    fore[k] = seg(frames, el[k], ha[k]);
    s.thigh[k] = seg(frames, hi[k], kn[k]);
    shank[k] = seg(frames, kn[k], fo[k]);
  }
  for (int k = 0; k < 2; ++k) {
    s.upper_arm[k] = pos_or_nan({s.upper_arm[k], s.upper_arm[1 - k]});
    fore[k] = pos_or_nan({fore[k], fore[1 - k]});
    s.thigh[k] = pos_or_nan({s.thigh[k], s.thigh[1 - k]});
    shank[k] = pos_or_nan({shank[k], shank[1 - k]});
  }
  double trunk = pos_or_nan({seg(frames, J::neck, J::torso) * 2.0, seg(frames, J::left_shoulder, J::left_hip),
                             seg(frames, J::right_shoulder, J::right_hip)});
  s.head = seg(frames, J::neck, J::head);
  double h = ref_chain_height(frames);
  for (int k = 0; k < 2; ++k) s.arm[k] = s.upper_arm[k] + fore[k], s.leg[k] = s.thigh[k] + shank[k];
  double arm = pos_or_nan({0.5 * (s.arm[0] + s.arm[1])}), leg = pos_or_nan({0.5 * (s.leg[0] + s.leg[1])});
  if (!std::isfinite(h)) h = pos_or_nan({leg / 0.58, arm / 0.35, trunk / 0.30});
  if (!std::isfinite(h) || h < 0.2) return std::nullopt;
  s.height = h;
  for (int k = 0; k < 2; ++k) {
    if (!std::isfinite(s.arm[k])) s.arm[k] = std::isfinite(s.upper_arm[k]) ? s.upper_arm[k] / 0.57 : pos_or_nan({arm, h * 0.35});
    if (!std::isfinite(s.leg[k])) s.leg[k] = std::isfinite(s.thigh[k]) ? s.thigh[k] / 0.49 : pos_or_nan({leg, h * 0.58});
    if (!std::isfinite(s.upper_arm[k])) s.upper_arm[k] = s.arm[k] * 0.57;
    if (!std::isfinite(s.thigh[k])) s.thigh[k] = s.leg[k] * 0.49;
  }
  if (!std::isfinite(s.head)) s.head = h * 0.12;
  return s;
}

// ---------------------------------------------------------------------------------------------
bool close(double lib, double ref, double tol) {
  if (std::isnan(ref) || std::isnan(lib)) return std::isnan(ref) && std::isnan(lib);
  return std::abs(lib - ref) <= tol * std::max(1.0, std::abs(ref));
}

// The windows each stream is cut into: every length from 1 to 7 frames, a 2 s window, the whole
// stream, at the start, the middle and the end (so the speed filter meets both stream ends).
std::vector<std::pair<std::size_t, std::size_t>> windows(std::size_t n) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t len : {std::size_t(1), std::size_t(2), std::size_t(3), std::size_t(4), std::size_t(7), std::size_t(60), n}) {
    if (len > n || len == 0) continue;
    for (std::size_t first : {std::size_t(0), (n - len) / 2, n - len}) out.push_back({first, len});
  }
  return out;
}

std::vector<WindowOptions> options_for(Layout layout) {
  std::vector<WindowOptions> out;
  WindowOptions o;
  o.layout = layout;
  out.push_back(o);                                       // the stream's own weights
  o.time_confidence = {{0.2, 0.6, 0.25f}, {0.5, 1.1, 0.0f}};  // overlapping intervals, the last wins
  out.push_back(o);
  o.literal_eq3 = true;
  out.push_back(o);
  o.literal_eq3 = false;
  o.time_confidence = {{0.0, 1e9, 0.0f}};  // everything weight 0: no mean, no speed
  out.push_back(o);
  o.time_confidence = {{0.0, 0.05, 0.0f}, {1.0, 1e9, 0.5f}};
  out.push_back(o);
  return out;
}

}  // namespace

TEST(FeaturesSpeed, BodyScaleMatchesReference) {
  for (const auto& s : streams()) {
    SCOPED_TRACE(s.name);
    auto lib = body_scale_estimate(s.frames);
    auto ref = ref_body_scale(s.frames);
    ASSERT_EQ(bool(lib), bool(ref));
    if (!lib) continue;
    dump().add_scale(*lib);
    EXPECT_EQ(lib->frames_used, ref->frames_used);
    EXPECT_TRUE(close(lib->height, ref->height, 1e-12)) << lib->height << " vs " << ref->height;
    EXPECT_TRUE(close(lib->head, ref->head, 1e-12));
    for (int k = 0; k < 2; ++k) {
      EXPECT_TRUE(close(lib->arm[k], ref->arm[k], 1e-12)) << k;
      EXPECT_TRUE(close(lib->leg[k], ref->leg[k], 1e-12)) << k;
      EXPECT_TRUE(close(lib->upper_arm[k], ref->upper_arm[k], 1e-12)) << k;
      EXPECT_TRUE(close(lib->thigh[k], ref->thigh[k], 1e-12)) << k;
    }
    auto h = stream_body_height(s.frames);
    ASSERT_TRUE(bool(h));
    double rh = ref_chain_height(s.frames);
    EXPECT_TRUE(close(*h, std::isfinite(rh) ? rh : ref->height, 1e-12));
    dump().add(&*h, 1);
    // short stretches (a query window's own estimate), including ones that hold no body
    for (std::size_t len : {std::size_t(1), std::size_t(5), std::size_t(60)}) {
      if (len > s.frames.size()) continue;
      std::vector<BodyFrame> part(s.frames.begin(), s.frames.begin() + long(len));
      auto l2 = body_scale_estimate(part);
      auto r2 = ref_body_scale(part);
      ASSERT_EQ(bool(l2), bool(r2)) << len;
      if (!l2) continue;
      dump().add_scale(*l2);
      EXPECT_TRUE(close(l2->height, r2->height, 1e-12)) << len;
      EXPECT_TRUE(close(l2->arm[0] + l2->arm[1] + l2->leg[0] + l2->leg[1] + l2->head,
                        r2->arm[0] + r2->arm[1] + r2->leg[0] + r2->leg[1] + r2->head, 1e-12))
          << len;
    }
  }
}

// The tilt features' polynomial acos against libm's double acos at every 2^-16 step of [-1, 1]
// and at the float neighbours of -1, 0 and 1 (where acos is steepest or the sign flips).
TEST(FeaturesSpeed, TiltAcosAgreesWithLibm) {
  double worst = 0;
  auto check = [&](float x) {
    const double err = std::abs(double(tilt_acos(x)) - std::acos(double(x)));
    worst = std::max(worst, err);
    ASSERT_LE(err, 1e-6) << "x = " << x;
  };
  for (int i = -65536; i <= 65536; ++i) check(float(i) / 65536.0f);
  for (float edge : {-1.0f, 0.0f, 1.0f}) {
    float lo = edge, hi = edge;
    for (int k = 0; k < 64; ++k) {
      lo = std::nextafter(lo, -2.0f), hi = std::nextafter(hi, 2.0f);
      if (lo >= -1.0f) check(lo);
      if (hi <= 1.0f) check(hi);
    }
  }
  EXPECT_EQ(tilt_acos(1.0f), 0.0f);
  EXPECT_NEAR(tilt_acos(-1.0f), 3.14159265358979, 1e-6);
  EXPECT_NEAR(tilt_acos(0.0f), 1.5707963267949, 1e-7);
  std::printf("largest error %.2e rad\n", worst);
}

TEST(FeaturesSpeed, FrameFeaturesMatchReference) {
  std::size_t checked = 0;
  for (const auto& s : streams()) {
    SCOPED_TRACE(s.name);
    auto scale = body_scale_estimate(s.frames);
    ASSERT_TRUE(bool(scale));
    for (Normalise norm : {Normalise::height, Normalise::limbs}) {
      FrameFeatures ff = frame_features(s.frames, *scale, norm);
      dump().add_ff(ff);
      RefFrames ref = ref_frame_features(s.frames, *scale, norm);
      ASSERT_EQ(ff.values.rows(), s.frames.size());
      ASSERT_EQ(ff.values.cols(), kFrameFeatures);
      EXPECT_EQ(ff.normalise, norm);
      int bad = 0;
      for (std::size_t i = 0; i < s.frames.size() && bad < 5; ++i) {
        EXPECT_EQ(ff.times[i], s.frames[i].time_s);
        EXPECT_EQ(ff.weights[i], s.frames[i].weight);
        for (std::size_t k = 0; k < kFrameFeatures; ++k) {
          // tilts: acos in float is steep near vertical, a few 1e-4 rad from the double value
          const double tol = k >= 19 && k < 25 ? 2e-3 : 2e-5;
          if (!close(ff.values(i, k), ref.value[i][k], tol) || ff.confidence(i, k) != float(ref.conf[i][k])) {
            ADD_FAILURE() << "frame " << i << " feature " << k << ": " << ff.values(i, k) << " vs " << ref.value[i][k]
                          << ", confidence " << ff.confidence(i, k) << " vs " << ref.conf[i][k];
            ++bad;
          }
          ++checked;
        }
        for (std::size_t j = 0; j < engine::anim::kBodyJoints; ++j) EXPECT_EQ(ff.joint_conf(i, j), float(ref.joint_conf[i][j]));
        for (std::size_t e = 0; e < 5; ++e)
          for (int c = 0; c < 3; ++c)
            if (!close(ff.effectors(i, e)[c], ref.eff[i][e][c], 2e-5)) {
              ADD_FAILURE() << "frame " << i << " effector " << e << ": " << ff.effectors(i, e)[c] << " vs " << ref.eff[i][e][c];
              ++bad;
            }
      }
    }
    // the height-only overload is the height normalisation
    FrameFeatures a = frame_features(s.frames, scale->height);
    BodyScale hs;
    hs.height = scale->height;
    RefFrames ra = ref_frame_features(s.frames, hs, Normalise::height);
    for (std::size_t i = 0; i < s.frames.size(); ++i)
      for (std::size_t k = 0; k < kPaperFrameFeatures; ++k)
        ASSERT_TRUE(close(a.values(i, k), ra.value[i][k], k >= 19 ? 2e-3 : 2e-5)) << i << " " << k;
  }
  EXPECT_GT(checked, 100000u);
}

TEST(FeaturesSpeed, WindowFeaturesMatchReference) {
  std::size_t checked = 0;
  for (const auto& s : streams()) {
    SCOPED_TRACE(s.name);
    auto scale = body_scale_estimate(s.frames).value();
    for (Layout layout : {Layout::paper, Layout::motion, Layout::limbs}) {
      FrameFeatures ff = frame_features(s.frames, scale, layout_normalise(layout));
      const auto& table = feature_table(layout);
      std::vector<float> v(table.size()), c(table.size());
      int bad = 0;
      for (const auto& o : options_for(layout))
        for (auto [first, count] : windows(s.frames.size())) {
          std::fill(v.begin(), v.end(), -7.0f);
          std::fill(c.begin(), c.end(), -7.0f);
          window_features(v, c, ff, first, count, o);
          dump().add(v.data(), v.size());
          dump().add(c.data(), c.size());
          RefWindow ref = ref_window(ff, first, count, o);
          for (std::size_t f = 0; f < table.size(); ++f) {
            ++checked;
            if (bad < 5 && (!close(v[f], ref.value[f], 1e-5) || !close(c[f], ref.conf[f], 1e-6))) {
              ADD_FAILURE() << layout_name(layout) << " " << table[f].name << " window " << first << "+" << count
                            << (o.literal_eq3 ? " literal" : "") << " tc " << o.time_confidence.size() << ": " << v[f] << " vs "
                            << ref.value[f] << ", confidence " << c[f] << " vs " << ref.conf[f];
              ++bad;
            }
          }
          auto jc = window_joint_confidence(ff, first, count);
          dump().add(jc.data(), jc.size());
          for (std::size_t j = 0; j < jc.size(); ++j) {
            double sum = 0;
            for (std::size_t i = first; i < first + count; ++i) sum += ff.joint_conf(i, j);
            EXPECT_NEAR(jc[j], sum / double(count), 1e-6);
          }
        }
    }
  }
  EXPECT_GT(checked, 500000u);
}

// Scratch buffers reused between calls (and per thread) must not leak one call into the next: the
// same window gives the same bits whatever was computed before it, on any thread.
TEST(FeaturesSpeed, RepeatedAndConcurrentCallsGiveTheSameBits) {
  const auto& all = streams();
  auto compute = [&](std::size_t si, Layout layout, std::size_t first, std::size_t count) {
    auto scale = body_scale_estimate(all[si].frames).value();
    FrameFeatures ff = frame_features(all[si].frames, scale, layout_normalise(layout));
    std::vector<float> v(feature_table(layout).size()), c(v.size());
    WindowOptions o;
    o.layout = layout;
    window_features(v, c, ff, first, count, o);
    v.insert(v.end(), c.begin(), c.end());
    return v;
  };
  auto same_bits = [](const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
  };
  const std::size_t si = all.size() - 1;
  const std::size_t n = all[si].frames.size();
  auto base = compute(si, Layout::limbs, n / 3, std::min<std::size_t>(60, n - n / 3));
  (void)compute(0, Layout::paper, 0, 1);
  (void)compute(1, Layout::limbs, 0, all[1].frames.size());
  EXPECT_TRUE(same_bits(base, compute(si, Layout::limbs, n / 3, std::min<std::size_t>(60, n - n / 3))));
  std::vector<std::vector<float>> got(4);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < got.size(); ++t)
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 20; ++rep) {
        (void)compute(t % all.size(), Layout::motion, 0, std::min<std::size_t>(40, all[t % all.size()].frames.size()));
        got[t] = compute(si, Layout::limbs, n / 3, std::min<std::size_t>(60, n - n / 3));
      }
    });
  for (auto& th : threads) th.join();
  for (const auto& g : got) EXPECT_TRUE(same_bits(base, g));
}
