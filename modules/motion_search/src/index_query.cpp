// Searching a motion index: a query window's features and confidences (query_features), the
// forest's weighted vote over them (index_rank, or the time-weighted re-ranking in forest_rank),
// and the whole query (index_query).

#include <motion_search/motion_index.hpp>

#include <motion_search/rerank.hpp>

#include <engine/core/assert.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

namespace motion_search {
namespace {
using engine::core::ErrorCode;
using engine::core::fail;

// A window whose frames come slower than the index's rate on average (MSR Action3D records at
// 15 fps; UTKinect saves only the frames it tracked, at uneven times; a loaded sensor drops
// frames) is resampled to that rate, so its means, spreads and trends weigh each moment of the
// window equally, as the database windows' do, not each frame. Each joint is interpolated between
// the two frames around a sample time where both hold it (at the lower of their confidences, or
// the frame's own when the sample falls on it); where only one holds it, the sample takes it when
// that frame is the nearer one and has no such joint otherwise. A gap longer than
// kMaxBridgedGapS (the tracker lost the person: UTKinect's saved frames jump by up to 10 s) is not
// bridged: its samples hold no body but within half a sample period of its two ends. False (and
// `out` unused) when the window is at the rate already.
constexpr double kMaxBridgedGapS = 0.3;
bool upsample_window(std::span<const BodyFrame> w, double fps, std::vector<BodyFrame>& out) {
  if (w.size() < 2 || !(fps > 0)) return false;
  const double span = w.back().time_s - w.front().time_s;
  const double dt = span / double(w.size() - 1);
  if (!(dt > 1.25 / fps) || !(span > 0)) return false;
  const auto n = std::size_t(std::floor(span * fps + 1e-6)) + 1;
  if (n > 100000) return false;
  out.resize(n);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = w.front().time_s + double(i) / fps;
    while (k + 2 < w.size() && w[k + 1].time_s <= t) ++k;
    const BodyFrame& a = w[k];
    const BodyFrame& b = w[k + 1];
    const double gap = b.time_s - a.time_s;
    const float u = gap > 0 ? float(std::clamp((t - a.time_s) / gap, 0.0, 1.0)) : 0.0f;
    BodyFrame& f = out[i];
    f.time_s = t;
    f.weight = u < 0.5f ? a.weight : b.weight;
    if (gap > kMaxBridgedGapS) {
      const bool near_a = t - a.time_s <= 0.5 / fps, near_b = b.time_s - t <= 0.5 / fps;
      const BodyFrame& s = near_a ? a : b;
      f.positions = s.positions;
      f.confidence = s.confidence;
      if (!near_a && !near_b) f.confidence.fill(0.0f);
      continue;
    }
    for (std::size_t j = 0; j < kBodyJoints; ++j) {
      const bool ha = joint_present(a, BodyJoint(j)), hb = joint_present(b, BodyJoint(j));
      if (ha && hb) {
        f.positions[j] = glm::mix(a.positions[j], b.positions[j], u);
        f.confidence[j] = u <= 0.0f ? a.confidence[j] : u >= 1.0f ? b.confidence[j] : std::min(a.confidence[j], b.confidence[j]);
      } else if (ha || hb) {
        const BodyFrame& s = ha ? a : b;
        f.positions[j] = s.positions[j];
        f.confidence[j] = (ha ? u < 0.5f : u >= 0.5f) ? s.confidence[j] : 0.0f;
      } else {
        f.positions[j] = a.positions[j];
        f.confidence[j] = 0.0f;
      }
    }
  }
  return true;
}
}  // namespace

engine::core::Result<QueryFeatures> query_features(const MotionIndex& index, std::span<const BodyFrame> frames,
                                                   double start_s, const QueryOptions& options, double* window_start,
                                                   double* window_length, std::vector<BodyFrame>* levelled_window) {
  const double T = index.settings.window_s;
  if (frames.empty()) return fail(ErrorCode::invalid_argument, "query: the stream has no frames");
  double start = start_s >= 0 ? start_s : frames.back().time_s - T + 1e-9;
  start = std::max(start, frames.front().time_s);
  std::size_t b = 0;
  while (b < frames.size() && frames[b].time_s < start) ++b;
  std::size_t e = b;
  while (e < frames.size() && frames[e].time_s < start + T) ++e;
  const std::size_t count = e - b;
  if (count == 0)
    return fail(ErrorCode::invalid_argument, "query: no frame in the window [{:.6g}, {:.6g}) s (the stream spans {:.6g}-{:.6g} s)",
                start, start + T, frames.front().time_s, frames.back().time_s);
  // A short capture (a single kick lasts under a second) is answered with what it holds: its
  // features are means, spreads and trends over the frames there are, as short database clips' are.
  auto window = frames.subspan(b, count);
  const auto with_body = std::size_t(std::count_if(window.begin(), window.end(), frame_has_body));
  if (with_body == 0)
    return fail(ErrorCode::invalid_argument, "query: no body in the window [{:.2f}, {:.2f}) s: {} frames, none with 3 or more tracked joints",
                start, start + T, count);
  engine::core::Result<BodyScale> scale = options.body_scale ? engine::core::Result<BodyScale>(*options.body_scale)
                                                             : body_scale_estimate(window);
  if (!scale) scale = body_scale_estimate(frames);
  if (!scale) return fail(ErrorCode::invalid_argument, "query: {}", scale.error().message);
  thread_local FrameFeatures ff;  // reused: a warm query does not allocate its per-frame arrays
  thread_local std::vector<BodyFrame> up, level;  // likewise the resampled and the levelled window
  std::optional<SensorLevel> measured;
  if (options.level_sensor) {
    // as the body's size: the performer's when given, else the window's own, else the whole stream's
    if (options.sensor_level) measured = *options.sensor_level;
    if (!measured) measured = sensor_level_estimate(window);
    if (!measured && window.size() < frames.size()) measured = sensor_level_estimate(frames);
  }
  const bool levelled = measured && measured->applies;
  if (levelled) {
    std::vector<BodyFrame>& out = levelled_window ? *levelled_window : level;
    level_frames(window, *measured, out);
    window = std::span<const BodyFrame>(out);
  }
  const bool upsampled = upsample_window(window, index.settings.fps, up);
  const std::span<const BodyFrame> feature_frames = upsampled ? std::span<const BodyFrame>(up) : window;
  frame_features_into(ff, feature_frames, *scale, layout_normalise(index.settings.layout));
  QueryFeatures q;
  const std::size_t nf = feature_table(index.settings.layout).size();
  q.values.resize(nf);
  q.confidence.resize(nf);
  WindowOptions wo;
  wo.layout = index.settings.layout;
  wo.time_confidence = options.time_confidence;
  window_features(q.values, q.confidence, ff, 0, feature_frames.size(), wo);
  q.joint_confidence = window_joint_confidence(ff, 0, feature_frames.size());
  float best = *std::max_element(q.joint_confidence.begin(), q.joint_confidence.end());
  if (!(best > 0.0f)) return fail(ErrorCode::invalid_argument, "query: no joint is tracked with confidence in the window");
  const double covered = count > 1 ? frames[e - 1].time_s - frames[b].time_s : 0.0;
  // the frames span `count` sample periods: the window is as long as its frames cover plus one period
  const double length = count > 1 ? covered * double(count) / double(count - 1) : 0.0;
  q.usable.frames = count;
  q.usable.body_frames = with_body;
  q.usable.coverage = std::min(1.0, length / T);
  q.usable.body_fraction = double(with_body) / double(count);
  double sum = 0;
  for (float c : q.joint_confidence) sum += c;
  q.usable.mean_joint_confidence = sum / double(kBodyJoints);
  q.usable.height_m = scale->height;
  q.usable.sensor_tilt_deg = measured ? measured->tilt_deg : -1.0;
  q.usable.levelled = levelled;
  if (levelled) q.level = measured;
  q.first_frame = b;
  if (window_start) *window_start = frames[b].time_s;
  if (window_length) *window_length = length;
  return q;
}

namespace {
// Per-thread buffers of index_rank, kept between queries so a warm query allocates nothing but its
// result. window_vote is all zero between calls (only the touched windows are reset).
struct RankScratch {
  std::vector<double> scores, label_score, key, window_vote;
  std::vector<SampleVote> votes;
  std::vector<std::uint32_t> order, label_best, touched, best_window;
  std::vector<std::uint8_t> first;
};
}  // namespace

QueryResult index_rank(const MotionIndex& index, const QueryFeatures& q, const QueryOptions& options) {
  thread_local RankScratch sc;
  const std::size_t nclips = index.clips.size(), nlabels = index.labels.size();
  QueryResult r;
  sc.scores.assign(nclips, 0.0);
  sc.votes.clear();
  forest_vote(sc.scores, &sc.votes, index.forest, q.values, q.confidence, options.vote);
  const auto& scores = sc.scores;
  const double trees = double(std::max<std::size_t>(1, index.forest.roots.size()));
  // per label: summed vote and best clip (highest score, ties: lower id)
  sc.label_score.assign(nlabels, 0.0);
  sc.label_best.assign(nlabels, std::uint32_t(-1));
  for (std::uint32_t c = 0; c < nclips; ++c) {
    const std::uint32_t l = index.clip_label[c];
    sc.label_score[l] += scores[c];
    if (sc.label_best[l] == std::uint32_t(-1) || scores[c] > scores[sc.label_best[l]]) sc.label_best[l] = c;
  }
  // the sort key of every clip (RankMode in the header): label mode puts a label's best clip at its label's score
  sc.key.assign(scores.begin(), scores.end());
  sc.first.assign(nclips, 0);
  if (options.rank == RankMode::label)
    for (std::size_t l = 0; l < nlabels; ++l)
      if (sc.label_best[l] != std::uint32_t(-1)) sc.key[sc.label_best[l]] = sc.label_score[l], sc.first[sc.label_best[l]] = 1;
  sc.order.resize(nclips);
  std::iota(sc.order.begin(), sc.order.end(), 0u);
  const std::size_t top = std::min(options.top, nclips);
  const auto& key = sc.key;
  const auto& first = sc.first;
  auto before = [&](std::uint32_t a, std::uint32_t b) {
    if (key[a] != key[b]) return key[a] > key[b];
    if (first[a] != first[b]) return first[a] > first[b];
    if (scores[a] != scores[b]) return scores[a] > scores[b];
    return a < b;
  };
  std::partial_sort(sc.order.begin(), sc.order.begin() + long(top), sc.order.end(), before);
  // offset: the window of each ranked clip whose samples collected the most vote (ties: the
  // earlier window); votes are summed per window in place, no sort
  sc.window_vote.resize(index.windows.size(), 0.0);
  sc.touched.clear();
  for (const auto& v : sc.votes) {
    const std::uint32_t w = index.sample_window[v.sample];
    if (sc.window_vote[w] == 0.0) sc.touched.push_back(w);
    sc.window_vote[w] += v.weight;
  }
  // best window of the ranked clips only: mark them (best_window holds a window + 1, 0: none)
  sc.best_window.assign(nclips, std::uint32_t(-1));
  for (std::size_t k = 0; k < top; ++k) sc.best_window[sc.order[k]] = 0;
  for (std::uint32_t w : sc.touched) {
    const std::uint32_t c = index.windows[w].clip;
    std::uint32_t& best = sc.best_window[c];
    if (best != std::uint32_t(-1) &&
        (best == 0 || sc.window_vote[w] > sc.window_vote[best - 1] || (sc.window_vote[w] == sc.window_vote[best - 1] && w + 1 < best)))
      best = w + 1;
  }
  r.ranking.reserve(top);
  for (std::size_t k = 0; k < top; ++k) {
    const std::uint32_t c = sc.order[k];
    QueryResultEntry e;
    e.clip = c;
    e.score = key[c] / trees;
    e.clip_score = scores[c] / trees;
    e.label_score = sc.label_score[index.clip_label[c]] / trees;
    const std::uint32_t best = sc.best_window[c];
    e.offset_s = best != 0 ? index.windows[best - 1].start_s : 0.0;
    r.ranking.push_back(e);
  }
  for (std::uint32_t w : sc.touched) sc.window_vote[w] = 0.0;
  r.joint_confidence = q.joint_confidence;
  r.usable = q.usable;
  return r;
}

QueryResult forest_rank(const MotionIndex& index, const QueryFeatures& q, const QueryOptions& options) {
  return !options.time_confidence.empty() && options.rerank_time_weighted ? index_rerank(index, q, options)
                                                                          : index_rank(index, q, options);
}

std::span<const BodyFrame> query_window(const QueryFeatures& q, std::span<const BodyFrame> frames,
                                        const std::vector<BodyFrame>& levelled_window) {
  if (!q.level) return frames.subspan(q.first_frame, q.usable.frames);
  ENGINE_ASSERT(levelled_window.size() == q.usable.frames, "query_window: pass the buffer query_features levelled the window into");
  return levelled_window;
}

engine::core::Result<QueryResult> index_query_ranked(const MotionIndex& index, std::span<const BodyFrame> frames,
                                                     double start_s, const QueryOptions& options,
                                                     const WindowRanking& rank) {
  double ws = 0, wl = 0;
  auto t0 = std::chrono::steady_clock::now();
  thread_local std::vector<BodyFrame> levelled;  // the window turned level, when it is
  auto q = query_features(index, frames, start_s, options, &ws, &wl, &levelled);
  if (!q) return engine::core::unexpected(q.error());
  QueryResult r = rank(*q, query_window(*q, frames, levelled));
  r.elapsed_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  r.window_start_s = ws;
  r.window_length_s = wl;
  return r;
}

engine::core::Result<QueryResult> index_query(const MotionIndex& index, std::span<const BodyFrame> frames, double start_s,
                                              const QueryOptions& options) {
  return index_query_ranked(index, frames, start_s, options,
                            [&](const QueryFeatures& q, std::span<const BodyFrame>) { return forest_rank(index, q, options); });
}

}  // namespace motion_search
