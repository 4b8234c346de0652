#include <engine/anim/sensor_model.hpp>

#include <engine/core/fs.hpp>
#include <engine/core/text.hpp>

#include <fmt/core.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <vector>

namespace engine::anim {
namespace {

using J = BodyJoint;
constexpr std::size_t idx(J j) { return std::size_t(j); }

std::string num(double v) {
  if (v == 0.0) v = 0.0;  // no "-0"
  return fmt::format("{:.6g}", v);
}

std::optional<double> parse_double(std::string_view s) {
  double v = 0.0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t s = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > s) out.push_back(line.substr(s, i - s));
  }
  return out;
}

bool valid_name(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}

bool finite3(const glm::vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// --- jitter: second differences at lags 1 and 2 ---------------------------------------------
// For AR(1) noise with std s and coefficient a, e_k = x[t+k] - 2 x[t] + x[t-k] has variance
// s^2 (6 - 8 a^k + 2 a^2k); smooth motion adds only (acceleration k^2 dt^2)^2, small on still
// windows. The ratio V2 / V1 = (1 + a)(3 - a^2) / (3 - a) runs from 1 (white) to 2 (a -> 1).
double second_diff_gain(double a, int k) { return 6.0 - 8.0 * std::pow(a, k) + 2.0 * std::pow(a, 2 * k); }

double ar_from_ratio(double ratio, double a_max) {
  auto g = [](double a) { return second_diff_gain(a, 2) / second_diff_gain(a, 1); };
  if (ratio <= g(0.0)) return 0.0;
  if (ratio >= g(a_max)) return a_max;
  double lo = 0.0, hi = a_max;
  for (int it = 0; it < 60; ++it) {
    double mid = 0.5 * (lo + hi);
    (g(mid) < ratio ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Variance after trimming beyond 5 MAD-sigmas (tracking swaps and glitches are not jitter).
double trimmed_var(const std::vector<double>& v) {
  std::vector<double> ab;
  ab.reserve(v.size());
  for (double x : v) ab.push_back(std::abs(x));
  double cut = 5.0 * median(ab) / 0.6745;
  if (!(cut > 0.0)) cut = std::numeric_limits<double>::infinity();
  double s = 0.0;
  std::size_t c = 0;
  for (double x : v)
    if (std::abs(x) <= cut) s += x * x, ++c;
  return c ? s / double(c) : 0.0;
}

struct Residuals {
  std::vector<double> e1, e2;  // second differences at lags 1 and 2, every axis
};
}  // namespace

double SensorModel::jitter_coefficient(std::size_t j, double rate) const {
  double lag1 = std::clamp(joints[j].jitter_lag1, 0.0, 0.999);
  if (lag1 <= 0.0) return 0.0;
  return std::pow(lag1, 30.0 / rate);
}

std::string sensor_model_to_text(const SensorModel& m) {
  std::string s = fmt::format("{} {}\n", kSensorModelMagic, kSensorModelVersion);
  s += fmt::format("name {}\nfps {}\n", m.name, num(m.fps));
  const auto& p = m.placement;
  s += "# placement against mocap (body_map_auto): width ratios; offsets as fractions of a segment\n";
  s += fmt::format("shoulder_width_ratio {}\nhip_width_ratio {}\n", num(p.shoulder_width_ratio), num(p.hip_width_ratio));
  s += fmt::format("hand_offset {}\nfoot_offset {}\nhead_offset {}\n", num(p.hand_offset), num(p.foot_offset),
                   num(p.head_offset));
  s += fmt::format("neck_offset {}\ntorso_offset {}\n", num(p.neck_offset), num(p.torso_offset));
  s += fmt::format("body_loss {} {}\n", num(m.body_loss_share), num(m.body_loss_mean_s));
  s += fmt::format("inferred_jitter_scale {}\n", num(m.inferred_jitter_scale));
  s += "# joint name jitter_m lag1_30hz loss_share loss_mean_s inferred_share inferred_mean_s inferred_confidence\n";
  for (std::size_t j = 0; j < kBodyJoints; ++j) {
    const auto& q = m.joints[j];
    s += fmt::format("joint {} {} {} {} {} {} {} {}\n", body_joint_name(j), num(q.jitter_m), num(q.jitter_lag1),
                     num(q.loss_share), num(q.loss_mean_s), num(q.inferred_share), num(q.inferred_mean_s),
                     num(q.inferred_confidence));
  }
  return s;
}

core::Result<SensorModel> sensor_model_parse(std::string_view text, const std::string& file) {
  text = core::without_bom(text);
  using core::ErrorCode;
  SensorModel m;
  std::set<std::string> seen;
  std::array<bool, kBodyJoints> joint_seen{};
  bool header = false;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    auto tok = tokens(line);
    if (tok.empty()) {
      if (end == text.size()) break;
      continue;
    }
    if (!header) {
      if (tok[0] != kSensorModelMagic)
        return core::fail(ErrorCode::parse_error, "{}:{}: not a sensor model (expected '{} {}' first)", file, line_no,
                          kSensorModelMagic, kSensorModelVersion);
      if (tok.size() != 2 || tok[1] != std::to_string(kSensorModelVersion))
        return core::fail(ErrorCode::unsupported, "{}:{}: unsupported sensor model version '{}' (this build reads {})",
                          file, line_no, tok.size() > 1 ? core::excerpt(tok[1]) : std::string(), kSensorModelVersion);
      header = true;
      continue;
    }
    const std::string key(tok[0]);
    // numbers after the key (or after the joint name), each finite and in its range
    auto numbers = [&](std::size_t first, std::size_t count) -> core::Result<std::vector<double>> {
      if (tok.size() != first + count)
        return core::fail(ErrorCode::parse_error, "{}:{}: '{}' takes {} value{}, found {}", file, line_no, key, count,
                          count == 1 ? "" : "s", tok.size() - first);
      std::vector<double> v;
      for (std::size_t i = first; i < tok.size(); ++i) {
        auto d = parse_double(tok[i]);
        if (!d) return core::fail(ErrorCode::parse_error, "{}:{}: '{}': '{}' is not a number", file, line_no, core::excerpt(key), core::excerpt(tok[i]));
        if (!std::isfinite(*d))
          return core::fail(ErrorCode::parse_error, "{}:{}: '{}': value {} is not finite", file, line_no, core::excerpt(key), core::excerpt(tok[i]));
        v.push_back(*d);
      }
      return v;
    };
    auto range = [&](double v, double lo, double hi, bool lo_open, bool hi_open, std::string_view what) -> core::Status {
      bool ok = (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
      if (!ok)
        return core::fail(ErrorCode::parse_error, "{}:{}: {} {} outside {}{}, {}{}", file, line_no, what, num(v),
                          lo_open ? "(" : "[", num(lo), num(hi), hi_open ? ")" : "]");
      return {};
    };
    if (key == "joint") {
      if (tok.size() < 2) return core::fail(ErrorCode::parse_error, "{}:{}: 'joint' needs a joint name", file, line_no);
      auto bj = body_joint_parse(tok[1]);
      if (!bj) return core::fail(ErrorCode::parse_error, "{}:{}: unknown joint '{}'", file, line_no, core::excerpt(tok[1]));
      auto j = std::size_t(*bj);
      if (joint_seen[j]) return core::fail(ErrorCode::parse_error, "{}:{}: joint '{}' given twice", file, line_no, core::excerpt(tok[1]));
      joint_seen[j] = true;
      auto v = numbers(2, 7);
      if (!v) return core::unexpected(v.error());
      const auto& x = *v;
      ENGINE_TRY_STATUS(range(x[0], 0, 1, false, false, "jitter_m"));
      ENGINE_TRY_STATUS(range(x[1], 0, 0.999, false, false, "lag1"));
      ENGINE_TRY_STATUS(range(x[2], 0, 1, false, true, "loss_share"));
      ENGINE_TRY_STATUS(range(x[3], 0, 1e4, true, false, "loss_mean_s"));
      ENGINE_TRY_STATUS(range(x[4], 0, 1, false, true, "inferred_share"));
      ENGINE_TRY_STATUS(range(x[5], 0, 1e4, true, false, "inferred_mean_s"));
      ENGINE_TRY_STATUS(range(x[6], 0, 1, false, false, "inferred_confidence"));
      m.joints[j] = {x[0], x[1], x[2], x[3], x[4], x[5], x[6]};
      continue;
    }
    static const std::set<std::string> kKeys = {"name", "fps", "shoulder_width_ratio", "hip_width_ratio",
                                                "hand_offset", "foot_offset", "head_offset", "neck_offset",
                                                "torso_offset", "body_loss", "inferred_jitter_scale"};
    if (!kKeys.count(key)) return core::fail(ErrorCode::parse_error, "{}:{}: unknown key '{}'", file, line_no, core::excerpt(key));
    if (!seen.insert(key).second) return core::fail(ErrorCode::parse_error, "{}:{}: '{}' given twice", file, line_no, core::excerpt(key));
    if (key == "name") {
      if (tok.size() != 2 || !valid_name(tok[1]))
        return core::fail(ErrorCode::parse_error, "{}:{}: 'name' takes one word of letters, digits, '_', '-', '.'", file,
                          line_no);
      m.name = std::string(tok[1]);
      continue;
    }
    auto v = numbers(1, key == "body_loss" ? 2 : 1);
    if (!v) return core::unexpected(v.error());
    double x = (*v)[0];
    auto& p = m.placement;
    struct Field {
      const char* key;
      double* dst;
      double lo, hi;
      bool lo_open, hi_open;
    };
    const Field fields[] = {
        {"fps", &m.fps, 0, 1000, true, false},
        {"shoulder_width_ratio", &p.shoulder_width_ratio, 0.2, 5, true, true},
        {"hip_width_ratio", &p.hip_width_ratio, 0.2, 5, true, true},
        {"hand_offset", &p.hand_offset, -1, 2, false, false},
        {"foot_offset", &p.foot_offset, -1, 2, false, false},
        {"head_offset", &p.head_offset, -1, 2, false, false},
        {"neck_offset", &p.neck_offset, -1, 1, false, false},
        {"torso_offset", &p.torso_offset, -1, 1, false, false},
        {"inferred_jitter_scale", &m.inferred_jitter_scale, 0.1, 20, false, false},
    };
    for (const auto& fd : fields)
      if (key == fd.key) {
        ENGINE_TRY_STATUS(range(x, fd.lo, fd.hi, fd.lo_open, fd.hi_open, key));
        *fd.dst = x;
      }
    if (key == "body_loss") {
      ENGINE_TRY_STATUS(range(x, 0, 1, false, true, "body_loss share"));
      ENGINE_TRY_STATUS(range((*v)[1], 0, 1e4, true, false, "body_loss mean_s"));
      m.body_loss_share = x;
      m.body_loss_mean_s = (*v)[1];
    }
  }
  if (!header) return core::fail(ErrorCode::parse_error, "{}:1: empty file (expected '{} {}')", file, kSensorModelMagic,
                                 kSensorModelVersion);
  for (const auto& key : {"name", "fps", "shoulder_width_ratio", "hip_width_ratio", "hand_offset", "foot_offset",
                          "head_offset", "neck_offset", "torso_offset", "body_loss", "inferred_jitter_scale"})
    if (!seen.count(key)) return core::fail(ErrorCode::parse_error, "{}:{}: missing key '{}'", file, line_no, key);
  for (std::size_t j = 0; j < kBodyJoints; ++j)
    if (!joint_seen[j])
      return core::fail(ErrorCode::parse_error, "{}:{}: missing 'joint {}' line", file, line_no, body_joint_name(j));
  return m;
}

core::Result<SensorModel> sensor_model_load(const std::filesystem::path& path) {
  auto text = core::read_file(path);
  if (!text) return core::unexpected(text.error());
  return sensor_model_parse(*text, path.string());
}

core::Status sensor_model_save(const SensorModel& model, const std::filesystem::path& path) {
  return core::write_file_atomic(path, sensor_model_to_text(model));
}

std::array<glm::vec3, kBodyJoints> sensor_place(const SensorPlacement& pl, const std::array<glm::vec3, kBodyJoints>& p) {
  auto out = p;
  glm::vec3 sc = 0.5f * (p[idx(J::left_shoulder)] + p[idx(J::right_shoulder)]);
  glm::vec3 hc = 0.5f * (p[idx(J::left_hip)] + p[idx(J::right_hip)]);
  for (J j : {J::left_shoulder, J::right_shoulder}) out[idx(j)] = sc + float(pl.shoulder_width_ratio) * (p[idx(j)] - sc);
  for (J j : {J::left_hip, J::right_hip}) out[idx(j)] = hc + float(pl.hip_width_ratio) * (p[idx(j)] - hc);
  glm::vec3 axis = sc - hc;
  float trunk = glm::length(axis);
  if (trunk > 1e-6f) {
    out[idx(J::torso)] += float(pl.torso_offset) * axis;
    out[idx(J::neck)] += float(pl.neck_offset) * axis;
  }
  out[idx(J::head)] = out[idx(J::neck)] + float(1.0 + pl.head_offset) * (p[idx(J::head)] - p[idx(J::neck)]);
  for (auto [e, h] : {std::pair{J::left_elbow, J::left_hand}, std::pair{J::right_elbow, J::right_hand},
                      std::pair{J::left_knee, J::left_foot}, std::pair{J::right_knee, J::right_foot}}) {
    double f = (h == J::left_hand || h == J::right_hand) ? pl.hand_offset : pl.foot_offset;
    out[idx(h)] = p[idx(e)] + float(1.0 + f) * (p[idx(h)] - p[idx(e)]);
  }
  return out;
}

// --- fitting ------------------------------------------------------------------------------------

namespace {

// Placement measures of one group of streams (all sensor or all mocap), size-normalised per stream.
struct PlacementSamples {
  std::vector<double> shoulder, hip, forearm, shank, head;  // length / stream body scale
  std::vector<double> torso_frac, neck_frac;
};

double stream_rate(const BodyStream& s) {
  std::vector<double> d;
  for (std::size_t f = 1; f < s.frames.size(); ++f) d.push_back(s.frames[f].time_s - s.frames[f - 1].time_s);
  double m = median(d);
  if (!(m > 0.0)) return 0.0;
  double rate = 1.0 / m;
  double r = std::round(rate);
  return std::abs(rate - r) < 0.02 * r ? r : rate;
}

// A joint's position is usable for placement: finite, and tracked unless `any_conf`.
bool usable(const BodyFrame& f, J j, bool any_conf, double thr) {
  return finite3(f[j]) && (any_conf || f.conf(j) >= thr);
}

void collect_placement(const BodyStream& s, std::size_t stride, const std::array<bool, kBodyJoints>& any_conf,
                       double thr, const std::array<double, kBodyJoints>& sigma, PlacementSamples& out) {
  // body scale: median of upper-arm and thigh lengths in this stream
  auto ok = [&](const BodyFrame& f, J j) { return usable(f, j, any_conf[idx(j)], thr); };
  std::vector<double> scale;
  for (std::size_t i = 0; i < s.frames.size(); i += stride) {
    const auto& f = s.frames[i];
    for (auto [a, b] : {std::pair{J::left_shoulder, J::left_elbow}, std::pair{J::right_shoulder, J::right_elbow},
                        std::pair{J::left_hip, J::left_knee}, std::pair{J::right_hip, J::right_knee}})
      if (ok(f, a) && ok(f, b)) scale.push_back(glm::length(f[a] - f[b]));
  }
  if (scale.size() < 10) return;
  // noise inflates a length: E|d + n|^2 = d^2 + 3 (sa^2 + sb^2); correct the median for it
  auto corrected = [&](double len, J a, J b) {
    double bias = 3.0 * (sigma[idx(a)] * sigma[idx(a)] + sigma[idx(b)] * sigma[idx(b)]);
    return std::sqrt(std::max(1e-12, len * len - bias));
  };
  double sc_med = median(scale);
  {
    // the scale's own bias: its joints' mean noise
    double bias = 3.0 * (sigma[idx(J::left_shoulder)] * sigma[idx(J::left_shoulder)] +
                         sigma[idx(J::left_elbow)] * sigma[idx(J::left_elbow)] +
                         sigma[idx(J::left_hip)] * sigma[idx(J::left_hip)] +
                         sigma[idx(J::left_knee)] * sigma[idx(J::left_knee)]) / 2.0;
    sc_med = std::sqrt(std::max(1e-12, sc_med * sc_med - bias));
  }
  if (!(sc_med > 0.05)) return;
  std::vector<double> shoulder, hip, forearm, shank, head, torso_frac, neck_frac;
  for (std::size_t i = 0; i < s.frames.size(); i += stride) {
    const auto& f = s.frames[i];
    if (ok(f, J::left_shoulder) && ok(f, J::right_shoulder))
      shoulder.push_back(glm::length(f[J::left_shoulder] - f[J::right_shoulder]));
    if (ok(f, J::left_hip) && ok(f, J::right_hip)) hip.push_back(glm::length(f[J::left_hip] - f[J::right_hip]));
    for (auto [e, h] : {std::pair{J::left_elbow, J::left_hand}, std::pair{J::right_elbow, J::right_hand}})
      if (ok(f, e) && ok(f, h)) forearm.push_back(glm::length(f[h] - f[e]));
    for (auto [k, a] : {std::pair{J::left_knee, J::left_foot}, std::pair{J::right_knee, J::right_foot}})
      if (ok(f, k) && ok(f, a)) shank.push_back(glm::length(f[a] - f[k]));
    if (ok(f, J::neck) && ok(f, J::head)) head.push_back(glm::length(f[J::head] - f[J::neck]));
    bool trunk = ok(f, J::left_shoulder) && ok(f, J::right_shoulder) && ok(f, J::left_hip) && ok(f, J::right_hip);
    if (trunk) {
      glm::dvec3 sc = 0.5 * (glm::dvec3(f[J::left_shoulder]) + glm::dvec3(f[J::right_shoulder]));
      glm::dvec3 hc = 0.5 * (glm::dvec3(f[J::left_hip]) + glm::dvec3(f[J::right_hip]));
      glm::dvec3 axis = sc - hc;
      double t2 = glm::dot(axis, axis);
      if (t2 > 1e-6) {
        if (ok(f, J::torso)) torso_frac.push_back(glm::dot(glm::dvec3(f[J::torso]) - hc, axis) / t2);
        if (ok(f, J::neck)) neck_frac.push_back(glm::dot(glm::dvec3(f[J::neck]) - sc, axis) / t2);
      }
    }
  }
  // one normalised median per stream and measure (streams weigh equally, frames within a stream too)
  auto push = [&](std::vector<double>& dst, const std::vector<double>& v, J a, J b) {
    if (v.size() >= 10) dst.push_back(corrected(median(v), a, b) / sc_med);
  };
  push(out.shoulder, shoulder, J::left_shoulder, J::right_shoulder);
  push(out.hip, hip, J::left_hip, J::right_hip);
  push(out.forearm, forearm, J::left_elbow, J::left_hand);
  push(out.shank, shank, J::left_knee, J::left_foot);
  push(out.head, head, J::neck, J::head);
  if (torso_frac.size() >= 10) out.torso_frac.push_back(median(torso_frac));
  if (neck_frac.size() >= 10) out.neck_frac.push_back(median(neck_frac));
}

}  // namespace

core::Result<SensorModel> sensor_model_fit(std::span<const BodyStream> real, std::span<const BodyStream> mocap,
                                           const SensorFitOptions& o) {
  using core::ErrorCode;
  if (!valid_name(o.name)) return core::fail(ErrorCode::invalid_argument, "sensor_model_fit: bad model name '{}'", o.name);
  if (real.empty()) return core::fail(ErrorCode::invalid_argument, "sensor_model_fit: no sensor streams");
  if (mocap.empty()) return core::fail(ErrorCode::invalid_argument, "sensor_model_fit: no mocap reference streams");
  SensorModel m;
  m.name = o.name;

  // native rate: median over streams of each stream's regular frame step
  std::vector<double> rates;
  for (const auto& s : real)
    if (double r = stream_rate(s); r > 0.0) rates.push_back(r);
  if (rates.empty()) return core::fail(ErrorCode::invalid_argument, "sensor_model_fit: no stream has two frames");
  m.fps = median(rates);
  const double dt = 1.0 / m.fps;
  const double thr = o.tracked_threshold;

  // --- confidence runs (per stream at its frame steps; gaps of k steps add k-1 body-lost frames)
  std::size_t body_frames = 0, body_lost = 0, body_runs = 0;
  std::array<std::size_t, kBodyJoints> present{}, lost{}, lost_runs{}, with_pos{}, inferred{}, inferred_runs{};
  std::array<double, kBodyJoints> inferred_conf_sum{};
  for (const auto& s : real) {
    bool prev_body_lost = false;
    std::array<bool, kBodyJoints> prev_lost{}, prev_inf{};
    for (std::size_t f = 0; f < s.frames.size(); ++f) {
      const auto& fr = s.frames[f];
      if (f > 0) {
        double gap = fr.time_s - s.frames[f - 1].time_s;
        long k = std::lround(gap / dt);
        if (gap <= o.max_gap_s && k > 1) {
          body_frames += std::size_t(k - 1);
          body_lost += std::size_t(k - 1);
          if (!prev_body_lost) ++body_runs;
          prev_body_lost = true;
        } else if (gap > o.max_gap_s) {
          prev_body_lost = false;
          prev_lost.fill(false);
          prev_inf.fill(false);
        }
      }
      bool any = false;
      for (std::size_t j = 0; j < kBodyJoints; ++j) any = any || finite3(fr.positions[j]);
      ++body_frames;
      if (!any) {
        ++body_lost;
        if (!prev_body_lost) ++body_runs;
        prev_body_lost = true;
        continue;
      }
      prev_body_lost = false;
      for (std::size_t j = 0; j < kBodyJoints; ++j) {
        ++present[j];
        bool l = !finite3(fr.positions[j]);
        if (l) {
          ++lost[j];
          if (!prev_lost[j]) ++lost_runs[j];
          prev_lost[j] = true;
          prev_inf[j] = false;
          continue;
        }
        prev_lost[j] = false;
        ++with_pos[j];
        bool inf = fr.confidence[j] < thr;
        if (inf) {
          ++inferred[j];
          inferred_conf_sum[j] += fr.confidence[j];
          if (!prev_inf[j]) ++inferred_runs[j];
        }
        prev_inf[j] = inf;
      }
    }
  }
  m.body_loss_share = body_frames ? double(body_lost) / double(body_frames) : 0.0;
  m.body_loss_mean_s = body_runs ? double(body_lost) / double(body_runs) * dt : dt;
  for (std::size_t j = 0; j < kBodyJoints; ++j) {
    auto& q = m.joints[j];
    q.loss_share = present[j] ? double(lost[j]) / double(present[j]) : 0.0;
    q.loss_mean_s = lost_runs[j] ? double(lost[j]) / double(lost_runs[j]) * dt : dt;
    q.inferred_share = with_pos[j] ? double(inferred[j]) / double(with_pos[j]) : 0.0;
    q.inferred_mean_s = inferred_runs[j] ? double(inferred[j]) / double(inferred_runs[j]) * dt : dt;
    q.inferred_confidence = inferred[j] ? inferred_conf_sum[j] / double(inferred[j]) : 0.5;
    q.loss_share = std::min(q.loss_share, 0.999);
    q.inferred_share = std::min(q.inferred_share, 0.999);
  }
  m.body_loss_share = std::min(m.body_loss_share, 0.999);

  // --- jitter: second differences on still, regular runs where the joint keeps one state
  const auto slow_half = std::size_t(std::max(1L, std::lround(0.5 * m.fps)));
  const auto quick_half = std::size_t(std::max(1L, std::lround(0.25 * m.fps)));
  std::array<Residuals, kBodyJoints> tracked_res, inferred_res;
  for (const auto& s : real) {
    const std::size_t n = s.frames.size();
    if (n < 5) continue;
    auto regular = [&](std::size_t f) {  // step f-1 -> f
      double d = s.frames[f].time_s - s.frames[f - 1].time_s;
      return std::abs(d - dt) < 0.25 * dt;
    };
    for (std::size_t j = 0; j < kBodyJoints; ++j) {
      auto state = [&](std::size_t f) -> int {
        const auto& fr = s.frames[f];
        if (!finite3(fr.positions[j])) return 0;
        return fr.confidence[j] >= thr ? 1 : 2;
      };
      for (std::size_t f = 2; f + 2 < n; ++f) {
        int st = state(f);
        if (st == 0) continue;
        bool okw = true;
        for (std::size_t g = f - 2; g <= f + 2 && okw; ++g) {
          if (state(g) != st) okw = false;
          if (g > f - 2 && !regular(g)) okw = false;
        }
        if (!okw) continue;
        // still windows only: the joint's mean speed over ~1 s under still_speed_mps
        if (o.still_speed_mps > 0.0) {
          std::size_t lo = f >= slow_half ? f - slow_half : 0, hi = std::min(n - 1, f + slow_half);
          if (!finite3(s.frames[lo].positions[j]) || !finite3(s.frames[hi].positions[j])) continue;
          double span = s.frames[hi].time_s - s.frames[lo].time_s;
          if (!(span > 0.0)) continue;
          double speed = glm::length(glm::dvec3(s.frames[hi].positions[j]) - glm::dvec3(s.frames[lo].positions[j])) / span;
          if (speed > o.still_speed_mps) continue;
          // and over ~0.5 s, so an oscillating joint (a waving hand) does not pass as still
          std::size_t lo2 = f >= quick_half ? f - quick_half : 0, hi2 = std::min(n - 1, f + quick_half);
          if (!finite3(s.frames[lo2].positions[j]) || !finite3(s.frames[hi2].positions[j])) continue;
          double span2 = s.frames[hi2].time_s - s.frames[lo2].time_s;
          if (!(span2 > 0.0)) continue;
          double speed2 = glm::length(glm::dvec3(s.frames[hi2].positions[j]) - glm::dvec3(s.frames[lo2].positions[j])) / span2;
          if (speed2 > 2.5 * o.still_speed_mps) continue;
        }
        auto& dst = st == 1 ? tracked_res[j] : inferred_res[j];
        for (int a = 0; a < 3; ++a) {
          auto x = [&](std::size_t g) { return double(s.frames[g].positions[j][a]); };
          dst.e1.push_back(x(f + 1) - 2.0 * x(f) + x(f - 1));
          dst.e2.push_back(x(f + 2) - 2.0 * x(f) + x(f - 2));
        }
      }
    }
  }
  const double a_max = std::pow(0.95, 30.0 / m.fps);  // lag-1 at 30 Hz at most 0.95
  std::array<double, kBodyJoints> sigma{};
  std::vector<double> inferred_ratio;
  auto fit_ar = [&](const Residuals& r, SensorJointModel& q) -> bool {
    if (r.e1.size() < 60) return false;
    double v1 = trimmed_var(r.e1), v2 = trimmed_var(r.e2);
    if (!(v1 > 0.0)) return false;
    double a = ar_from_ratio(v2 / v1, a_max);
    q.jitter_m = std::sqrt(v1 / second_diff_gain(a, 1));
    q.jitter_lag1 = a > 0.0 ? std::pow(a, m.fps / 30.0) : 0.0;
    return true;
  };
  for (std::size_t j = 0; j < kBodyJoints; ++j) {
    auto& q = m.joints[j];
    if (!fit_ar(tracked_res[j], q)) fit_ar(inferred_res[j], q);  // never tracked (MSR's neck): what there is
    q.jitter_m = std::min(q.jitter_m, 1.0);
    q.jitter_lag1 = std::clamp(q.jitter_lag1, 0.0, 0.95);
    sigma[j] = q.jitter_m;
    if (tracked_res[j].e1.size() >= 200 && inferred_res[j].e1.size() >= 200) {
      double vt = trimmed_var(tracked_res[j].e1), vi = trimmed_var(inferred_res[j].e1);
      if (vt > 0.0) inferred_ratio.push_back(std::sqrt(vi / vt));
    }
  }
  m.inferred_jitter_scale = inferred_ratio.empty() ? 1.0 : std::clamp(median(inferred_ratio), 0.1, 20.0);

  // --- placement: per-stream medians, then the median over streams, sensor against mocap
  std::array<bool, kBodyJoints> any_conf{};
  for (std::size_t j = 0; j < kBodyJoints; ++j) {
    any_conf[j] = true;  // where the sensor gives a position, whatever its confidence
  }
  PlacementSamples ps, pm;
  for (const auto& s : real) collect_placement(s, 1, any_conf, thr, sigma, ps);
  std::array<bool, kBodyJoints> all{};
  all.fill(true);
  std::array<double, kBodyJoints> no_noise{};
  for (const auto& s : mocap) {
    double r = stream_rate(s);
    std::size_t stride = r > 45.0 ? std::size_t(std::lround(r / 30.0)) : 1;
    collect_placement(s, stride, all, 0.0, no_noise, pm);
  }
  auto ratio = [&](const std::vector<double>& a, const std::vector<double>& b, double fallback) {
    if (a.empty() || b.empty()) return fallback;
    return median(a) / median(b);
  };
  auto diff = [&](const std::vector<double>& a, const std::vector<double>& b) {
    if (a.empty() || b.empty()) return 0.0;
    return median(a) - median(b);
  };
  if (ps.shoulder.empty() || pm.shoulder.empty())
    return core::fail(ErrorCode::invalid_argument, "sensor_model_fit: too few frames with a whole body to measure placement");
  auto& p = m.placement;
  p.shoulder_width_ratio = std::clamp(ratio(ps.shoulder, pm.shoulder, 1.0), 0.21, 4.99);
  p.hip_width_ratio = std::clamp(ratio(ps.hip, pm.hip, 1.0), 0.21, 4.99);
  p.hand_offset = std::clamp(ratio(ps.forearm, pm.forearm, 1.0) - 1.0, -1.0, 2.0);
  p.foot_offset = std::clamp(ratio(ps.shank, pm.shank, 1.0) - 1.0, -1.0, 2.0);
  p.head_offset = std::clamp(ratio(ps.head, pm.head, 1.0) - 1.0, -1.0, 2.0);
  p.torso_offset = std::clamp(diff(ps.torso_frac, pm.torso_frac), -1.0, 1.0);
  p.neck_offset = std::clamp(diff(ps.neck_frac, pm.neck_frac), -1.0, 1.0);
  return m;
}

}  // namespace engine::anim
