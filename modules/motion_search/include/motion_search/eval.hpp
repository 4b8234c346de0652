#pragma once
// Leave-one-subject-out evaluation: for each subject, an index is built from everyone else's clips
// and the subject's clips become simulated Kinect queries (several windows each); optionally real
// sensor streams with known labels are queried against the index of all clips. Top-1 and top-5
// label accuracy, side by side, for: the weighted forest, the same forest unweighted (all
// confidences 1), the forest with the paper's missing-joint rule, kNN on the same window features,
// and DTW on per-frame features; each also with one limb forced missing.

#include <motion_search/motion_index.hpp>

#include <string>
#include <vector>

namespace motion_search {

struct EvalOptions {
  int queries_per_clip = 3;
  std::uint64_t seed = 7;
  Part missing_part = Part::right_arm;  ///< the limb forced missing in the second half of the table
  bool run_dtw = true;
  std::vector<engine::anim::BodyStream> real_queries;  ///< labelled sensor streams (meta "label")
  /// held-out clips become queries through this sensor model (null: the hand-set simulator)
  const engine::anim::SensorModel* query_model = nullptr;
  /// held-out clips' sensor tilted by this (degrees, positive looking down), raised or lowered to
  /// keep aiming at the torso: 1 m + 3 m x tan(tilt) high, 3 m away
  double query_pitch_deg = 0;
  bool level_sensor = true;  ///< QueryOptions::level_sensor of every query
  std::function<void(const std::string&)> log;
};

struct MethodScore {
  std::string method;
  double top1 = 0, top5 = 0;                  ///< intact queries
  double top1_missing = 0, top5_missing = 0;  ///< one limb forced missing
  double mean_query_us = 0;
  double macro_top1 = 0;                      ///< intact queries, mean over labels of top-1
};

struct EvalReport {
  std::vector<MethodScore> methods;
  std::size_t queries = 0, folds = 0, unanswerable = 0;
  std::string table() const;  ///< the printed table
};

engine::core::Result<EvalReport> evaluate(const std::vector<ClipSource>& sources, const IndexSettings& settings,
                                          const EvalOptions& options);

/// The limb's joints set to confidence 0 and their positions to garbage, in every frame.
void force_part_missing(std::vector<BodyFrame>& frames, Part part, std::uint64_t seed);

}  // namespace motion_search
