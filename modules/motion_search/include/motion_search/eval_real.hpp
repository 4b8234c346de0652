#pragma once
// The real-sensor protocol: windows of real Kinect recordings of people (UTKinect-Action3D, MSR
// Action3D, MSRC-12) whose action exists in the mocap database, queried against an index of the
// real mocap. Action labels of the recordings are used here only to grade answers.
//
// Windows (one per labelled action instance, at most T long, centred on the instance):
//  - UTKinect: each labelled segment (its start/end frames from labels.csv).
//  - MSR Action3D: each sequence (one action each, about 3 s at 15 fps).
//  - MSRC-12: each gesture tag (the moment the gesture is complete, one per repetition): the
//    window that ends 0.4 s after the tag.
// Split: per dataset, subjects sorted by id; the 1st, 3rd, 5th... are the validation split
// (settings may be chosen on them), the others the test split (reported, never tuned on).

#include <motion_search/motion_index.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace motion_search {

enum class RealSplit : std::uint8_t { validation, test, all };
std::string_view real_split_name(RealSplit s);
std::optional<RealSplit> real_split_parse(std::string_view s);

struct RealWindow {
  std::string dataset;  ///< utkinect, msr3d, msrc12
  std::string subject;
  std::string label;
  std::string file;
  std::vector<BodyFrame> frames;  ///< the recording's frames around the window
  double start_s = 0;             ///< window start (stream time)
  /// The sensor's vertical measured over the whole recording, as the engine module measures it
  /// over everything it has seen of a performer (none: nobody stood upright in it).
  std::optional<SensorLevel> level;
};

/// The real mocap folders of `data_dir` that form the database (those present).
std::vector<std::filesystem::path> real_mocap_folders(const std::filesystem::path& data_dir);

/// Labelled windows of the three Kinect datasets under data_dir in the given split. Recordings
/// that hold no skeleton (MSR's all-zero file) and windows in which nobody is tracked (an empty
/// MSRC-12 recording) are left out and counted in `skipped`.
engine::core::Result<std::vector<RealWindow>> real_windows_load(const std::filesystem::path& data_dir, double window_s,
                                                                RealSplit split, std::size_t* skipped = nullptr);

/// One row of the table: how the index is built and how it is queried.
struct RealEvalConfig {
  std::string name;
  std::string method = "forest";  ///< retrieval backend by name (retriever.hpp: forest, knn, dtw, forest+knn)
  IndexSettings settings;
  QueryOptions query;
};

struct RealScore {
  std::string name;  ///< dataset or class
  std::size_t n = 0;
  double top1 = 0, top3 = 0;
};

/// One window's answer (first seed): what a user reads to see which recordings fail and why.
struct RealAnswer {
  const RealWindow* window = nullptr;
  std::vector<std::string> top;  ///< the first three results' labels (empty when refused)
  std::size_t rank = 0;          ///< rank of the first result with the true label (0-based; top.size() or more: not in the top 3)
  std::string refusal;           ///< the refusal's message, when refused
};

/// How far a score can be trusted: the range over the forest seeds, and a 95% interval over
/// the people, from a bootstrap of whole subjects within each dataset (a person's windows are
/// not independent: one who waves their own way misses every wave).
struct RealSpread {
  double seed_top1_min = 0, seed_top1_max = 0, seed_top3_min = 0, seed_top3_max = 0;
  double top1_lo = 0, top1_hi = 0, top3_lo = 0, top3_hi = 0;  ///< 2.5th and 97.5th percentiles
  std::size_t subjects = 0, draws = 0;
};

/// One subject's windows for the bootstrap: the dataset they were recorded in, how many windows,
/// and how many were found at top-1 and top-3 (counted over every seed: windows x seeds tries).
struct SubjectHits {
  std::string dataset;
  std::size_t windows = 0;
  double top1 = 0, top3 = 0;
};

/// The 2.5th and 97.5th percentiles of pooled top-1 and top-3 over `draws` resamplings of the
/// subjects with replacement, within each dataset (each keeps its number of subjects: the
/// protocol fixes the datasets, the people are the sample), with a fixed seed (the same input
/// gives the same interval); `tries` is the number of seeds each window was queried with. Into
/// spread.top1_lo ... top3_hi.
void subject_bootstrap(std::span<const SubjectHits> subjects, int tries, std::size_t draws, std::uint64_t seed,
                       RealSpread& spread);

struct RealEvalRow {
  std::string config;
  RealSpread spread;
  std::vector<RealAnswer> answers;  ///< per answerable window, for the first seed
  RealScore all;                     ///< pooled over every window
  double macro_top1 = 0;             ///< mean over classes
  std::vector<RealScore> datasets;   ///< per dataset
  std::vector<RealScore> classes;    ///< per class, pooled over datasets
  std::size_t refused = 0;           ///< windows the query refused (counted as wrong)
  double mean_query_us = 0;
  std::map<std::string, std::map<std::string, std::size_t>> confusion;  ///< true label -> first answer -> count
};

struct RealEvalReport {
  std::vector<RealEvalRow> rows;
  std::size_t windows = 0, outside_database = 0, skipped_files = 0, labels = 0;
  std::size_t tilted = 0;  ///< windows whose recording's sensor measured a tilt of SensorLevelOptions::min_tilt_deg or more
  double chance_top1 = 0, chance_top3 = 0;       ///< uniform guess over the database's labels
  double frequency_top1 = 0, frequency_top3 = 0; ///< always the database's most frequent labels
  std::string split;
  int seeds = 1;
  std::string table() const;       ///< markdown tables: overall, per dataset, per class
};

/// Builds `seeds` indexes per config (forest seeds seed, seed + 1, ...) over `sources` and
/// queries every window whose label the database holds (others are counted in
/// outside_database); scores are averaged over the seeds.
engine::core::Result<RealEvalReport> evaluate_real(const std::vector<ClipSource>& sources,
                                                   const std::vector<RealWindow>& windows,
                                                   const std::vector<RealEvalConfig>& configs, int seeds = 1,
                                                   const std::function<void(const std::string&)>& log = {});

/// The named configurations of the step table: "paper" (the paper's literal configuration),
/// then each change beyond it, the last being the shipped default.
std::vector<RealEvalConfig> real_eval_steps();

/// The time-confidence protocol (issue 9 item 6): for every database clip with one stretch the
/// searcher cannot perform (airborne: both feet more than 10 cm above their standing level, or
/// inverted: head below the hips) lasting 0.2 s to 70% of the window, a simulated-sensor query of
/// the window centred on it in which that stretch is a standing stand-in (the pose at its start,
/// held), marked at weight 0. Each query is graded for the class and for the exact clip, asked
/// unweighted, weighted with the forest alone, and weighted with the re-ranking.
struct StandInScore {
  std::string method;
  double class_top1 = 0, class_top3 = 0, clip_top1 = 0, clip_top3 = 0;
};
struct StandInReport {
  std::size_t queries = 0;
  std::vector<std::string> clips;  ///< the clips that made a query
  std::vector<StandInScore> methods;
  std::string table() const;
};
engine::core::Result<StandInReport> evaluate_stand_in(const std::vector<ClipSource>& sources, const IndexSettings& settings,
                                                      std::uint64_t seed = 7);

}  // namespace motion_search
