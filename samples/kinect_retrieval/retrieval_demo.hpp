#pragma once
// The main demo's own systems, around the engine's scene and the motion-search module: what
// kinect_retrieval shows and writes beyond a character playing retrieved clips. Each retrieval
// event is logged (the query record of results.json, a printed line), its top clip played on
// the character; the character's pose is checked against the clip a second after each
// transition; the inputs play in turn; an ImGui panel shows the capture and the last top 5
// (1-5 or a click plays another); a bar over the performer shows the window's progress.
//
//   input phase     "demo.keys":        space starts a capture, hold L: low confidence, 1-5 pick
//   update phase    "demo.queries":     RetrievalEvents -> records, the top clip played
//   animation phase "demo.follow":      the follow error a second after a transition
//                   "demo.next_input":  the next stream when this one and its window ended
//   render phase    "demo.panel", "demo.capture_bar"
//   present phase   "demo.latency":     window close -> first presented frame of the new clip
//                   "demo.framing":     headless: the character's screen box in every written PNG

#include <motion_search/module.hpp>

#include <engine/ecs/registry.hpp>
#include <engine/ecs/schedule.hpp>
#include <engine/render/renderer.hpp>

#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace kinect_retrieval {

struct QueryRecord {
  double time_s = 0;
  double window_start_s = 0, window_length_s = 0;  ///< in the stream file's own time
  std::string stream, expected;
  nlohmann::json results = nlohmann::json::array();
  nlohmann::json usable, body_scale;  ///< the window's usage; the performer's size the query used (null: the window's own)
  std::uint64_t performer = 0;
  double latency_ms = 0;
  double follow_error_deg = -1;  ///< character pose vs the clip's pose 1 s after the clip started
  std::vector<std::uint32_t> clips;  ///< the ranking's clips and offsets (the contact sheet's row)
  std::vector<double> offsets;
};

/// Where the character is in one written frame: its mesh bounds (the CPU's idea of the pose)
/// projected through the frame's camera, in pixels (x right, y down), so a test can check the
/// rendered pixels against them.
struct FrameRecord {
  int frame = 0;
  std::array<float, 4> box{};  ///< x0, y0, x1, y1
  float lowest_m = 0, highest_m = 0;  ///< the meshes' lowest and highest world points (the floor is y = 0)
  float rest_height_m = 0;            ///< the character's rest height (as placed)
  std::uint32_t width = 0, height = 0;
  std::string clip;            ///< what the character plays (empty: idle)
};

/// The demo's state (registry ctx).
struct Demo {
  std::shared_ptr<const motion_search::MotionIndex> index;
  engine::ecs::Entity performer, character, camera;
  bool sensor = false;      ///< the input is a sensor: stop when it is lost (unless max_frames)
  int max_frames = 0;
  std::vector<QueryRecord> records;
  std::optional<motion_search::RetrievalEvent> last_event;
  int pick = -1;            ///< a result of the last query to play instead (key or click)
  double follow_check_at = -1;
  std::size_t follow_record = 0;
  std::chrono::steady_clock::time_point pending_since;
  bool pending_latency = false;
  std::vector<double> latencies;
  std::vector<FrameRecord> frames;  ///< headless: one per written PNG
};

/// Adds the demo's systems (after scene::install, so its drawing lands in an open frame).
engine::core::Status demo_install(engine::ecs::Registry& registry, engine::ecs::Schedule& schedule, Demo demo);

/// results.json: every query with its ranking, window, usage, body size, latency, follow error.
engine::core::Status results_save(const Demo& demo, const std::filesystem::path& path);

/// contact_sheet.png: the character idle (first row), then a row per transition (the last 12
/// queries): the clip it played and the query's other results at their offsets, each posed on
/// the character at the origin. False when there was no query.
engine::core::Result<bool> contact_sheet_save(engine::ecs::Registry& registry, const std::filesystem::path& path,
                                              const engine::render::RendererDesc& desc);

}  // namespace kinect_retrieval
