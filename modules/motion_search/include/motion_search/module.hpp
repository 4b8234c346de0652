#pragma once
// The motion-search module in the engine: one install call registers its context, its phases
// and its systems. The engine never includes this header; an app does, once.
//
// Bodies come from engine::input: install calls engine::input::install, so every
// engine::input::BodyInput (motion_search::BodyInput is the same type) is polled in the engine's
// "input" phase. The module adds two phases of its own right after "input", whatever the
// schedule's other phases are, and runs in them:
//
//   capture phase "motion_search.performers": follows who is in front of each body input
//                                             (PerformerTrack, added to the entity on first use)
//                 "motion_search.capture":    every CaptureWindow collects frames; a window is
//                                             started by its trigger (a key/button request, a
//                                             timer, or continuously sliding) and closes after
//                                             T seconds
//   search phase  "motion_search.search":     each closed window is queried against the index on
//                                             the frame it closes; the ranked result is posted as
//                                             a RetrievalEvent for the app's systems (e.g. one in
//                                             "update" that starts a scene::ClipPlayer) to pick from
//
// Performers: a new performer starts when the input's source object changes (the app switched
// streams or sensors), when `BodyInput::user` changes (a sensor that reports user ids), when
// time runs backwards (a source that restarts) or after a gap of ModuleConfig::performer_gap_s
// without frames. Each performer's body size is measured over the frames seen of them so far
// (PerformerScale, bounded memory) and passed to every query of their windows
// (QueryOptions::body_scale), so a person is measured once and not again from every 2-second
// window; the sensor's vertical is measured from the same frames (QueryOptions::sensor_level), so
// a sensor on a shelf or on the floor is levelled from every moment the performer stood upright.
// A capture window never mixes two performers: at a switch it drops the earlier
// performer's frames and restarts its clock at the switch (debug log only); a window left with
// nothing usable after a switch, or closing empty because its source has ended, is skipped
// without an event.
//
// Time-axis confidence: a preset schedule, and/or `low_confidence_held` set by the app while the
// searcher holds a key (the paper's hand switch); either is written into the frames' `weight`, so
// a recorded capture keeps it.

#include <motion_search/motion_index.hpp>
#include <motion_search/retriever.hpp>

#include <engine/ecs/registry.hpp>
#include <engine/ecs/schedule.hpp>
#include <engine/input/body_input.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

namespace motion_search {

/// A performer's body size from the frames seen of them so far: at most `capacity` frames with a
/// body, spread over the whole time they have been seen (when full, every other kept frame is
/// dropped and from then on only every 2nd, then 4th, ... new frame is kept), so memory is
/// bounded and an early frame counts as much as a late one. Module state; reset per performer.
struct PerformerScale {
  static constexpr std::size_t capacity = 256;
  std::uint64_t performer = 0;                 ///< module-wide id of the current performer (0: none yet)
  std::vector<engine::anim::BodyFrame> frames;  ///< the kept frames
  std::size_t stride = 1, offered = 0;          ///< keep every stride-th frame offered
  std::optional<BodyScale> scale;               ///< estimate over `frames` (refreshed when a window closes)
  std::optional<SensorLevel> level;             ///< the sensor's vertical measured over `frames` (likewise)
  bool stale = true;                            ///< frames changed since `scale` and `level`
  double last_time_s = 0;                       ///< the last frame's time
  const engine::input::BodySource* source = nullptr;  ///< the source the performer came from
  std::uint32_t user = 0;                       ///< BodyInput::user the performer came with

  void reset(std::uint64_t id);
  void add(const engine::anim::BodyFrame& frame);  ///< frames with under 3 tracked joints are ignored
  const BodyScale* current();                      ///< refreshes if stale; null when no body was seen
  const SensorLevel* sensor_level();               ///< refreshes if stale; null when they never stood upright
};

/// The engine's body input (engine/input/body_input.hpp), polled in the "input" phase.
using BodyInput = engine::input::BodyInput;

/// Who is in front of a body input: module state beside the entity's BodyInput (the performers
/// system adds it), so the engine's body polling knows nothing of performers.
struct PerformerTrack {
  PerformerScale performer{};                     ///< the current performer and their size
  std::vector<std::uint64_t> recent_performer{};  ///< the performer of each frame in BodyInput::recent
};

enum class Trigger : std::uint8_t { request, timer, sliding };

struct CaptureWindow {
  Trigger trigger = Trigger::request;
  double interval_s = 0.0;          ///< timer: seconds between window starts (0: back to back)
  double slide_s = 0.5;             ///< sliding: query every slide_s over the last T seconds
  bool start_requested = false;     ///< request trigger: set by the app (key press)
  bool low_confidence_held = false; ///< set while the searcher holds the low-confidence key
  float held_weight = 0.0f;         ///< the weight frames get while held
  std::vector<TimeConfidence> schedule;  ///< preset, relative to the window start
  // state
  bool capturing = false;
  double start_s = 0.0, last_close_s = -1e9;
  std::vector<engine::anim::BodyFrame> frames;
  std::uint64_t performer = 0;      ///< whose frames `frames` holds
  bool cut = false;                 ///< this window was cut at a performer switch
  std::optional<std::filesystem::path> record_to;  ///< every captured frame is also saved here
  std::vector<engine::anim::BodyFrame> recorded;
  float progress = 0.0f;            ///< 0..1 of the current window
};

struct RetrievalEvent {
  engine::ecs::Entity performer;
  double time_s = 0.0;               ///< when the window closed
  QueryResult result;
  std::vector<std::string> clip_names, labels;  ///< of result.ranking, for convenience
  std::optional<engine::core::Error> error;     ///< set when the window could not be queried
  std::uint64_t performer_id = 0;               ///< module-wide id of the performer the window held
  std::optional<BodyScale> body_scale;          ///< the performer's size the query used (none: the window's own)
  std::optional<SensorLevel> sensor_level;      ///< the sensor's vertical measured over the performer (none: the window's own)
};

struct ModuleConfig {
  std::shared_ptr<const MotionIndex> index;
  QueryOptions query;                 ///< its body_scale and sensor_level are ignored: each performer's own are used
  double performer_gap_s = 1.5;       ///< no frames for this long: the next frame is a new performer
  bool performer_scale = true;        ///< false: every window measures the body itself
  std::string retriever = "forest";   ///< backend by name (retriever.hpp: forest, knn, forest+knn)
};

/// Per-world state of the module (in registry.ctx()).
struct MotionSearchContext {
  std::shared_ptr<const MotionIndex> index;
  std::shared_ptr<const Retriever> retriever;
  QueryOptions query;
  double performer_gap_s = 1.5;
  bool performer_scale = true;
  std::uint64_t performers = 0;  ///< performers seen so far (ids 1, 2, ...)
  std::size_t queries = 0, skipped = 0;  ///< windows queried; windows skipped at performer switches
  double last_query_us = 0.0;
};

/// Registers the context, the phases "capture" and "search" (after "input") and the systems;
/// errors if the schedule has no "input" phase or the index/retriever is unusable.
engine::core::Status install(engine::ecs::Registry& registry, engine::ecs::Schedule& schedule, ModuleConfig config);

/// What a cached index is made of beyond its library's clips (index_load_or_build): `made_from`
/// names it (e.g. the tracker model of tracked copies), `prepare` adds it to the clips before they
/// are indexed (e.g. their sensed copies), and `building` is told why the index is built, first.
struct IndexRecipe {
  std::string made_from;
  std::function<engine::core::Status(std::vector<ClipSource>&)> prepare;
  std::function<void(const std::string& why)> building;
};

/// The index at `index_path`; when it is missing, unreadable (e.g. written by an older format
/// version) or made otherwise than from the clips now under `clips_dir` and the recipe
/// (clip_sources_fingerprint and recipe.made_from, kept at the end of its build_info), the clips
/// are indexed with the shipped settings and saved there first (`built` tells the caller; a
/// warning about the settings goes to `warning`).
engine::core::Result<MotionIndex> index_load_or_build(const std::filesystem::path& index_path,
                                                      const std::filesystem::path& clips_dir, bool* built = nullptr,
                                                      std::string* warning = nullptr, const IndexRecipe& recipe = {});

/// What plays a retrieved clip: a loader of index clip `clip` (its stored motion, on the clip's
/// own skeleton), to hand to a character's retargeting (it is an engine::scene::ClipSource).
std::function<engine::core::Result<engine::anim::Clip>()> index_clip_loader(std::shared_ptr<const MotionIndex> index,
                                                                             std::uint32_t clip);

/// Saves a CaptureWindow's recorded frames as a body stream (atomic).
engine::core::Status capture_save_recording(const CaptureWindow& window, const std::filesystem::path& path);

}  // namespace motion_search
