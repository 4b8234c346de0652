#pragma once
// The JSON of a query result, written one way for every user: `mosearch query --json` and the
// demo's results.json. The fields are described in README.md (mosearch query) and docs/RETRIEVAL.md.

#include <motion_search/motion_index.hpp>

#include <nlohmann/json.hpp>

#include <string>

namespace motion_search {

/// [{rank, clip, label, score, label_score, clip_score, offset_s}, ...], best first.
nlohmann::json ranking_json(const MotionIndex& index, const QueryResult& result);

/// {frames, body_frames, coverage, body_fraction, mean_joint_confidence, height_m}.
nlohmann::json usage_json(const WindowUsage& usable);

/// {height, arm, leg, upper_arm, thigh, head, frames_used} ([left, right] pairs).
nlohmann::json body_scale_json(const BodyScale& scale);

/// {results, elapsed_us, window: {start_s, length_s}, usable, confidence: {joint: eq. 4}}.
nlohmann::json query_result_json(const MotionIndex& index, const QueryResult& result);

/// JSON text in which bytes that are not UTF-8 (a name in another encoding) become U+FFFD, so the
/// output stays valid JSON instead of throwing.
std::string json_text(const nlohmann::json& j, int indent = -1);

}  // namespace motion_search
