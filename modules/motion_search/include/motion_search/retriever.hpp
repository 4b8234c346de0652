#pragma once
// Retrieval backends behind one interface, chosen by name. A backend ranks the index's clips for
// a query window: its features (query_features, the same table as the database) and its frames.
//   forest  the confidence-weighted random forest (the product); with time confidence, its
//           candidates re-ranked with the database weighted the same way (rerank.hpp)
//   knn     the nearest database sample on the same window features (z-scored; features the
//           query lacks left out), clips ranked by their nearest sample
//   dtw     per-frame paper features aligned by dynamic time warping against every database
//           window (needs the clips themselves)
//   forest+knn  the forest's and kNN's label rankings fused by reciprocal rank, one entry per
//           label (retriever.cpp says how ties and the representative clip are chosen)
// A new backend is one class here and one line in retriever_make.

#include <motion_search/motion_index.hpp>

#include <memory>
#include <span>
#include <string_view>
#include <vector>

namespace motion_search {

class Retriever {
 public:
  virtual ~Retriever() = default;
  virtual std::string_view name() const = 0;
  /// Best first, at most options.top entries; score in [0, 1], non-increasing.
  virtual QueryResult rank(const QueryFeatures& q, std::span<const BodyFrame> window, const QueryOptions& options) const = 0;
};

/// The names retriever_make accepts.
std::span<const std::string_view> retriever_names();

/// The backend `name` over `index` (kept alive by the backend). `sources` (the clips the index
/// was built from) are needed by dtw only.
engine::core::Result<std::unique_ptr<Retriever>> retriever_make(std::string_view name, std::shared_ptr<const MotionIndex> index,
                                                                const std::vector<ClipSource>* sources = nullptr);

/// index_query through a backend: the window [start_s, start_s + T) of the stream (start_s < 0:
/// the last T seconds), its features, then the backend's ranking.
engine::core::Result<QueryResult> retriever_query(const Retriever& retriever, const MotionIndex& index,
                                                  std::span<const BodyFrame> frames, double start_s,
                                                  const QueryOptions& options);

}  // namespace motion_search
