#include <motion_search/rerank.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

namespace motion_search {

QueryResult index_rerank(const MotionIndex& index, const QueryFeatures& q, const QueryOptions& options) {
  const RerankOptions& rerank = options.rerank;
  const std::size_t nclips = index.clips.size();
  std::vector<double> scores(nclips, 0.0);
  std::vector<SampleVote> votes;
  forest_vote(scores, &votes, index.forest, q.values, q.confidence, options.vote);
  const double trees = double(std::max<std::size_t>(1, index.forest.roots.size()));
  std::vector<double> label_score(index.labels.size(), 0.0);
  for (std::size_t c = 0; c < nclips; ++c) label_score[index.clip_label[c]] += scores[c];

  // candidate clips: the best voted; in each, its best voted windows
  std::vector<std::uint32_t> order(nclips);
  std::iota(order.begin(), order.end(), 0u);
  const std::size_t k = std::min(rerank.candidate_clips, nclips);
  std::partial_sort(order.begin(), order.begin() + long(k), order.end(),
                    [&](std::uint32_t a, std::uint32_t b) { return scores[a] > scores[b] || (scores[a] == scores[b] && a < b); });
  order.resize(k);
  std::map<std::uint32_t, double> window_vote;
  for (const auto& v : votes) window_vote[index.sample_window[v.sample]] += v.weight;
  std::vector<std::vector<std::pair<double, std::uint32_t>>> per_clip(nclips);
  for (const auto& [w, vote] : window_vote) per_clip[index.windows[w].clip].push_back({vote, w});

  const auto& table = feature_table(index.settings.layout);
  const std::size_t nf = table.size();
  const Normalise norm = layout_normalise(index.settings.layout);
  WindowOptions wo;
  wo.layout = index.settings.layout;
  wo.time_confidence = options.time_confidence;
  std::vector<float> v(nf), c(nf);
  const auto wf = std::size_t(std::lround(index.settings.window_s * index.settings.fps));

  struct Candidate {
    std::uint32_t clip;
    double distance;
    double offset_s;
  };
  std::vector<Candidate> ranked;
  for (std::uint32_t clip : order) {
    auto& wins = per_clip[clip];
    if (wins.empty()) continue;
    std::sort(wins.begin(), wins.end(), [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
    if (wins.size() > rerank.windows_per_clip) wins.resize(rerank.windows_per_clip);
    const std::size_t f0 = index.clip_frame_offset[clip], f1 = index.clip_frame_offset[clip + 1];
    Candidate best{clip, std::numeric_limits<double>::infinity(), 0.0};
    for (const auto& [vote, w] : wins) {
      const auto& win = index.windows[w];
      std::size_t first = f0 + std::size_t(std::lround(win.start_s * index.settings.fps));
      std::size_t len = std::min(wf, f1 - std::min(first, f1));
      if (len == 0) continue;
      std::vector<BodyFrame> frames(len);
      for (std::size_t i = 0; i < len; ++i) {
        frames[i].time_s = double(i) / index.settings.fps;
        std::copy_n(index.clip_positions.begin() + long((first + i) * kBodyJoints), kBodyJoints, frames[i].positions.begin());
        frames[i].confidence.fill(1.0f);
      }
      FrameFeatures ff = frame_features(frames, index.clip_scale[clip], norm);
      window_features(v, c, ff, 0, len, wo);
      double d = 0, wsum = 0;
      for (std::size_t f = 0; f < nf; ++f) {
        float qc = options.vote.weighted ? q.confidence[f] : 1.0f;
        if (qc < options.vote.missing_threshold || c[f] <= 0.0f) continue;
        double z = double(v[f] - q.values[f]) * index.feature_inv_std[f];
        d += qc * z * z;
        wsum += qc;
      }
      d = wsum > 0 ? d / wsum : std::numeric_limits<double>::infinity();
      if (d < best.distance) best = {clip, d, win.start_s};
    }
    if (std::isfinite(best.distance)) ranked.push_back(best);
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const Candidate& a, const Candidate& b) { return a.distance < b.distance; });

  QueryResult r;
  for (std::size_t i = 0; i < ranked.size() && i < options.top; ++i) {
    QueryResultEntry e;
    e.clip = ranked[i].clip;
    e.score = 1.0 / (1.0 + ranked[i].distance);
    e.offset_s = ranked[i].offset_s;
    e.clip_score = scores[e.clip] / trees;
    e.label_score = label_score[index.clip_label[e.clip]] / trees;
    r.ranking.push_back(e);
  }
  r.joint_confidence = q.joint_confidence;
  r.usable = q.usable;
  return r;
}

}  // namespace motion_search
