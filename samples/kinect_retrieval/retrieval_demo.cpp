#include "retrieval_demo.hpp"

#include <motion_search/result_json.hpp>

#include <engine/core/fs.hpp>
#include <engine/core/log.hpp>
#include <engine/input/body_input.hpp>
#include <engine/input/depth_source.hpp>
#include <engine/scene/depth_render.hpp>
#include <engine/scene/scene.hpp>

#include <fmt/format.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace kinect_retrieval {
namespace {

using namespace engine;
namespace ms = motion_search;

void play_result(ecs::Registry& reg, Demo& demo, const ms::QueryResultEntry& e) {
  const auto& name = demo.index->clips[e.clip].name;
  if (auto s = scene::play_clip(reg, demo.character, name, e.offset_s, ms::index_clip_loader(demo.index, e.clip)); !s)
    core::log_warn("cannot play {}: {}", name, s.error().message);
}

void read_keys(ecs::Registry& reg, const core::FrameTime&) {
  auto& demo = reg.ctx().get<Demo>();
  const auto* screen = reg.ctx().find<scene::Screen>();
  auto* win = reg.try_get<ms::CaptureWindow>(demo.performer);
  if (!screen || !screen->window || !win) return;
  if (screen->window->key_down(32)) win->start_requested = true;
  win->low_confidence_held = screen->window->key_down(76);
  for (int k = 0; k < 5; ++k)
    if (screen->window->key_down(49 + k)) demo.pick = k;
}

void log_queries(ecs::Registry& reg, const core::FrameTime&) {
  auto& demo = reg.ctx().get<Demo>();
  const auto& list = reg.get<input::BodyPlaylist>(demo.performer);
  const auto& input = list.entries[std::min(list.current, list.entries.size() - 1)];
  reg.events<ms::RetrievalEvent>().drain([&](ms::RetrievalEvent& ev) {
    if (ev.error) {
      core::log_warn("query failed: {}", ev.error->message);
      return;
    }
    QueryRecord rec;
    rec.time_s = ev.time_s;
    rec.stream = input.name;
    rec.expected = input.stream.meta_value("label");
    {
      // the window's first frame, in the stream file's own time (exactly, so a standalone
      // `mosearch query --start-s` on the file selects the same frames)
      const auto& sf = input.stream.frames;
      double approx = ev.result.window_start_s - list.started_s + sf.front().time_s;
      auto best = std::min_element(sf.begin(), sf.end(), [&](const anim::BodyFrame& a, const anim::BodyFrame& b) {
        return std::abs(a.time_s - approx) < std::abs(b.time_s - approx);
      });
      rec.window_start_s = best->time_s;
    }
    rec.window_length_s = ev.result.window_length_s;
    rec.usable = ms::usage_json(ev.result.usable);
    rec.performer = ev.performer_id;
    if (ev.body_scale) rec.body_scale = ms::body_scale_json(*ev.body_scale);
    rec.results = ms::ranking_json(*demo.index, ev.result);
    for (const auto& e : ev.result.ranking) {
      rec.clips.push_back(e.clip);
      rec.offsets.push_back(e.offset_s);
    }
    std::printf("t=%6.2fs %-40s expected %-14s -> %s (%.3f)  %s\n", ev.time_s, std::filesystem::path(rec.stream).filename().c_str(),
                rec.expected.c_str(), ev.labels.empty() ? "-" : ev.labels[0].c_str(),
                ev.result.ranking.empty() ? 0.0 : ev.result.ranking[0].score,
                ev.labels.size() > 1 ? fmt::format("then {} {} {} {}", ev.labels[1], ev.labels.size() > 2 ? ev.labels[2] : "",
                                                   ev.labels.size() > 3 ? ev.labels[3] : "", ev.labels.size() > 4 ? ev.labels[4] : "").c_str() : "");
    demo.records.push_back(std::move(rec));
    if (!ev.result.ranking.empty()) {
      // latency counts from the window closing: the query's own time, then starting the clip
      // (load + retarget on first use) and rendering the frame that shows it
      demo.pending_since = std::chrono::steady_clock::now() -
                           std::chrono::microseconds(std::int64_t(std::llround(ev.result.elapsed_us)));
      play_result(reg, demo, ev.result.ranking[0]);
      demo.pending_latency = true;
      demo.follow_check_at = ev.time_s + 1.0;  // over 8 blend half-lives later
      demo.follow_record = demo.records.size() - 1;
    }
    demo.last_event = std::move(ev);
  });
  if (demo.pick >= 0 && demo.last_event && std::size_t(demo.pick) < demo.last_event->result.ranking.size())
    play_result(reg, demo, demo.last_event->result.ranking[std::size_t(demo.pick)]);
  demo.pick = -1;
}

void check_follow(ecs::Registry& reg, const core::FrameTime& t) {
  auto& demo = reg.ctx().get<Demo>();
  const auto* player = reg.try_get<scene::ClipPlayer>(demo.character);
  if (!(demo.follow_check_at > 0 && t.time_s >= demo.follow_check_at && player && player->clip)) return;
  // does the character follow the clip? the largest joint-angle difference to the clip's own pose
  const auto& pose = reg.get<scene::Drawable>(demo.character).pose;
  anim::Pose want = scene::clip_player_sample(*player, player->time_s);
  double worst = 0;
  for (std::size_t j = 0; j < want.size(); ++j) {
    double d = std::min(1.0, double(std::abs(glm::dot(want.local_rotations[j], pose.local_rotations[j]))));
    worst = std::max(worst, glm::degrees(2.0 * std::acos(d)));
  }
  demo.records[demo.follow_record].follow_error_deg = worst;
  demo.follow_check_at = -1;
}

void next_input(ecs::Registry& reg, const core::FrameTime& t) {
  auto& demo = reg.ctx().get<Demo>();
  auto& control = reg.ctx().get<scene::RunControl>();
  const auto& in = reg.get<input::BodyInput>(demo.performer);
  if (in.lost && demo.sensor && demo.max_frames == 0) {  // the sensor went away: stop cleanly
    control.stop = true;
    return;
  }
  // next input when this one ends and its last window has closed (or holds nothing of it)
  const auto& cap = reg.get<ms::CaptureWindow>(demo.performer);
  if (in.source->finished() && (!cap.capturing || cap.frames.empty())) {
    auto& list = reg.get<input::BodyPlaylist>(demo.performer);
    if (++list.current >= list.entries.size()) {
      control.stop = true;
      return;
    }
    input::body_playlist_start(reg, demo.performer, t.time_s);
  }
}

// Bodies from the depth tracker: the last depth frame, with the tracked skeleton over it, drawn
// into the panel as blocks of 4x4 depth pixels (no texture upload: ImGui's own rectangles).
void draw_depth_view(const input::BodyInput& in) {
  const auto* tracked = dynamic_cast<const input::TrackedBodySource*>(in.source.get());
  if (!tracked || !tracked->last_depth()) return;
  const auto& body = tracked->last_body();
  const render::RgbaImage image = scene::depth_overlay_image(*tracked->last_depth(), nullptr, body ? &*body : nullptr);
  const int block = std::max(1, int(image.width) / 80);
  const float cell = 4.0f;  // 80 blocks across: 320 panel pixels
  const int cols = int(image.width) / block, rows = int(image.height) / block;
  ImGui::Separator();
  ImGui::Text("depth %ux%u: %s", image.width, image.height, body ? "tracked" : "nobody in front");
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  for (int by = 0; by < rows; ++by)
    for (int bx = 0; bx < cols; ++bx) {
      // the brightest pixel of the block, so that one-pixel skeleton lines stay visible
      int best = -1, best_sum = -1;
      for (int y = by * block; y < (by + 1) * block; ++y)
        for (int x = bx * block; x < (bx + 1) * block; ++x) {
          const std::size_t i = (std::size_t(y) * image.width + std::size_t(x)) * 4;
          const int sum = image.pixels[i] + image.pixels[i + 1] + image.pixels[i + 2];
          const bool bone = image.pixels[i] != image.pixels[i + 1] || image.pixels[i + 1] != image.pixels[i + 2];
          if (sum + (bone ? 1000 : 0) > best_sum) best_sum = sum + (bone ? 1000 : 0), best = int(i);
        }
      const auto* px = &image.pixels[std::size_t(best)];
      const ImVec2 a(origin.x + float(bx) * cell, origin.y + float(by) * cell);
      dl->AddRectFilled(a, ImVec2(a.x + cell, a.y + cell), IM_COL32(px[0], px[1], px[2], 255));
    }
  ImGui::Dummy(ImVec2(float(cols) * cell, float(rows) * cell));
}

void draw_panel(ecs::Registry& reg, const core::FrameTime&) {
  if (!scene::frame_renderer(reg)) return;
  auto& demo = reg.ctx().get<Demo>();
  const auto& screen = reg.ctx().get<scene::Screen>();
  const auto& list = reg.get<input::BodyPlaylist>(demo.performer);
  const auto& wcap = reg.get<ms::CaptureWindow>(demo.performer);
  const auto* overlay = reg.try_get<scene::SkeletonOverlay>(demo.performer);
  const auto* player = reg.try_get<scene::ClipPlayer>(demo.character);
  // the panel: capture progress and confidence, the last query's top 5 (click to play one)
  ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(330, 0), ImGuiCond_Always);
  ImGui::Begin("mosearch", nullptr, ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse);
  const std::string& input_name = list.entries[std::min(list.current, list.entries.size() - 1)].name;
  // a file by its name; a sensor as it describes itself ("OpenNI2 device (uri)")
  ImGui::TextWrapped("input: %s", demo.sensor ? input_name.c_str() : std::filesystem::path(input_name).filename().c_str());
  ImGui::ProgressBar(wcap.capturing ? wcap.progress : 0.0f, ImVec2(-1, 0), wcap.capturing ? "capturing" : "waiting");
  if (overlay && overlay->last) {
    const auto& bf = *overlay->last;
    float mean = 0;
    for (float c : bf.confidence) mean += c / float(anim::kBodyJoints);
    ImGui::Text("joint confidence %.2f  time weight %.2f%s", mean, bf.weight, wcap.low_confidence_held ? " (held)" : "");
  }
  if (demo.last_event) {
    const auto& ev = *demo.last_event;
    ImGui::Separator();
    ImGui::Text("query at %.1f s (%.0f us)", ev.time_s, ev.result.elapsed_us);
    for (std::size_t k = 0; k < ev.result.ranking.size(); ++k) {
      std::string row = fmt::format("{}. {:<14} {:<14} {:.3f} @{:.1f}s", k + 1, ev.labels[k], ev.clip_names[k], ev.result.ranking[k].score,
                                    ev.result.ranking[k].offset_s);
      if (ImGui::Selectable(row.c_str(), player && player->clip_name == ev.clip_names[k])) demo.pick = int(k);
    }
  }
  draw_depth_view(reg.get<input::BodyInput>(demo.performer));
  if (!screen.headless()) ImGui::TextDisabled("space: capture  hold L: low confidence  1-5: pick");
  ImGui::End();
}

void draw_capture_bar(ecs::Registry& reg, const core::FrameTime&) {
  render::Renderer* r = scene::frame_renderer(reg);
  if (!r) return;
  auto& demo = reg.ctx().get<Demo>();
  const glm::vec3 centre = reg.get<scene::FollowCamera>(demo.camera).centre;
  const auto& cw = reg.get<ms::CaptureWindow>(demo.performer);
  // capture progress: a bar over the performer
  glm::vec3 bar0(centre.x + 0.6f, 2.05f, centre.z), bar1(centre.x + 1.6f, 2.05f, centre.z);
  std::vector<render::LineVertex> bar = {{bar0, {0.3f, 0.3f, 0.3f}}, {bar1, {0.3f, 0.3f, 0.3f}}};
  if (cw.capturing) {
    bar.push_back({bar0 + glm::vec3(0, 0.02f, 0), {0.9f, 0.3f, 0.2f}});
    bar.push_back({glm::mix(bar0, bar1, cw.progress) + glm::vec3(0, 0.02f, 0), {0.9f, 0.3f, 0.2f}});
  }
  r->draw_lines(bar);
}

void measure_latency(ecs::Registry& reg, const core::FrameTime&) {
  auto& demo = reg.ctx().get<Demo>();
  const auto& screen = reg.ctx().get<scene::Screen>();
  if (!demo.pending_latency || !screen.presented) return;
  demo.latencies.push_back(std::chrono::duration<double, std::milli>(screen.presented_at - demo.pending_since).count());
  demo.records.back().latency_ms = demo.latencies.back();
  demo.pending_latency = false;
}

void record_framing(ecs::Registry& reg, const core::FrameTime&) {
  auto& demo = reg.ctx().get<Demo>();
  const auto& screen = reg.ctx().get<scene::Screen>();
  const auto* out = reg.ctx().find<scene::FrameOutput>();
  const auto* ctl = reg.ctx().find<scene::RunControl>();
  if (!out || !ctl || !screen.presented || !screen.headless() || ctl->frame % out->png_every != 0) return;
  const auto& d = reg.get<scene::Drawable>(demo.character);
  const auto& rig = scene::rig_get(reg, d.rig);
  glm::vec3 lo, hi;
  scene::drawable_bounds(rig, scene::drawable_matrices(rig, d), lo, hi);
  const auto ext = screen.renderer->extent();
  const glm::mat4 vp = reg.get<scene::FollowCamera>(demo.camera).camera.view_proj();
  FrameRecord rec;
  rec.frame = ctl->frame;
  rec.width = ext.width;
  rec.height = ext.height;
  rec.box = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(), std::numeric_limits<float>::lowest(),
             std::numeric_limits<float>::lowest()};
  for (int c = 0; c < 8; ++c) {
    const glm::vec4 p = vp * glm::vec4(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z, 1.0f);
    if (!(p.w > 1e-6f)) continue;
    const float x = (p.x / p.w * 0.5f + 0.5f) * float(ext.width), y = (p.y / p.w * 0.5f + 0.5f) * float(ext.height);  // Vulkan: y down
    rec.box = {std::min(rec.box[0], x), std::min(rec.box[1], y), std::max(rec.box[2], x), std::max(rec.box[3], y)};
  }
  rec.lowest_m = lo.y;
  rec.highest_m = hi.y;
  rec.rest_height_m = rig.rest_height * glm::length(glm::vec3(d.transform[1]));
  if (const auto* player = reg.try_get<scene::ClipPlayer>(demo.character)) rec.clip = player->clip_name;
  demo.frames.push_back(rec);
}

}  // namespace

core::Status demo_install(ecs::Registry& registry, ecs::Schedule& schedule, Demo demo) {
  registry.ctx().emplace<Demo>(std::move(demo));
  ENGINE_TRY_STATUS(schedule.add_system("input", "demo.keys", read_keys));
  ENGINE_TRY_STATUS(schedule.add_system("update", "demo.queries", log_queries));
  ENGINE_TRY_STATUS(schedule.add_system("animation", "demo.follow", check_follow));
  ENGINE_TRY_STATUS(schedule.add_system("animation", "demo.next_input", next_input));
  ENGINE_TRY_STATUS(schedule.add_system("render", "demo.panel", draw_panel));
  ENGINE_TRY_STATUS(schedule.add_system("render", "demo.capture_bar", draw_capture_bar));
  ENGINE_TRY_STATUS(schedule.add_system("present", "demo.latency", measure_latency));
  ENGINE_TRY_STATUS(schedule.add_system("present", "demo.framing", record_framing));
  return {};
}

core::Status results_save(const Demo& demo, const std::filesystem::path& path) {
  nlohmann::json j;
  j["queries"] = nlohmann::json::array();
  for (const auto& rec : demo.records) {
    nlohmann::json q{{"time_s", rec.time_s}, {"stream", rec.stream}, {"results", rec.results}, {"latency_ms", rec.latency_ms}, {"follow_error_deg", rec.follow_error_deg},
                     {"window", {{"start_s", rec.window_start_s}, {"length_s", rec.window_length_s}}}};
    if (!rec.expected.empty()) q["expected"] = rec.expected;
    q["usable"] = rec.usable;
    q["performer"] = rec.performer;
    q["body_scale"] = rec.body_scale;
    j["queries"].push_back(q);
  }
  j["frames"] = nlohmann::json::array();
  for (const auto& f : demo.frames)
    j["frames"].push_back({{"frame", f.frame}, {"box", f.box}, {"width", f.width}, {"height", f.height}, {"clip", f.clip},
                           {"lowest_m", f.lowest_m}, {"highest_m", f.highest_m}, {"rest_height_m", f.rest_height_m}});
  // names that are not UTF-8 (a file or joint name in another encoding) are replaced, not thrown on
  return core::write_file_atomic(path, ms::json_text(j, 2));
}

core::Result<bool> contact_sheet_save(ecs::Registry& registry, const std::filesystem::path& path, const render::RendererDesc& desc) {
  const auto& demo = registry.ctx().get<Demo>();
  const std::uint32_t tw = 192, th = 144;
  // row 0: the character idle (its rest pose); then one row per transition (the last 12): the
  // clip it played first, then the query's other results
  const std::size_t queries = std::min<std::size_t>(demo.records.size(), 12), rows = queries + 1, cols = 5;
  if (queries == 0) return false;
  auto& rig = scene::rig_get(registry, registry.get<scene::Drawable>(demo.character).rig);
  platform::HeadlessSurface tile_surface(tw, th);
  auto tr = render::Renderer::create(tile_surface, desc);
  if (!tr) return core::unexpected(tr.error());
  auto handle = (*tr)->upload_model(rig.model);
  if (!handle) return core::unexpected(handle.error());
  render::RgbaImage sheet;
  sheet.width = std::uint32_t(cols) * tw;
  sheet.height = std::uint32_t(rows) * th;
  sheet.pixels.assign(std::size_t(sheet.width) * sheet.height * 4, 0);
  for (std::size_t i = 3; i < sheet.pixels.size(); i += 4) sheet.pixels[i] = 255;  // empty tiles: opaque black
  auto draw_tile = [&](const scene::Drawable& tile, std::size_t ri, std::size_t ci) -> core::Status {
    auto tp = scene::drawable_matrices(rig, tile);
    glm::vec3 lo, hi;
    scene::drawable_bounds(rig, tp, lo, hi);
    auto began = (*tr)->begin_frame(render::Camera::frame_box(lo, hi, float(tw) / float(th)));
    if (!began) return core::unexpected(began.error());
    (*tr)->draw_grid(1.5f, 0.5f, glm::vec3(0.5f * (lo.x + hi.x), 0.0f, 0.5f * (lo.z + hi.z)));
    (*tr)->draw_model(*handle, tp);
    ENGINE_TRY_STATUS((*tr)->end_frame());
    auto img = (*tr)->read_pixels();
    if (!img) return core::unexpected(img.error());
    for (std::uint32_t y = 0; y < th; ++y)
      std::memcpy(&sheet.pixels[((ri * th + y) * sheet.width + ci * tw) * 4], &img->pixels[std::size_t(y) * tw * 4], tw * 4);
    return {};
  };
  ENGINE_TRY_STATUS(draw_tile(scene::Drawable{}, 0, 0));  // idle: the model's own node transforms
  const std::size_t first = demo.records.size() - queries;
  for (std::size_t qi = 0; qi < queries; ++qi) {
    const auto& rec = demo.records[first + qi];
    for (std::size_t ci = 0; ci < cols && ci < rec.clips.size(); ++ci) {
      // the character (and its rig's cache of retargeted clips) poses for each tile, at the
      // origin, without blending from the previous tile
      const std::uint32_t clip = rec.clips[ci];
      auto retargeted = scene::rig_clip(rig, demo.index->clips[clip].name, ms::index_clip_loader(demo.index, clip));
      if (!retargeted) continue;
      scene::Drawable tile;
      scene::ClipPlayer player;
      scene::clip_player_start(player, tile, rig, demo.index->clips[clip].name, **retargeted, rec.offsets[ci]);
      tile.pose = scene::clip_player_sample(player, player.time_s);
      tile.posed = true;
      ENGINE_TRY_STATUS(draw_tile(tile, qi + 1, ci));
    }
  }
  ENGINE_TRY_STATUS(render::write_png(path, sheet));
  return true;
}

}  // namespace kinect_retrieval
