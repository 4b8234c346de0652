#pragma once
// Time-axis confidence on both sides (the paper's eq. 3 and its open problem 3). The forest was
// trained on database windows averaged over their whole length; a query whose searcher marked
// part of the capture untrusted (w = 0 over the airborne half of a flip they cannot perform)
// averages only the trusted part, so query and database no longer describe the same thing and
// the weighted query does worse than the unweighted one. Instead of retraining, the forest's
// candidates are re-ranked: for the best-voted clips and, in each, its best-voted windows, the
// window features are recomputed from the clip's own frames (stored in the index) under the
// query's time weights, and the candidates are ordered by their confidence-weighted, z-scored
// distance to the query. The offset is the start of the nearest window.

#include <motion_search/motion_index.hpp>

namespace motion_search {

/// Ranking of the forest's candidates by features recomputed under q's time weights
/// (options.time_confidence, relative to the window start). Entries: score = 1 / (1 + distance),
/// non-increasing; clip_score and label_score are the forest's.
QueryResult index_rerank(const MotionIndex& index, const QueryFeatures& q, const QueryOptions& options);

}  // namespace motion_search
