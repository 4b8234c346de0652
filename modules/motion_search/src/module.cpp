#include <motion_search/module.hpp>

#include <engine/anim/sensor_model.hpp>
#include <engine/assets/body_stream_io.hpp>
#include <engine/core/log.hpp>
#include <engine/core/text.hpp>

#include <fmt/format.h>

#include <chrono>
#include <cmath>

namespace motion_search {

void PerformerScale::reset(std::uint64_t id) {
  performer = id;
  frames.clear();
  stride = 1, offered = 0;
  scale.reset();
  level.reset();
  stale = true;
}

void PerformerScale::add(const engine::anim::BodyFrame& f) {
  int seen = 0;
  for (std::size_t j = 0; j < engine::anim::kBodyJoints; ++j) seen += f.confidence[j] > 0.0f && std::isfinite(f.positions[j].x);
  if (seen < 3) return;
  if (offered++ % stride != 0) return;
  if (frames.size() >= capacity) {  // keep every other frame, and from now on every 2*stride-th
    std::size_t k = 0;
    for (std::size_t i = 0; i < frames.size(); i += 2) frames[k++] = frames[i];
    frames.resize(k);
    stride *= 2;
  }
  frames.push_back(f);
  stale = true;
}

const BodyScale* PerformerScale::current() {
  if (stale) {
    auto s = body_scale_estimate(frames);
    scale = s ? std::optional<BodyScale>(*s) : std::nullopt;
    level = sensor_level_estimate(frames);
    stale = false;
  }
  return scale ? &*scale : nullptr;
}

const SensorLevel* PerformerScale::sensor_level() {
  current();
  return level ? &*level : nullptr;
}

namespace {

using engine::core::FrameTime;
using engine::ecs::Entity;
using engine::ecs::Registry;

// Who is in front of each body input, from the frames the engine polled this frame: a new
// source, a new user id, time running backwards or a long gap starts a new performer.
void track_performers(Registry& reg, const FrameTime&) {
  auto* ctx = reg.ctx().find<MotionSearchContext>();
  std::vector<Entity> untracked;
  reg.view<const BodyInput>().each([&](Entity e, const BodyInput&) {
    if (!reg.has<PerformerTrack>(e)) untracked.push_back(e);
  });
  for (Entity e : untracked) reg.emplace<PerformerTrack>(e);
  reg.view<const BodyInput, PerformerTrack>().each([&](const BodyInput& in, PerformerTrack& track) {
    track.recent_performer.clear();
    auto& p = track.performer;
    const double gap = ctx ? ctx->performer_gap_s : 1.5;
    for (const auto& f : in.recent) {
      const char* why = p.performer == 0                  ? "first frames"
                        : p.source != in.source.get()     ? "another source"
                        : p.user != in.user               ? "another user id"
                        : f.time_s < p.last_time_s - 1e-9 ? "time restarted"
                        : f.time_s - p.last_time_s > gap  ? "a gap without frames"
                                                          : nullptr;
      if (why) {
        const std::uint64_t id = ctx ? ++ctx->performers : p.performer + 1;
        engine::core::log_debug("body input '{}': performer {} ({}) at {:.2f} s", in.source->describe(), id, why, f.time_s);
        p.reset(id);
        p.source = in.source.get();
        p.user = in.user;
      }
      p.last_time_s = f.time_s;
      p.add(f);
      track.recent_performer.push_back(p.performer);
    }
  });
}

void update_captures(Registry& reg, const FrameTime& t) {
  auto* ctx = reg.ctx().find<MotionSearchContext>();
  if (!ctx || !ctx->index) return;
  const double T = ctx->index->settings.window_s;
  reg.view<const BodyInput, CaptureWindow>().each([&](Entity e, const BodyInput& in, CaptureWindow& w) {
    const PerformerTrack* track = reg.try_get<PerformerTrack>(e);
    // a sensor that disappears mid-capture ends the capture cleanly
    if (in.lost && w.capturing) {
      w.capturing = false;
      w.frames.clear();
      RetrievalEvent ev;
      ev.performer = e;
      ev.time_s = t.time_s;
      ev.error = engine::core::Error{engine::core::ErrorCode::device_error, "capture ended: " + in.lost_reason};
      reg.events<RetrievalEvent>().post(std::move(ev));
      return;
    }
    if (in.lost) return;  // no new captures from a lost sensor
    bool start = false;
    switch (w.trigger) {
      case Trigger::request: start = w.start_requested && !w.capturing; break;
      case Trigger::timer: start = !w.capturing && t.time_s - w.last_close_s >= w.interval_s; break;
      case Trigger::sliding: start = !w.capturing; break;
    }
    w.start_requested = false;
    if (start) {
      w.capturing = true;
      w.cut = false;
      w.start_s = t.time_s;
      if (w.trigger != Trigger::sliding) w.frames.clear();
    }
    for (std::size_t i = 0; i < in.recent.size(); ++i) {
      auto f = in.recent[i];
      const std::uint64_t who = !track                              ? 0
                                : i < track->recent_performer.size() ? track->recent_performer[i]
                                                                     : track->performer.performer;
      if (who != w.performer) {
        // a window never mixes performers: drop the earlier one's frames, restart at the switch
        if (w.performer != 0 && (w.capturing || !w.frames.empty())) {
          engine::core::log_debug("capture window cut at {:.2f} s: performer {} -> {}", f.time_s, w.performer, who);
          w.frames.clear();
          if (w.capturing) w.start_s = f.time_s, w.cut = true;
        }
        w.performer = who;
      }
      double rel = f.time_s - w.start_s;
      float weight = f.weight;
      for (const auto& s : w.schedule)
        if (rel >= s.begin_s && rel <= s.end_s) weight = std::min(weight, s.weight);
      if (w.low_confidence_held) weight = std::min(weight, w.held_weight);
      f.weight = weight;
      if (w.record_to) w.recorded.push_back(f);
      if (w.capturing || w.trigger == Trigger::sliding) w.frames.push_back(f);
    }
    if (w.trigger == Trigger::sliding) {  // keep the last T seconds
      while (!w.frames.empty() && w.frames.front().time_s < t.time_s - T - 1e-9) w.frames.erase(w.frames.begin());
    }
    w.progress = w.capturing ? float(std::min(1.0, (t.time_s - w.start_s) / (w.trigger == Trigger::sliding ? w.slide_s : T))) : 0.0f;
  });
}

void run_searches(Registry& reg, const FrameTime& t) {
  auto* ctx = reg.ctx().find<MotionSearchContext>();
  if (!ctx || !ctx->index) return;
  const double T = ctx->index->settings.window_s;
  reg.view<CaptureWindow>().each([&](Entity e, CaptureWindow& w) {
    BodyInput* in = reg.try_get<BodyInput>(e);
    PerformerTrack* track = reg.try_get<PerformerTrack>(e);
    if (!w.capturing) return;
    double span = w.trigger == Trigger::sliding ? w.slide_s : T;
    if (t.time_s - w.start_s + 1e-9 < span) return;
    if (w.trigger == Trigger::sliding && (w.frames.empty() || w.frames.back().time_s - w.frames.front().time_s < 0.5 * T)) return;
    // the window closes on this frame: query now
    w.capturing = false;
    w.last_close_s = t.time_s;
    RetrievalEvent ev;
    ev.performer = e;
    ev.time_s = t.time_s;
    ev.performer_id = w.performer;
    const bool ended = in && in->source && in->source->finished();
    if (w.frames.empty() && (w.cut || ended)) {
      // nobody left to query: the performer changed or the performance ended during the window
      engine::core::log_debug("capture window closing at {:.2f} s skipped: {}", t.time_s, w.cut ? "cut at a performer switch" : "its source has ended");
      ++ctx->skipped;
      w.cut = false;
      return;
    }
    QueryOptions qo = ctx->query;
    qo.body_scale = nullptr;
    qo.sensor_level = nullptr;
    if (ctx->performer_scale && track && track->performer.performer == w.performer) {
      if (const BodyScale* s = track->performer.current()) qo.body_scale = s;
      qo.sensor_level = track->performer.sensor_level();
    }
    if (qo.body_scale) ev.body_scale = *qo.body_scale;
    if (qo.sensor_level) ev.sensor_level = *qo.sensor_level;
    auto r = retriever_query(*ctx->retriever, *ctx->index, w.frames, -1.0, qo);
    if (!r && w.cut) {
      engine::core::log_debug("capture window cut at a performer switch skipped: {}", r.error().message);
      ++ctx->skipped;
      w.cut = false;
      if (w.trigger != Trigger::sliding) w.frames.clear();
      return;
    }
    w.cut = false;
    if (r) {
      ev.result = std::move(*r);
      ctx->last_query_us = ev.result.elapsed_us;
      ++ctx->queries;
      for (const auto& entry : ev.result.ranking) {
        ev.clip_names.push_back(ctx->index->clips[entry.clip].name);
        ev.labels.push_back(ctx->index->clips[entry.clip].label);
      }
    } else {
      ev.error = r.error();
    }
    if (w.trigger != Trigger::sliding) w.frames.clear();
    reg.events<RetrievalEvent>().post(std::move(ev));
  });
}

}  // namespace

engine::core::Status install(Registry& registry, engine::ecs::Schedule& schedule, ModuleConfig config) {
  if (!config.index) return engine::core::fail(engine::core::ErrorCode::invalid_argument, "motion_search::install: no index");
  if (config.retriever == "dtw")
    return engine::core::fail(engine::core::ErrorCode::invalid_argument,
                              "motion_search::install: retriever 'dtw' needs the database clips; the module offers forest and knn");
  auto retriever = retriever_make(config.retriever, config.index);
  if (!retriever) return engine::core::fail(retriever.error().code, "motion_search::install: {}", retriever.error().message);
  auto& ctx = registry.ctx().emplace<MotionSearchContext>();
  ctx.index = std::move(config.index);
  ctx.retriever = std::move(*retriever);
  ctx.query = config.query;
  ctx.performer_gap_s = config.performer_gap_s;
  ctx.performer_scale = config.performer_scale;
  registry.events<RetrievalEvent>();
  ENGINE_TRY_STATUS(engine::input::install(registry, schedule));
  ENGINE_TRY_STATUS(schedule.ensure_phase("capture", "input"));
  ENGINE_TRY_STATUS(schedule.ensure_phase("search", "capture"));
  ENGINE_TRY_STATUS(schedule.add_system("capture", "motion_search.performers", track_performers));
  ENGINE_TRY_STATUS(schedule.add_system("capture", "motion_search.capture", update_captures));
  ENGINE_TRY_STATUS(schedule.add_system("search", "motion_search.search", run_searches));
  return {};
}

engine::core::Result<MotionIndex> index_load_or_build(const std::filesystem::path& index_path,
                                                      const std::filesystem::path& clips_dir, bool* built, std::string* warning,
                                                      const IndexRecipe& recipe) {
  if (built) *built = false;
  ENGINE_TRY(sources, load_clip_sources({clips_dir}, {}));
  // a cache made of another library (clips added, changed or removed since), by another recipe or
  // with other sensor models (assets/sensors refitted, or missing when it was built) is rebuilt
  auto settings = shipped_index_settings(warning);
  std::string models;
  for (const auto& m : settings.sensor_models) models += engine::anim::sensor_model_to_text(m);
  const std::string made_from = "; made from: " + (recipe.made_from.empty() ? "" : recipe.made_from + ", ") +
                                clip_sources_fingerprint(sources) +
                                fmt::format(", sensor models {:016x} ({})", engine::core::fnv1a64(models), settings.sensor_models.size());
  std::string why = "not indexed yet";
  std::error_code ec;
  if (std::filesystem::exists(index_path, ec)) {
    auto loaded = index_load(index_path);
    if (loaded && loaded->build_info.ends_with(made_from)) return loaded;
    why = loaded ? "the index there was made otherwise or of other clips" : "the index there does not read: " + loaded.error().message;
  }
  if (recipe.building) recipe.building(why);
  if (recipe.prepare) ENGINE_TRY_STATUS(recipe.prepare(sources));
  ENGINE_TRY(index, index_build(std::move(sources), settings));
  index.build_info += made_from;
  ENGINE_TRY_STATUS(index_save(index_path, index));
  if (built) *built = true;
  return index_load(index_path);
}

std::function<engine::core::Result<engine::anim::Clip>()> index_clip_loader(std::shared_ptr<const MotionIndex> index,
                                                                             std::uint32_t clip) {
  return [index = std::move(index), clip]() -> engine::core::Result<engine::anim::Clip> {
    if (!index || clip >= index->clips.size())
      return engine::core::fail(engine::core::ErrorCode::not_found, "index clip {} does not exist", clip);
    return load_index_clip(index->clips[clip]);
  };
}

engine::core::Status capture_save_recording(const CaptureWindow& window, const std::filesystem::path& path) {
  engine::anim::BodyStream s;
  s.set_meta("source", "capture");
  s.frames = window.recorded;
  return engine::assets::body_stream_save(path, s);
}

}  // namespace motion_search
