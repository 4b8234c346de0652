#pragma once
// The motion index: database windows cut from every clip (eq. 2), their features, and the
// weighted forest over them, with one class per clip. Leaves keep which windows reached them, so
// a result names the clip and where in it the best-matching window starts (offset_s).
//
// Windows: a clip of length L gets N = alpha * floor(L / T) windows at random starts (seeded).
// A clip shorter than T (every CMU run clip is 0.6-1.5 s) still gets alpha windows covering all of
// it, so short clips can be found; the bootstrap draws every clip equally often, so long takes
// with many windows do not win by size. Optionally the database is augmented with mirrored copies
// of each window and with copies seen through the Kinect simulator (noise, occlusion, dropouts),
// so that sensor queries meet sensor-like training data.
//
// File: one versioned binary with a magic number, format version, build settings and an FNV-1a
// 64 checksum over everything before it; written atomically. Loading a truncated, corrupt or
// foreign file is a clear error.

#include <motion_search/feature_layout.hpp>
#include <motion_search/forest.hpp>
#include <motion_search/sensor_level.hpp>

#include <engine/anim/clip.hpp>
#include <engine/anim/sensor_model.hpp>
#include <engine/core/result.hpp>
#include <engine/core/span2d.hpp>

#include <array>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace motion_search {

struct IndexSettings {
  double window_s = 2.0;   ///< capture length T
  int alpha = 5;           ///< windows per T of clip
  double fps = 30.0;       ///< clips are resampled to the sensor rate before windows are cut
  Layout layout = Layout::limbs;
  std::array<float, kParts> part_confidence{1, 1, 1, 1, 1, 1};  ///< preset, steers split sampling
  std::vector<TimeConfidence> time_confidence;                 ///< applied to database windows
  bool mirror = true;          ///< add mirrored windows
  int sensor_copies = 1;       ///< add this many simulated-Kinect copies of each window
  /// Sensor models (fitted from real recordings, assets/sensors) the copies are seen through:
  /// the copies cycle through [the hand-set simulator if handset_sensor_copies] + sensor_models.
  std::vector<engine::anim::SensorModel> sensor_models;
  bool handset_sensor_copies = true;
  /// with forest.balance_classes, the bootstrap draws every label equally often (clips of a label
  /// share its draws); false: every clip equally often (forest.balance_classes) or every window
  bool balance_labels = false;
  /// add on-the-spot copies of clips whose performer travels (augment.hpp), so that a walk or
  /// run performed in front of a sensor finds them (off by default: on the real-sensor validation
  /// split it helps walks and costs other classes more; docs/RETRIEVAL.md)
  bool on_the_spot = false;
  ForestParams forest;
};

/// Where a training sample came from.
enum class SampleKind : std::uint8_t { original = 0, mirrored = 1, sensor = 2, on_the_spot = 3 };

struct IndexClip {
  std::string name;      ///< unique within the index (file stem, or stem/animation)
  std::string label;
  std::string subject;
  std::string path;
  double duration_s = 0;
  double height_m = 0;
};

struct IndexWindow {
  std::uint32_t clip = 0;
  float start_s = 0;
  float length_s = 0;
};

struct MotionIndex {
  IndexSettings settings;
  std::vector<IndexClip> clips;
  std::vector<IndexWindow> windows;
  engine::core::Array2D<float> samples;      ///< training samples x features (windows + augmented copies)
  std::vector<std::uint32_t> sample_window;  ///< the window each sample came from
  std::vector<std::uint8_t> sample_kind;     ///< SampleKind of each sample
  Forest forest;
  std::string build_info;                    ///< compiler and options that built the file
  /// Every clip's 15-joint body at settings.fps, for features recomputed at query time (the
  /// time-weighted re-ranking, rerank.hpp): frames x 15 positions, clip c's frames from
  /// clip_frame_offset[c] to clip_frame_offset[c + 1]; and each clip's body scale.
  std::vector<glm::vec3> clip_positions;
  std::vector<std::uint64_t> clip_frame_offset;
  std::vector<BodyScale> clip_scale;
  // derived on build and load (not stored): dense label ids for ranking, feature spreads
  std::vector<std::string> labels;           ///< distinct labels
  std::vector<std::uint32_t> clip_label;     ///< label id of each clip
  std::vector<float> feature_inv_std;        ///< 1 / standard deviation of each feature over the samples (0 if constant)
};

/// Fills the derived fields (labels, clip_label, feature_inv_std); index_build and index_load call it.
void index_finalize(MotionIndex& index);

/// One database clip with its metadata.
struct ClipSource {
  engine::anim::Clip clip;
  std::string label;
  std::string subject;
  std::string path;
  /// Copies of the clip as a real sensing path saw it (e.g. the depth body tracker on depth drawn
  /// of the clip): each is trained on beside the simulated-sensor copies, as SampleKind::sensor
  /// samples of the same windows. Times are the clip's (its first frame at 0); each database frame
  /// takes the copy's frame nearest in time within half a frame period, else no body.
  std::vector<engine::anim::BodyStream> sensed;
};

struct BuildProgress {
  std::function<void(const std::string& stage, std::size_t done, std::size_t total)> report;
};

engine::core::Result<MotionIndex> index_build(std::vector<ClipSource> sources, const IndexSettings& settings,
                                              const BuildProgress& progress = {});

/// The `.sensor` files of a folder, in file-name order; error when there is none or one is bad.
engine::core::Result<std::vector<engine::anim::SensorModel>> sensor_models_load(const std::filesystem::path& dir);
/// The sensor models shipped in assets/sensors (ENGINE_ASSETS_DIR).
engine::core::Result<std::vector<engine::anim::SensorModel>> shipped_sensor_models();

/// The settings the tools ship with: IndexSettings{} plus one training copy through the hand-set
/// simulator and one through each shipped sensor model (several sensors, not one). Without the
/// models folder: IndexSettings{} and `warning` says why.
IndexSettings shipped_index_settings(std::string* warning = nullptr);

/// The split-sampling weight of every feature from the preset part confidences (two-part: min).
std::vector<float> feature_sampling_weights(Layout layout, const std::array<float, kParts>& part_confidence);

/// The index file's format version (src/index_format.cpp); a file of another version is refused.
inline constexpr std::uint32_t kIndexFormatVersion = 2;  // 2: layout limbs, balance_labels, sensor models, on-the-spot, clip bodies
engine::core::Status index_save(const std::filesystem::path& path, const MotionIndex& index);
engine::core::Result<MotionIndex> index_load(const std::filesystem::path& path);
/// Serialised bytes (what index_save writes) and parsing them back; `name` is used in errors.
std::string index_serialize(const MotionIndex& index);
engine::core::Result<MotionIndex> index_deserialize(std::string_view bytes, const std::string& name);

// ---- queries ----------------------------------------------------------------------------------

/// How the ranked list is ordered; in both modes the list is sorted by the entries' `score`, which
/// is therefore non-increasing down the list (ties: see below).
///
/// `clip`: every entry's score is its clip's own vote (clip_score), the paper's order.
///
/// `label`: a label with many clips (fifteen walks) splits its votes between them; summing them
/// back lets the action the whole forest agrees on come first, and the top of the list shows
/// distinct actions, as the paper's result lists do. The best clip of each label (highest
/// clip_score, ties: lower clip id) stands for its label: its score is the label's label_score.
/// Every other clip's score is its own clip_score. All clips are sorted by that score, ties: a
/// label's best clip before other clips, then the higher clip_score, then the lower clip id. As a
/// label's label_score is at least any of its clips' clip_score, a label's best clip always comes
/// before its other clips, and another label's second clip comes before a label's best clip only
/// when that one clip has more vote than the whole other label (a label the forest hardly voted
/// for). The first entry is the best clip of the label with the most vote.
enum class RankMode : std::uint8_t { clip, label };

/// How many of the forest's candidates the time-weighted re-ranking looks at (rerank.hpp).
struct RerankOptions {
  std::size_t candidate_clips = 24;   ///< the forest's best clips that are re-ranked
  std::size_t windows_per_clip = 6;   ///< in each, the windows with the most vote
};

struct QueryOptions {
  VoteOptions vote;
  /// The performer's size measured over more than this window (the engine module keeps one per
  /// performer); null: measured from the window itself, else from the whole stream.
  const BodyScale* body_scale = nullptr;
  /// A sensor tilted further than SensorLevelOptions::min_tilt_deg has its frames turned level
  /// before the features are taken (sensor_level.hpp). `sensor_level`: the vertical measured over
  /// more than this window (the engine module keeps one per performer); null: measured from the
  /// window itself, else (too few upright frames there) from the whole stream given. level_sensor
  /// false: the frames are used as the sensor gave them.
  bool level_sensor = true;
  const SensorLevel* sensor_level = nullptr;
  RankMode rank = RankMode::label;
  std::vector<TimeConfidence> time_confidence;  ///< searcher's schedule, relative to the window start
  std::size_t top = 5;
  /// With time_confidence: re-rank the forest's candidates with the database windows weighted the
  /// same way as the query (rerank.hpp); false: the forest's ranking (the database unweighted).
  bool rerank_time_weighted = true;
  RerankOptions rerank;
};

struct QueryResultEntry {
  std::uint32_t clip = 0;
  double score = 0;        ///< what the list is ordered by (RankMode): label_score or clip_score, in [0, 1]
  double offset_s = 0;     ///< start of the best-matching window in that clip
  double label_score = 0;  ///< summed vote of all the clip's label's clips in the database / trees
  double clip_score = 0;   ///< the clip's own summed vote / trees
};

/// How much of a query window could be used.
struct WindowUsage {
  std::size_t frames = 0, body_frames = 0;  ///< frames in the window; of them, with 3+ tracked joints
  double coverage = 0;                      ///< window length over T, in [0, 1]
  double body_fraction = 0;                 ///< body_frames / frames
  double mean_joint_confidence = 0;         ///< eq. 4 averaged over the 15 joints
  double height_m = 0;                      ///< the performer's estimated height
  double sensor_tilt_deg = -1;              ///< the sensor's measured tilt (-1: not measured: no upright frames, or levelling off)
  bool levelled = false;                    ///< the frames were turned level (tilt over the threshold)
};

struct QueryResult {
  std::vector<QueryResultEntry> ranking;           ///< best first (score non-increasing), at most `top`
  std::array<float, kBodyJoints> joint_confidence{};  ///< eq. 4 per joint over the window
  double window_start_s = 0, window_length_s = 0;
  double elapsed_us = 0;  ///< from having the window's frames to having the ranked list
  WindowUsage usable;
};

/// Features and confidences of a query window of a stream (the same table as the database).
struct QueryFeatures {
  std::vector<float> values, confidence;
  std::array<float, kBodyJoints> joint_confidence{};
  WindowUsage usable;
  std::size_t first_frame = 0;  ///< the window is frames [first_frame, first_frame + usable.frames) of the stream
  std::optional<SensorLevel> level;  ///< the vertical the window was turned level by (set when usable.levelled)
};

/// Window [start_s, start_s + T) of the stream; start_s < 0 means the last T seconds. A window
/// shorter than T is answered with the frames it holds. Errors only when it holds no body: no
/// frame, no frame with three tracked joints, or no joint tracked with confidence. A window turned
/// level is left in `levelled_window` when given (for query_window), else in a per-thread buffer.
engine::core::Result<QueryFeatures> query_features(const MotionIndex& index, std::span<const BodyFrame> frames,
                                                   double start_s, const QueryOptions& options,
                                                   double* window_start = nullptr, double* window_length = nullptr,
                                                   std::vector<BodyFrame>* levelled_window = nullptr);

/// The query's window as its features saw it, for rankers that read frames (DTW): frames
/// [first_frame, first_frame + usable.frames) of the stream, or, when q.level is set, the levelled
/// window query_features left in `levelled_window` (the same buffer given to it).
std::span<const BodyFrame> query_window(const QueryFeatures& q, std::span<const BodyFrame> frames,
                                        const std::vector<BodyFrame>& levelled_window);

/// A query through the forest: query_features, then forest_rank.
engine::core::Result<QueryResult> index_query(const MotionIndex& index, std::span<const BodyFrame> frames, double start_s,
                                              const QueryOptions& options);

/// The same with another ranking of the window's features and frames (the retrieval backends of
/// retriever.hpp): times it and fills the window's start and length.
using WindowRanking = std::function<QueryResult(const QueryFeatures& q, std::span<const BodyFrame> window)>;
engine::core::Result<QueryResult> index_query_ranked(const MotionIndex& index, std::span<const BodyFrame> frames,
                                                     double start_s, const QueryOptions& options,
                                                     const WindowRanking& rank);

/// The forest's ranking of ready features: with time confidence (and options.rerank_time_weighted)
/// its candidates re-ranked with the database weighted the same way (rerank.hpp), else index_rank.
QueryResult forest_rank(const MotionIndex& index, const QueryFeatures& q, const QueryOptions& options);

/// Ranking from ready features (the forest part of a query). Reuses per-thread scratch buffers, so
/// a warm query allocates only the returned ranking; safe to call from several threads at once.
QueryResult index_rank(const MotionIndex& index, const QueryFeatures& q, const QueryOptions& options);

/// Clip files (bvh, gltf/glb, DeepMimic) under the given files or folders, with labels from the
/// given labels.csv files, else from the nearest labels.csv, else from the file name.
engine::core::Result<std::vector<ClipSource>> load_clip_sources(const std::vector<std::filesystem::path>& inputs,
                                                                const std::vector<std::filesystem::path>& label_files);

/// Sensed copies (ClipSource::sensed) from a folder of body-stream files (*.csv,
/// ../shared/formats/body-stream.md) that name the clip they are a copy of in their comments:
/// `# clip: PATH` (the clip file) and `# animation: NAME` (the clip's name, as the index names
/// it). `bodytrack copies` writes them. A copy is attached to the source whose file (resolved) has
/// the same name in a folder of the same name and whose clip has that name, so a data folder may
/// move. Error for a file that does not read or names no clip, for two sources a copy could not
/// tell apart, and for a copy whose `# clip_fnv1a64:` (the clip file's bytes when it was made) no
/// longer matches the file; copies of clips not among the sources are counted, not attached. Each
/// attached copy's meta gets `file`, its path.
struct SensedCopies {
  std::size_t files = 0, attached = 0, unmatched = 0, clips = 0;  ///< clips: sources given at least one copy
};
engine::core::Result<SensedCopies> sensed_copies_attach(std::vector<ClipSource>& sources, const std::filesystem::path& dir);
/// The key a sensed copy names its clip by: the resolved file's folder and name, and the clip's
/// name trimmed of spaces (the file's stem for a clip without one).
std::string sensed_copy_key(const std::filesystem::path& clip_file, const std::string& clip_name);

/// A fingerprint of a set of sources (each clip file's name and size and each clip's name), kept
/// in a cached index's build_info so that a cache made of another library is rebuilt, not used.
std::string clip_sources_fingerprint(const std::vector<ClipSource>& sources);

/// The source clip of an index entry, re-read from its file (the animation of that name for files
/// holding several, as glTF does).
engine::core::Result<engine::anim::Clip> load_index_clip(const IndexClip& clip);

/// A label from a file name: the stem without subject/take numbers ("p3_walk" -> "walk", "02_01" -> "02_01").
std::string label_from_file_name(const std::filesystem::path& path);

}  // namespace motion_search
