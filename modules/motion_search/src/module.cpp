#include <motion_search/module.hpp>

#include <engine/assets/body_stream_io.hpp>
#include <engine/core/log.hpp>

#include <chrono>

namespace motion_search {
namespace {

using engine::core::FrameTime;
using engine::ecs::Entity;
using engine::ecs::Registry;

void poll_inputs(Registry& reg, const FrameTime& t) {
  reg.view<BodyInput>().each([&](BodyInput& in) {
    in.recent.clear();
    if (!in.source || in.lost) return;
    auto r = in.source->poll(t.time_s, in.recent);
    if (!r || !in.source->connected()) {
      in.lost = true;
      in.lost_reason = r ? "the sensor disconnected" : r.error().message;
      engine::core::log_warn("body input '{}' lost: {}", in.source->describe(), in.lost_reason);
    }
  });
}

void update_captures(Registry& reg, const FrameTime& t) {
  auto* ctx = reg.ctx().find<MotionSearchContext>();
  if (!ctx || !ctx->index) return;
  const double T = ctx->index->settings.window_s;
  reg.view<const BodyInput, CaptureWindow>().each([&](Entity e, const BodyInput& in, CaptureWindow& w) {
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
      w.start_s = t.time_s;
      if (w.trigger != Trigger::sliding) w.frames.clear();
    }
    for (auto f : in.recent) {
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
    auto r = index_query(*ctx->index, w.frames, -1.0, ctx->query);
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
  auto& ctx = registry.ctx().emplace<MotionSearchContext>();
  ctx.index = std::move(config.index);
  ctx.query = config.query;
  registry.events<RetrievalEvent>();
  ENGINE_TRY_STATUS(schedule.add_system("input", "motion_search.poll", poll_inputs));
  ENGINE_TRY_STATUS(schedule.add_system("capture", "motion_search.capture", update_captures));
  ENGINE_TRY_STATUS(schedule.add_system("search", "motion_search.search", run_searches));
  return {};
}

engine::core::Status capture_save_recording(const CaptureWindow& window, const std::filesystem::path& path) {
  engine::anim::BodyStream s;
  s.set_meta("source", "capture");
  s.frames = window.recorded;
  return engine::assets::body_stream_save(path, s);
}

}  // namespace motion_search
