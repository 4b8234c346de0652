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

QueryResult from_clip_scores(const std::vector<ClipScore>& ranked, const QueryFeatures& q, std::size_t top) {
  QueryResult r;
  for (std::size_t k = 0; k < top && k < ranked.size(); ++k) {
    QueryResultEntry e;
    e.clip = ranked[k].clip;
    // knn and dtw score = -distance; as a similarity in [0, 1], non-increasing
    e.score = 1.0 / (1.0 + std::max(0.0, -ranked[k].score));
    e.clip_score = e.score;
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
    return from_clip_scores(knn_rank(*index_, q), q, options.top);
  }

 private:
  std::shared_ptr<const MotionIndex> index_;
};

// The forest and kNN's label rankings fused by reciprocal rank: a label's score is
// (1 / (1 + its forest rank) + 1 / (1 + its kNN rank)) / 2, ranks 0-based over distinct labels;
// each label is represented by its best clip in the forest's list (else kNN's nearest).
class FusedRetriever final : public Retriever {
 public:
  explicit FusedRetriever(std::shared_ptr<const MotionIndex> index) : index_(std::move(index)) {}
  std::string_view name() const override { return "forest+knn"; }
  QueryResult rank(const QueryFeatures& q, std::span<const BodyFrame>, const QueryOptions& options) const override {
    QueryOptions all = options;
    all.top = index_->clips.size();
    QueryResult f = forest_rank(*index_, q, all);
    const auto k = knn_rank(*index_, q);
    const std::size_t labels = index_->labels.size();
    std::vector<double> score(labels, 0.0);
    std::vector<std::int64_t> best_clip(labels, -1);
    std::vector<char> seen(labels, 0);
    std::size_t r = 0;
    for (const auto& e : f.ranking) {
      const auto l = index_->clip_label[e.clip];
      if (seen[l]) continue;
      seen[l] = 1, best_clip[l] = e.clip, score[l] += 0.5 / double(1 + r++);
    }
    std::fill(seen.begin(), seen.end(), 0);
    r = 0;
    for (const auto& c : k) {
      const auto l = index_->clip_label[c.clip];
      if (seen[l]) continue;
      seen[l] = 1, score[l] += 0.5 / double(1 + r++);
      if (best_clip[l] < 0) best_clip[l] = c.clip;
    }
    std::vector<std::uint32_t> order;
    for (std::uint32_t l = 0; l < labels; ++l)
      if (best_clip[l] >= 0) order.push_back(l);
    std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return score[a] > score[b]; });
    QueryResult out;
    out.joint_confidence = q.joint_confidence;
    out.usable = q.usable;
    for (std::size_t i = 0; i < order.size() && i < options.top; ++i) {
      QueryResultEntry e;
      e.clip = std::uint32_t(best_clip[order[i]]);
      e.score = score[order[i]];
      e.label_score = e.score;
      e.clip_score = e.score;
      for (const auto& fe : f.ranking)
        if (fe.clip == e.clip) e.offset_s = fe.offset_s, e.clip_score = fe.clip_score;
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
    if (!h) return from_clip_scores({}, q, options.top);
    return from_clip_scores(dtw_rank(db_, frame_features(window, *h), index_->clips.size()), q, options.top);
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
