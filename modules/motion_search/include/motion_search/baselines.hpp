#pragma once
// Peers the forest is measured against in `mosearch eval`, on the same data:
//  - k-nearest neighbours on the same window features (z-scored; features the query lacks are
//    left out of the distance), clips ranked by their nearest sample;
//  - DTW on per-frame features (the 25 paper features per frame, z-scored, every other frame),
//    clips ranked by their best window's alignment cost.

#include <motion_search/motion_index.hpp>

#include <vector>

namespace motion_search {

struct ClipScore {
  std::uint32_t clip;
  double score;         ///< higher is better (negative distance)
  double offset_s = 0;  ///< start of the clip's nearest window (its best-aligned one, for DTW)
};

/// Ranking of all clips by the nearest of their samples (original windows only, or all samples).
std::vector<ClipScore> knn_rank(const MotionIndex& index, const QueryFeatures& q, bool all_samples = true);

struct DtwDatabase {
  std::vector<engine::core::Array2D<float>> sequences;  ///< one per window: frames x 25, z-scored
  std::vector<std::uint32_t> clip;
  std::vector<float> start_s;  ///< each window's start in its clip
  std::array<float, kPaperFrameFeatures> mean{}, inv_std{};
};

/// Error when a clip's skeleton does not map onto the 15-joint body.
engine::core::Result<DtwDatabase> dtw_build(const MotionIndex& index, const std::vector<ClipSource>& sources);
/// Query: a body-stream window's per-frame features (frame_features of the window).
std::vector<ClipScore> dtw_rank(const DtwDatabase& db, const FrameFeatures& query, std::size_t num_clips);

}  // namespace motion_search
