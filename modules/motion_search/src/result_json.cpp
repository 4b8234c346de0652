#include <motion_search/result_json.hpp>

namespace motion_search {

nlohmann::json ranking_json(const MotionIndex& index, const QueryResult& result) {
  auto out = nlohmann::json::array();
  for (std::size_t k = 0; k < result.ranking.size(); ++k) {
    const auto& e = result.ranking[k];
    const auto& c = index.clips.at(e.clip);
    out.push_back({{"rank", k + 1}, {"clip", c.name}, {"label", c.label}, {"score", e.score},
                   {"label_score", e.label_score}, {"clip_score", e.clip_score}, {"offset_s", e.offset_s}});
  }
  return out;
}

nlohmann::json usage_json(const WindowUsage& u) {
  return {{"frames", u.frames},     {"body_frames", u.body_frames},     {"coverage", u.coverage},
          {"body_fraction", u.body_fraction}, {"mean_joint_confidence", u.mean_joint_confidence}, {"height_m", u.height_m},
          {"sensor_tilt_deg", u.sensor_tilt_deg >= 0 ? nlohmann::json(u.sensor_tilt_deg) : nlohmann::json(nullptr)},
          {"levelled", u.levelled}};
}

nlohmann::json body_scale_json(const BodyScale& b) {
  return {{"height", b.height}, {"arm", b.arm},     {"leg", b.leg},
          {"upper_arm", b.upper_arm}, {"thigh", b.thigh}, {"head", b.head}, {"frames_used", b.frames_used}};
}

nlohmann::json query_result_json(const MotionIndex& index, const QueryResult& r) {
  nlohmann::json j;
  j["results"] = ranking_json(index, r);
  j["elapsed_us"] = r.elapsed_us;
  j["window"] = {{"start_s", r.window_start_s}, {"length_s", r.window_length_s}};
  j["usable"] = usage_json(r.usable);
  nlohmann::json conf;
  for (std::size_t i = 0; i < kBodyJoints; ++i) conf[std::string(engine::anim::body_joint_name(i))] = r.joint_confidence[i];
  j["confidence"] = conf;
  return j;
}

std::string json_text(const nlohmann::json& j, int indent) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace motion_search
