#pragma once
// The motion-search module in the engine: one install call registers its context and systems.
// The engine never includes this header; an app does, once.
//
//   input phase   "motion_search.poll":    every BodyInput polls its source for new frames
//   capture phase "motion_search.capture": every CaptureWindow collects frames; a window is started
//                                          by its trigger (a key/button request, a timer, or
//                                          continuously sliding) and closes after T seconds
//   search phase  "motion_search.search":  each closed window is queried against the index on the
//                                          frame it closes; the ranked result is posted as a
//                                          RetrievalEvent for the animation system to pick from
//
// Time-axis confidence: a preset schedule, and/or `low_confidence_held` set by the app while the
// searcher holds a key (the paper's hand switch); either is written into the frames' `weight`, so
// a recorded capture keeps it.

#include <motion_search/motion_index.hpp>

#include <engine/ecs/registry.hpp>
#include <engine/ecs/schedule.hpp>
#include <engine/input/body_source.hpp>

#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

namespace motion_search {

/// A body input on an entity (the performer).
struct BodyInput {
  std::unique_ptr<engine::input::BodySource> source;
  std::vector<engine::anim::BodyFrame> recent;  ///< frames polled this frame
  bool lost = false;                             ///< the source disconnected
  std::string lost_reason;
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
};

struct ModuleConfig {
  std::shared_ptr<const MotionIndex> index;
  QueryOptions query;
};

/// Per-world state of the module (in registry.ctx()).
struct MotionSearchContext {
  std::shared_ptr<const MotionIndex> index;
  QueryOptions query;
  std::size_t queries = 0;
  double last_query_us = 0.0;
};

/// Registers the context and the three systems; errors if the schedule lacks the phases.
engine::core::Status install(engine::ecs::Registry& registry, engine::ecs::Schedule& schedule, ModuleConfig config);

/// Saves a CaptureWindow's recorded frames as a body stream (atomic).
engine::core::Status capture_save_recording(const CaptureWindow& window, const std::filesystem::path& path);

}  // namespace motion_search
