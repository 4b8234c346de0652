#include <motion_search/retriever.hpp>

#include <motion_search/baselines.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace motion_search {
namespace {

using engine::core::ErrorCode;
using engine::core::fail;

constexpr std::array<std::string_view, 4> kNames = {"forest", "knn", "dtw", "forest+knn"};

// knn and dtw: score = -distance, as a similarity in [0, 1] (non-increasing down the list);
// clip_score the same; label_score that of the label's nearest clip (the first of its label in the
// list, so a label's first entry has label_score == score); offset_s the nearest window's start.
QueryResult from_clip_scores(const MotionIndex& index, const std::vector<ClipScore>& ranked, const QueryFeatures& q, std::size_t top) {
  QueryResult r;
  auto similarity = [](double s) { return 1.0 / (1.0 + std::max(0.0, -s)); };
  std::vector<double> label_best(index.labels.size(), -1.0);
  for (const auto& c : ranked) {
    double& b = label_best[index.clip_label[c.clip]];
    if (b < 0) b = similarity(c.score);
  }
  for (std::size_t k = 0; k < top && k < ranked.size(); ++k) {
    QueryResultEntry e;
    e.clip = ranked[k].clip;
    e.score = similarity(ranked[k].score);
    e.clip_score = e.score;
    e.label_score = label_best[index.clip_label[e.clip]];
    e.offset_s = ranked[k].offset_s;
    r.ranking.push_back(e);
  }
  r.joint_confidence = q.joint_confidence;
  r.usable = q.usable;
  return r;
}

class ForestRetriever final : public Retriever {
 public:
  explicit ForestRetriever(std::shared_ptr<const MotionIndex> index) : index_(std::move(index)) {}
  std::string_view name() const override { return "forest"; }
  QueryResult rank(const QueryFeatures& q, std::span<const BodyFrame>, const QueryOptions& options) const override {
    return forest_rank(*index_, q, options);
  }

 private:
  std::shared_ptr<const MotionIndex> index_;
};

class KnnRetriever final : public Retriever {
 public:
  explicit KnnRetriever(std::shared_ptr<const MotionIndex> index) : index_(std::move(index)) {}
  std::string_view name() const override { return "knn"; }
  QueryResult rank(const QueryFeatures& q, std::span<const BodyFrame>, const QueryOptions& options) const override {
    return from_clip_scores(*index_, knn_rank(*index_, q), q, options.top);
  }

 private:
  std::shared_ptr<const MotionIndex> index_;
};

// The forest and kNN's label rankings fused by reciprocal rank: a label's score is
// (1 / (1 + its forest rank) + 1 / (1 + its kNN rank)) / 2. A label's forest rank is the number of
// labels with more label vote (tied labels share a rank); a label the forest gave no vote has no
// forest term. Its kNN rank is its place among distinct labels in kNN's order. Ties of the fused
// score keep the forest's order. Each label is represented by its best clip in the forest's list
// when that clip has vote, else by kNN's nearest clip of the label; label_score and clip_score
// stay the forest's (summed vote / trees), score is the fused score.
class FusedRetriever final : public Retriever {
 public:
  explicit FusedRetriever(std::shared_ptr<const MotionIndex> index) : index_(std::move(index)) {}
  std::string_view name() const override { return "forest+knn"; }
  QueryResult rank(const QueryFeatures& q, std::span<const BodyFrame>, const QueryOptions& options) const override {
    QueryOptions all = options;
    all.top = index_->clips.size();
    const QueryResult f = forest_rank(*index_, q, all);
    const auto k = knn_rank(*index_, q);
    const std::size_t labels = index_->labels.size();
    std::vector<double> score(labels, 0.0), label_vote(labels, 0.0);
    std::vector<const QueryResultEntry*> forest_best(labels, nullptr);
    std::vector<std::int64_t> nearest(labels, -1);
    std::vector<double> nearest_offset(labels, 0.0);  ///< the start of kNN's nearest window of that clip
    std::vector<std::uint32_t> order;  // forest order first, then labels only kNN found
    for (const auto& e : f.ranking) {
      const auto l = index_->clip_label[e.clip];
      if (forest_best[l]) continue;
      forest_best[l] = &e, label_vote[l] = e.label_score, order.push_back(l);
    }
    for (std::uint32_t l = 0; l < labels; ++l) {
      if (!forest_best[l] || label_vote[l] <= 0) continue;
      std::size_t above = 0;
      for (std::uint32_t m = 0; m < labels; ++m) above += forest_best[m] && label_vote[m] > label_vote[l];
      score[l] += 0.5 / double(1 + above);
    }
    std::size_t r = 0;
    for (const auto& c : k) {
      const auto l = index_->clip_label[c.clip];
      if (nearest[l] >= 0) continue;
      nearest[l] = c.clip, nearest_offset[l] = c.offset_s, score[l] += 0.5 / double(1 + r++);
      if (!forest_best[l]) order.push_back(l);
    }
    std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return score[a] > score[b]; });
    QueryResult out;
    out.joint_confidence = q.joint_confidence;
    out.usable = q.usable;
    for (std::size_t i = 0; i < order.size() && i < options.top; ++i) {
      const auto l = order[i];
      QueryResultEntry e;
      const QueryResultEntry* fe = forest_best[l];
      if (fe && (fe->clip_score > 0 || nearest[l] < 0)) {
        e = *fe;
      } else {
        e.clip = std::uint32_t(nearest[l]);
        e.label_score = label_vote[l];
        e.clip_score = 0;
        e.offset_s = nearest_offset[l];  // the forest gave the clip no vote: where kNN found it
        for (const auto& g : f.ranking)
          if (g.clip == e.clip && g.clip_score > 0) e.clip_score = g.clip_score, e.offset_s = g.offset_s;
      }
      e.score = score[l];
      out.ranking.push_back(e);
    }
    return out;
  }

 private:
  std::shared_ptr<const MotionIndex> index_;
};

class DtwRetriever final : public Retriever {
 public:
  DtwRetriever(std::shared_ptr<const MotionIndex> index, DtwDatabase db) : index_(std::move(index)), db_(std::move(db)) {}
  std::string_view name() const override { return "dtw"; }
  QueryResult rank(const QueryFeatures& q, std::span<const BodyFrame> window, const QueryOptions& options) const override {
    auto h = stream_body_height(window);
    if (!h) return from_clip_scores(*index_, {}, q, options.top);
    return from_clip_scores(*index_, dtw_rank(db_, frame_features(window, *h), index_->clips.size()), q, options.top);
  }

 private:
  std::shared_ptr<const MotionIndex> index_;
  DtwDatabase db_;
};

}  // namespace

std::span<const std::string_view> retriever_names() { return kNames; }

engine::core::Result<std::unique_ptr<Retriever>> retriever_make(std::string_view name, std::shared_ptr<const MotionIndex> index,
                                                                const std::vector<ClipSource>* sources) {
  if (!index) return fail(ErrorCode::invalid_argument, "retriever: no index");
  if (name == "forest") return std::unique_ptr<Retriever>(std::make_unique<ForestRetriever>(std::move(index)));
  if (name == "knn") return std::unique_ptr<Retriever>(std::make_unique<KnnRetriever>(std::move(index)));
  if (name == "forest+knn") return std::unique_ptr<Retriever>(std::make_unique<FusedRetriever>(std::move(index)));
  if (name == "dtw") {
    if (!sources) return fail(ErrorCode::invalid_argument, "retriever dtw: needs the clips the index was built from");
    auto db = dtw_build(*index, *sources);
    if (!db) return engine::core::unexpected(db.error());
    return std::unique_ptr<Retriever>(std::make_unique<DtwRetriever>(std::move(index), std::move(*db)));
  }
  std::string known;
  for (auto n : kNames) known += fmt::format("{}{}", known.empty() ? "" : ", ", n);
  return fail(ErrorCode::invalid_argument, "unknown retriever '{}' (known: {})", std::string(name), known);
}

engine::core::Result<QueryResult> retriever_query(const Retriever& retriever, const MotionIndex& index,
                                                  std::span<const BodyFrame> frames, double start_s,
                                                  const QueryOptions& options) {
  return index_query_ranked(index, frames, start_s, options, [&](const QueryFeatures& q, std::span<const BodyFrame> window) {
    return retriever.rank(q, window, options);
  });
}

}  // namespace motion_search
