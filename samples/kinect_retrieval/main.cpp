// kinect_retrieval: the main demo. A performer's body stream (recorded, simulated, or a sensor)
// feeds capture windows; each closed window queries the motion index; the character picks the top
// clip, retargeted onto its skeleton, and blends into it at the matching phase by inertialization.
//
//   kinect_retrieval [--index FILE] [--stream FILE]... [--simulate CLIP] [--character FILE.glb]
//                    [--headless --out DIR] [--width W --height H] [--validation]
// Defaults: the embedded library (indexed on first run into the output folder), the held-out
// performer's streams in assets/motion/streams, the default character.
// Headless output: numbered PNG frames, an mp4 when ffmpeg is present, contact_sheet.png of each
// query's top results, and results.json with every query and its ranking.
// Windowed keys: space starts a capture, hold L for low time-confidence, 1-5 pick a result, Esc quits.

#include <engine/anim/blend.hpp>
#include <engine/anim/retarget.hpp>
#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/gltf_model.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/core/cli_checks.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/log.hpp>
#include <engine/core/main_guard.hpp>
#include <engine/core/time.hpp>
#include <engine/ecs/registry.hpp>
#include <engine/ecs/schedule.hpp>
#include <engine/render/renderer.hpp>
#include <engine/render/video.hpp>
#include <engine/input/openni_source.hpp>
#include <motion_search/module.hpp>
#include <motion_search/result_json.hpp>

#include <CLI/CLI.hpp>
#include <imgui.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>

using namespace engine;
namespace ms = motion_search;

namespace {

struct Playback {
  std::string clip_name;
  const anim::Clip* clip = nullptr;  // retargeted, origin 0 / heading 0
  double time_s = 0;
  glm::quat rebase_rot{1, 0, 0, 0};
  glm::vec3 rebase_pos{0.0f};
  anim::InertializeState blend;
};

// The character: a glTF model, its node skeleton, a retargeter and the clips retargeted so far.
struct Character {
  assets::ModelData model;
  anim::Skeleton skeleton;
  anim::Retargeter retargeter;
  std::map<std::string, anim::Clip> clips;
  Playback play;
  anim::Pose pose, prev_pose;
  bool has_pose = false;
};

struct QueryRecord {
  double time_s;
  double window_start_s = 0, window_length_s = 0;  ///< in the stream file's own time
  std::string stream, expected;
  nlohmann::json results = nlohmann::json::array();
  nlohmann::json usable, body_scale;  ///< the window's usage; the performer's size the query used (null: the window's own)
  std::uint64_t performer = 0;
  double latency_ms = 0;
  double follow_error_deg = -1;  ///< character pose vs the clip's pose 1 s after the clip started
};

anim::Pose sample_rebased(const Playback& p, double t) {
  anim::Pose pose = anim::clip_sample(*p.clip, t);
  pose.local_positions[0] = p.rebase_rot * pose.local_positions[0] + p.rebase_pos;
  pose.local_rotations[0] = glm::normalize(p.rebase_rot * pose.local_rotations[0]);
  return pose;
}

std::array<glm::vec3, anim::kBodyJoints> body_of(const Character& c, const anim::Pose& pose) {
  std::vector<glm::vec3> gp(c.skeleton.size());
  std::vector<glm::quat> gr(c.skeleton.size());
  anim::forward_kinematics(gp, gr, c.skeleton, pose);
  return anim::body_positions(c.retargeter.target_map, gp, gr);
}

// Starts playing a retrieved clip at offset_s from where the character is, facing where it faces.
core::Status start_clip(Character& c, const ms::MotionIndex& index, std::uint32_t clip_id, double offset_s) {
  const auto& ic = index.clips[clip_id];
  auto it = c.clips.find(ic.name);
  if (it == c.clips.end()) {
    auto loaded = ms::load_index_clip(ic);
    if (!loaded) return core::unexpected(loaded.error());
    const anim::Clip* src = &*loaded;
    anim::RetargetOptions o;
    o.fps = 30.0;
    auto rt = anim::retarget_clip(c.retargeter, *src, o);
    if (!rt) return core::unexpected(rt.error());
    it = c.clips.emplace(ic.name, std::move(*rt)).first;
  }
  Playback p;
  p.clip_name = ic.name;
  p.clip = &it->second;
  p.time_s = std::clamp(offset_s, 0.0, p.clip->duration_s());
  // rebase so the clip's frame at the offset stands where the character stands now
  auto clip_body = body_of(c, anim::clip_sample(*p.clip, p.time_s));
  glm::vec3 clip_hip = 0.5f * (clip_body[std::size_t(anim::BodyJoint::left_hip)] + clip_body[std::size_t(anim::BodyJoint::right_hip)]);
  float heading = 0.0f;
  glm::vec3 here(0.0f);
  if (c.has_pose) {
    auto now = body_of(c, c.pose);
    heading = anim::body_heading(now);
    here = 0.5f * (now[std::size_t(anim::BodyJoint::left_hip)] + now[std::size_t(anim::BodyJoint::right_hip)]);
  }
  p.rebase_rot = glm::angleAxis(heading - anim::body_heading(clip_body), glm::vec3(0, 1, 0));
  glm::vec3 moved = p.rebase_rot * clip_hip;
  p.rebase_pos = glm::vec3(here.x - moved.x, 0.0f, here.z - moved.z);
  if (c.has_pose) {
    const float dt = 1.0f / 30.0f;
    anim::inertialize_transition(p.blend, c.pose, c.prev_pose, sample_rebased(p, p.time_s), sample_rebased(p, p.time_s - dt), dt);
  }
  c.play = std::move(p);
  return {};
}

void advance(Character& c, double dt) {
  if (!c.play.clip) return;
  c.play.time_s += dt;
  if (c.play.time_s > c.play.clip->duration_s()) {
    // loop the clip from its start, re-based to where it ended
    auto end_body = body_of(c, c.pose);
    c.play.time_s = 0.0;
    auto start_body = body_of(c, anim::clip_sample(*c.play.clip, 0.0));
    auto hip_centre = [](const std::array<glm::vec3, anim::kBodyJoints>& body) {
      return 0.5f * (body[std::size_t(anim::BodyJoint::left_hip)] + body[std::size_t(anim::BodyJoint::right_hip)]);
    };
    glm::vec3 a = hip_centre(start_body), b = hip_centre(end_body);
    c.play.rebase_rot = glm::angleAxis(anim::body_heading(end_body) - anim::body_heading(start_body), glm::vec3(0, 1, 0));
    glm::vec3 m = c.play.rebase_rot * a;
    c.play.rebase_pos = glm::vec3(b.x - m.x, 0.0f, b.z - m.z);
    const float fdt = float(dt);
    anim::inertialize_transition(c.play.blend, c.pose, c.prev_pose, sample_rebased(c.play, 0.0), sample_rebased(c.play, -fdt), fdt);
  }
  c.prev_pose = c.pose;
  c.pose = anim::inertialize_update(c.play.blend, sample_rebased(c.play, c.play.time_s), 0.12f, float(dt));
  c.has_pose = true;
}

render::ModelPose character_matrices(const Character& c) {
  auto nodes = c.model.nodes;
  if (c.has_pose)
    for (std::size_t j = 0; j < nodes.size() && j < c.pose.size(); ++j) {
      nodes[j].translation = c.pose.local_positions[j];
      nodes[j].rotation = c.pose.local_rotations[j];
    }
  return render::model_pose_matrices(c.model, nodes);
}

int run(int argc, char** argv) {
  CLI::App app{"kinect_retrieval: perform a motion, retrieve the mocap clip, watch the character play it"};
  std::string index_path, character_path = (core::assets_dir() / "characters" / "humanoid.glb").string();
  std::string out_dir = "kinect_retrieval_out", simulate, openni_uri;
  bool use_openni = false;
  std::vector<std::string> streams;
  bool headless = false, validation = false;
  std::uint32_t width = 1280, height = 720;
  int max_frames = 0, png_every = 5;
  app.add_option("--index", index_path, "motion index (default: index the embedded library into the output folder)");
  app.add_option("--stream", streams, "body stream CSV to replay (repeatable)");
  app.add_option("--simulate", simulate, "a motion clip to perform through the Kinect simulator");
  auto* openni_opt = app.add_option("--openni", openni_uri, "an OpenNI2 device URI or .oni file ('' = any device)")->expected(0, 1);
  app.add_option("--character", character_path, "glTF character");
  app.add_flag("--headless", headless, "render offscreen: PNG frames, mp4, contact sheet, results.json");
  app.add_option("--out", out_dir, "output folder");
  app.add_option("--width", width, "image width")->check(core::whole_in(64, 8192));
  app.add_option("--height", height, "image height")->check(core::whole_in(64, 8192));
  app.add_option("--frames", max_frames, "stop after this many frames (0: when the inputs end / the window closes)")
      ->check(core::whole_in(0, 100000000));
  app.add_flag("--validation", validation, "Vulkan validation layer");
  app.add_option("--png-every", png_every, "headless: write every Nth frame as PNG (the mp4 gets every frame)")
      ->check(core::whole_in(1, 100000000));
  CLI11_PARSE(app, argc, argv);
  use_openni = openni_opt->count() > 0;
  auto die = [](const std::string& msg) {
    std::fprintf(stderr, "kinect_retrieval: error: %s\n", msg.c_str());
    return 1;
  };
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir))
    return die(fmt::format("--out {}: cannot make the folder: {}", out_dir, ec ? ec.message() : "a file has that name"));

  // the index
  std::shared_ptr<const ms::MotionIndex> index;
  if (index_path.empty()) {
    index_path = (std::filesystem::path(out_dir) / "embedded.idx").string();
    // the cached index is rebuilt when missing or unreadable (e.g. written by an older format version)
    if (!std::filesystem::exists(index_path) || !ms::index_load(index_path)) {
      auto sources = ms::load_clip_sources({core::assets_dir() / "motion" / "clips"}, {});
      if (!sources) return die(sources.error().message);
      std::string warning;
      auto settings = ms::shipped_index_settings(&warning);
      if (!warning.empty()) std::fprintf(stderr, "kinect_retrieval: warning: %s\n", warning.c_str());
      auto built = ms::index_build(std::move(*sources), settings);
      if (!built) return die(built.error().message);
      if (auto s = ms::index_save(index_path, *built); !s) return die(s.error().message);
      std::printf("indexed the embedded library into %s\n", index_path.c_str());
    }
  }
  auto loaded_index = ms::index_load(index_path);
  if (!loaded_index) return die(loaded_index.error().message);
  index = std::make_shared<const ms::MotionIndex>(std::move(*loaded_index));

  // the inputs: streams in turn (or one simulated performance)
  std::vector<std::pair<std::string, anim::BodyStream>> inputs;
  if (!simulate.empty()) {
    auto clips = assets::motion_load(simulate);
    if (!clips) return die(clips.error().message);
    auto m = anim::body_map_auto(clips->front().skeleton);
    if (!m) return die(simulate + ": " + m.error().message);
    inputs.emplace_back(simulate, anim::kinect_simulate(clips->front(), *m, {}));
  }
  if (streams.empty() && simulate.empty()) {
    const auto dir = core::assets_dir() / "motion" / "streams";
    for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
      if (it->path().extension() == ".csv" && it->path().filename() != "labels.csv") streams.push_back(it->path().string());
    if (ec) return die(fmt::format("{}: cannot list the default streams: {}", dir.string(), ec.message()));
  }
  std::sort(streams.begin(), streams.end());
  for (const auto& s : streams) {
    auto st = assets::body_stream_load(s);
    if (!st) return die(st.error().message);
    inputs.emplace_back(s, std::move(*st));
  }
  std::unique_ptr<input::OpenNiSource> sensor;
  if (use_openni) {
    auto src = input::OpenNiSource::open(openni_uri);
    if (!src) return die(src.error().message);
    sensor = std::move(*src);
    std::printf("kinect_retrieval: sensor %s%s\n", sensor->describe().c_str(),
                sensor->has_skeleton_tracker() ? "" : " (depth only: no skeleton tracker, so no captures)");
    inputs.clear();
    anim::BodyStream empty;
    empty.frames.resize(1);
    inputs.emplace_back(sensor->describe(), std::move(empty));
  }
  if (inputs.empty()) return die("no input streams");

  // the character
  Character ch;
  auto model = assets::gltf_load_model(character_path);
  if (!model) return die(model.error().message);
  ch.model = std::move(*model);
  auto sk = assets::gltf_load_skeleton(character_path);
  if (!sk) return die(sk.error().message);
  ch.skeleton = std::move(*sk);
  auto rt = anim::retarget_prepare(ch.skeleton);
  if (!rt) return die(character_path + ": " + rt.error().message);
  ch.retargeter = std::move(*rt);

  // the world
  ecs::Registry world;
  ecs::Schedule schedule;
  if (auto s = ms::install(world, schedule, ms::ModuleConfig{index, {}}); !s) return die(s.error().message);
  auto performer = world.create();
  std::size_t input_index = 0;
  double input_started_at = 0.0;
  auto start_input = [&](double now) {
    input_started_at = now;
    std::unique_ptr<input::BodySource> src;
    if (sensor) src = std::move(sensor);
    else src = std::make_unique<input::RecordedSource>(inputs[input_index].second, false, inputs[input_index].first, now);
    ms::BodyInput in;
    in.source = std::move(src);
    world.emplace<ms::BodyInput>(performer, std::move(in));  // a new source: the module starts a new performer
    // one capture window for the whole run: the module cuts a window at a performer switch
    if (!world.try_get<ms::CaptureWindow>(performer)) {
      ms::CaptureWindow w;
      w.trigger = headless ? ms::Trigger::timer : ms::Trigger::request;
      w.last_close_s = now;
      world.emplace<ms::CaptureWindow>(performer, std::move(w));
    }
  };
  std::vector<QueryRecord> records;
  std::vector<std::vector<std::uint32_t>> sheet_rows;
  std::vector<std::vector<double>> sheet_offsets;
  std::vector<anim::BodyFrame> skeleton_frames;
  std::chrono::steady_clock::time_point pending_since;
  bool pending_latency = false;
  int pick = -1;
  double follow_check_at = -1;
  std::size_t follow_record = 0;
  std::optional<ms::RetrievalEvent> last_event;
  if (auto s = schedule.add_system("animation", "demo.character", [&](ecs::Registry& reg, const core::FrameTime& t) {
        reg.events<ms::RetrievalEvent>().drain([&](ms::RetrievalEvent& ev) {
          if (ev.error) {
            core::log_warn("query failed: {}", ev.error->message);
            return;
          }
          QueryRecord rec;
          rec.time_s = ev.time_s;
          rec.stream = inputs[input_index].first;
          rec.expected = inputs[input_index].second.meta_value("label");
          {
            // the window's first frame, in the stream file's own time (exactly, so a standalone
            // `mosearch query --start-s` on the file selects the same frames)
            const auto& sf = inputs[input_index].second.frames;
            double approx = ev.result.window_start_s - input_started_at + sf.front().time_s;
            auto best = std::min_element(sf.begin(), sf.end(), [&](const anim::BodyFrame& a, const anim::BodyFrame& b) {
              return std::abs(a.time_s - approx) < std::abs(b.time_s - approx);
            });
            rec.window_start_s = best->time_s;
          }
          rec.window_length_s = ev.result.window_length_s;
          rec.usable = ms::usage_json(ev.result.usable);
          rec.performer = ev.performer_id;
          if (ev.body_scale) rec.body_scale = ms::body_scale_json(*ev.body_scale);
          rec.results = ms::ranking_json(*index, ev.result);
          std::vector<std::uint32_t> row;
          std::vector<double> offs;
          for (const auto& e : ev.result.ranking) {
            row.push_back(e.clip);
            offs.push_back(e.offset_s);
          }
          std::printf("t=%6.2fs %-40s expected %-14s -> %s (%.3f)  %s\n", ev.time_s, std::filesystem::path(rec.stream).filename().c_str(),
                      rec.expected.c_str(), ev.labels.empty() ? "-" : ev.labels[0].c_str(),
                      ev.result.ranking.empty() ? 0.0 : ev.result.ranking[0].score,
                      ev.labels.size() > 1 ? fmt::format("then {} {} {} {}", ev.labels[1], ev.labels.size() > 2 ? ev.labels[2] : "",
                                                         ev.labels.size() > 3 ? ev.labels[3] : "", ev.labels.size() > 4 ? ev.labels[4] : "").c_str() : "");
          records.push_back(std::move(rec));
          sheet_rows.push_back(row);
          sheet_offsets.push_back(offs);
          if (!ev.result.ranking.empty()) {
            // latency counts from the window closing: the query's own time, then starting the clip
            // (load + retarget on first use) and rendering the frame that shows it
            pending_since = std::chrono::steady_clock::now() -
                            std::chrono::microseconds(std::int64_t(std::llround(ev.result.elapsed_us)));
            if (auto st = start_clip(ch, *index, ev.result.ranking[0].clip, ev.result.ranking[0].offset_s); !st)
              core::log_warn("cannot play {}: {}", ev.clip_names[0], st.error().message);
            pending_latency = true;
            follow_check_at = ev.time_s + 1.0;  // over 8 blend half-lives later
            follow_record = records.size() - 1;
          }
          last_event = std::move(ev);
        });
        if (pick >= 0 && last_event && std::size_t(pick) < last_event->result.ranking.size()) {
          const auto& e = last_event->result.ranking[std::size_t(pick)];
          (void)start_clip(ch, *index, e.clip, e.offset_s);
          pick = -1;
        }
        advance(ch, t.dt_s);
        if (follow_check_at > 0 && t.time_s >= follow_check_at && ch.play.clip) {
          // does the character follow the clip? the largest joint-angle difference to the clip's own pose
          anim::Pose want = sample_rebased(ch.play, ch.play.time_s);
          double worst = 0;
          for (std::size_t j = 0; j < want.size(); ++j) {
            double d = std::min(1.0, double(std::abs(glm::dot(want.local_rotations[j], ch.pose.local_rotations[j]))));
            worst = std::max(worst, glm::degrees(2.0 * std::acos(d)));
          }
          records[follow_record].follow_error_deg = worst;
          follow_check_at = -1;
        }
        const auto& in = reg.get<ms::BodyInput>(performer);
        skeleton_frames.insert(skeleton_frames.end(), in.recent.begin(), in.recent.end());
        if (skeleton_frames.size() > 2) skeleton_frames.erase(skeleton_frames.begin(), skeleton_frames.end() - 2);
      }); !s)
    return die(s.error().message);

  // the renderer
  std::unique_ptr<platform::Surface> surface;
  platform::GlfwSurface* window = nullptr;
  if (!headless) {
    auto w = platform::GlfwSurface::create(width, height, "kinect_retrieval");
    if (w) {
      window = w->get();
      surface = std::move(*w);
    } else {
      std::fprintf(stderr, "kinect_retrieval: %s; running headless into %s\n", w.error().message.c_str(), out_dir.c_str());
      headless = true;
    }
  }
  if (headless) surface = std::make_unique<platform::HeadlessSurface>(width, height);
  render::RendererDesc rd;
  rd.validation = validation;
  auto renderer = render::Renderer::create(*surface, rd);
  if (!renderer) return die(renderer.error().message);
  auto& r = **renderer;
  auto handle = r.upload_model(ch.model);
  if (!handle) return die(handle.error().message);
  if (auto s = r.enable_ui(window); !s) return die(s.error().message);
  std::printf("kinect_retrieval: %zu clips indexed, %zu input streams, character %s, %s on %s\n", index->clips.size(), inputs.size(),
              character_path.c_str(), headless ? "headless" : "windowed", r.device_name().c_str());

  // every frame goes to ffmpeg through a pipe (raw RGBA), when ffmpeg is there
  std::optional<render::VideoWriter> video;
  if (headless && render::video_available() && width % 2 == 0 && height % 2 == 0) {
    auto v = render::VideoWriter::open(std::filesystem::path(out_dir) / "kinect_retrieval.mp4", width, height, 30.0);
    if (v) video.emplace(std::move(*v));
    else std::fprintf(stderr, "kinect_retrieval: warning: no video: %s\n", v.error().message.c_str());
  }
  start_input(0.0);
  auto clock = core::FrameClock::fixed_step(1.0 / 30.0);
  std::vector<double> frame_ms, loop_ms, latencies;
  int frame = 0;
  for (;; ++frame) {
    if (max_frames > 0 && frame >= max_frames) break;
    surface->poll_events();
    if (window && (window->should_close() || window->key_down(256 /* Esc */))) break;
    auto ft = clock.tick();
    auto& win = world.get<ms::CaptureWindow>(performer);
    if (window) {
      if (window->key_down(32)) win.start_requested = true;
      win.low_confidence_held = window->key_down(76);
      for (int k = 0; k < 5; ++k)
        if (window->key_down(49 + k)) pick = k;
    }
    auto t0 = std::chrono::steady_clock::now();
    schedule.run(world, ft);
    auto& in = world.get<ms::BodyInput>(performer);
    if (in.lost && use_openni && max_frames == 0) break;  // the sensor went away: stop cleanly
    // next input when this one ends and its last window has closed (or holds nothing of it)
    const auto& cap = world.get<ms::CaptureWindow>(performer);
    if (in.source->finished() && (!cap.capturing || cap.frames.empty())) {
      if (++input_index >= inputs.size()) break;
      start_input(ft.time_s);
    }
    // camera follows the character
    auto pose = character_matrices(ch);
    glm::vec3 lo, hi;
    assets::model_bounds(ch.model, pose.node_globals, lo, hi);
    glm::vec3 centre = 0.5f * (lo + hi);
    glm::vec3 box(1.3f, 1.0f, 0.5f);
    auto cam = render::Camera::frame_box(glm::vec3(centre.x - box.x, 0.0f, centre.z - box.z), glm::vec3(centre.x + box.x, 2.0f, centre.z + box.z),
                                         float(r.extent().width) / float(std::max(1u, r.extent().height)), 0.0f, 10.0f);
    auto began = r.begin_frame(cam);
    if (!began) return die(began.error().message);
    if (*began) {
      // the panel: capture progress and confidence, the last query's top 5 (click to play one)
      r.ui_new_frame(float(ft.dt_s));
      ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_Always);
      ImGui::SetNextWindowSize(ImVec2(330, 0), ImGuiCond_Always);
      ImGui::Begin("mosearch", nullptr, ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse);
      ImGui::Text("input: %s", std::filesystem::path(inputs[input_index].first).filename().c_str());
      const auto& wcap = world.get<ms::CaptureWindow>(performer);
      ImGui::ProgressBar(wcap.capturing ? wcap.progress : 0.0f, ImVec2(-1, 0), wcap.capturing ? "capturing" : "waiting");
      if (!skeleton_frames.empty()) {
        const auto& bf = skeleton_frames.back();
        float mean = 0;
        for (float c : bf.confidence) mean += c / float(anim::kBodyJoints);
        ImGui::Text("joint confidence %.2f  time weight %.2f%s", mean, bf.weight, wcap.low_confidence_held ? " (held)" : "");
      }
      if (last_event) {
        ImGui::Separator();
        ImGui::Text("query at %.1f s (%.0f us)", last_event->time_s, last_event->result.elapsed_us);
        for (std::size_t k = 0; k < last_event->result.ranking.size(); ++k) {
          std::string row = fmt::format("{}. {:<14} {:<14} {:.3f} @{:.1f}s", k + 1, last_event->labels[k], last_event->clip_names[k],
                                        last_event->result.ranking[k].score, last_event->result.ranking[k].offset_s);
          if (ImGui::Selectable(row.c_str(), ch.play.clip_name == last_event->clip_names[k])) pick = int(k);
        }
      }
      if (!headless) ImGui::TextDisabled("space: capture  hold L: low confidence  1-5: pick");
      ImGui::End();
      r.draw_grid(6.0f, 0.5f, glm::vec3(std::round(centre.x), 0.0f, std::round(centre.z)));
      r.draw_model(*handle, pose);
      if (!skeleton_frames.empty()) {
        // the performer as the sensor saw them, turned to face the camera, beside the character
        const auto& bf = skeleton_frames.back();
        glm::vec3 torso = bf[anim::BodyJoint::torso];
        float feet = std::min(bf[anim::BodyJoint::left_foot].y, bf[anim::BodyJoint::right_foot].y);
        if (!std::isfinite(feet) || !std::isfinite(torso.x)) feet = 0.0f, torso = glm::vec3(0.0f);
        glm::mat4 xf = glm::translate(glm::mat4(1.0f), glm::vec3(centre.x + 1.1f, -feet, centre.z)) *
                       glm::rotate(glm::mat4(1.0f), glm::radians(180.0f), glm::vec3(0, 1, 0)) *
                       glm::translate(glm::mat4(1.0f), glm::vec3(-torso.x, 0.0f, -torso.z));
        r.draw_lines(render::body_skeleton_lines(bf, xf));
      }
      // capture progress: a bar over the performer
      const auto& cw = world.get<ms::CaptureWindow>(performer);
      glm::vec3 bar0(centre.x + 0.6f, 2.05f, centre.z), bar1(centre.x + 1.6f, 2.05f, centre.z);
      std::vector<render::LineVertex> bar = {{bar0, {0.3f, 0.3f, 0.3f}}, {bar1, {0.3f, 0.3f, 0.3f}}};
      if (cw.capturing) bar.push_back({bar0 + glm::vec3(0, 0.02f, 0), {0.9f, 0.3f, 0.2f}}), bar.push_back({glm::mix(bar0, bar1, cw.progress) + glm::vec3(0, 0.02f, 0), {0.9f, 0.3f, 0.2f}});
      r.draw_lines(bar);
      if (auto s = r.end_frame(); !s) return die(s.error().message);
      if (pending_latency) {
        latencies.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - pending_since).count());
        records.back().latency_ms = latencies.back();
        pending_latency = false;
      }
      if (headless) {
        auto img = r.read_pixels();
        if (!img) return die(img.error().message);
        loop_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        if (video)
          if (auto s = video->add_frame(*img); !s) {
            std::fprintf(stderr, "kinect_retrieval: warning: %s; the video is dropped\n", s.error().message.c_str());
            video.reset();
          }
        if (frame % png_every == 0)
          if (auto s = render::write_png(std::filesystem::path(out_dir) / fmt::format("frame_{:05d}.png", frame), *img); !s)
            return die(s.error().message);
      }
    }
    frame_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }

  if (headless) {
    // results.json
    nlohmann::json j;
    j["queries"] = nlohmann::json::array();
    for (const auto& rec : records) {
      nlohmann::json q{{"time_s", rec.time_s}, {"stream", rec.stream}, {"results", rec.results}, {"latency_ms", rec.latency_ms}, {"follow_error_deg", rec.follow_error_deg},
                       {"window", {{"start_s", rec.window_start_s}, {"length_s", rec.window_length_s}}}};
      if (!rec.expected.empty()) q["expected"] = rec.expected;
      q["usable"] = rec.usable;
      q["performer"] = rec.performer;
      q["body_scale"] = rec.body_scale;
      j["queries"].push_back(q);
    }
    // names that are not UTF-8 (a file or joint name in another encoding) are replaced, not thrown on
    const auto text = ms::json_text(j, 2);
    if (auto s = core::write_file_atomic(std::filesystem::path(out_dir) / "results.json", text); !s) return die(s.error().message);
    // contact sheet: a row per query, its top results at their offsets
    const std::uint32_t tw = 192, th = 144;
    std::size_t rows = std::min<std::size_t>(sheet_rows.size(), 12), cols = 5;
    if (rows > 0) {
      platform::HeadlessSurface tile_surface(tw, th);
      auto tr = render::Renderer::create(tile_surface, rd);
      if (!tr) return die(tr.error().message);
      auto th_handle = (*tr)->upload_model(ch.model);
      if (!th_handle) return die(th_handle.error().message);
      render::RgbaImage sheet;
      sheet.width = std::uint32_t(cols) * tw;
      sheet.height = std::uint32_t(rows) * th;
      sheet.pixels.assign(std::size_t(sheet.width) * sheet.height * 4, 0);
      std::size_t first = sheet_rows.size() - rows;
      for (std::size_t ri = 0; ri < rows; ++ri)
        for (std::size_t ci = 0; ci < cols && ci < sheet_rows[first + ri].size(); ++ci) {
          // the run is over: the character (and its cache of retargeted clips) poses for each tile,
          // at the origin, without blending from the previous tile
          ch.has_pose = false;
          if (!start_clip(ch, *index, sheet_rows[first + ri][ci], sheet_offsets[first + ri][ci])) continue;
          ch.pose = sample_rebased(ch.play, ch.play.time_s);
          ch.has_pose = true;
          auto tp = character_matrices(ch);
          glm::vec3 lo, hi;
          assets::model_bounds(ch.model, tp.node_globals, lo, hi);
          (void)(*tr)->begin_frame(render::Camera::frame_box(lo, hi, float(tw) / float(th)));
          (*tr)->draw_grid(1.5f, 0.5f, glm::vec3(0.5f * (lo.x + hi.x), 0.0f, 0.5f * (lo.z + hi.z)));
          (*tr)->draw_model(*th_handle, tp);
          if (auto s = (*tr)->end_frame(); !s) return die(s.error().message);
          auto img = (*tr)->read_pixels();
          if (!img) return die(img.error().message);
          for (std::uint32_t y = 0; y < th; ++y)
            std::memcpy(&sheet.pixels[((ri * th + y) * sheet.width + ci * tw) * 4], &img->pixels[std::size_t(y) * tw * 4], tw * 4);
        }
      if (auto s = render::write_png(std::filesystem::path(out_dir) / "contact_sheet.png", sheet); !s) return die(s.error().message);
      std::printf("wrote %s/contact_sheet.png\n", out_dir.c_str());
    }
    if (video) {
      if (auto s = video->finish(); s) std::printf("wrote %s\n", video->path().c_str());
      else std::fprintf(stderr, "kinect_retrieval: warning: %s\n", s.error().message.c_str());
      video.reset();
    }
  }
  std::sort(frame_ms.begin(), frame_ms.end());
  std::sort(loop_ms.begin(), loop_ms.end());
  std::sort(latencies.begin(), latencies.end());
  int correct = 0, labelled = 0;
  for (const auto& rec : records)
    if (!rec.expected.empty() && !rec.results.empty()) ++labelled, correct += rec.results[0]["label"] == rec.expected;
  std::printf("kinect_retrieval: %d frames, %zu queries (%d of %d labelled ones retrieved their action), frame median %.2f ms, "
              "loop (input, capture, search, animation, render, readback) median %.2f ms, "
              "window close -> first frame of the new clip median %.2f ms\n",
              frame, records.size(), correct, labelled, frame_ms.empty() ? 0.0 : frame_ms[frame_ms.size() / 2],
              loop_ms.empty() ? (frame_ms.empty() ? 0.0 : frame_ms[frame_ms.size() / 2]) : loop_ms[loop_ms.size() / 2],
              latencies.empty() ? 0.0 : latencies[latencies.size() / 2]);
  if (headless) std::printf("wrote %s/results.json\n", out_dir.c_str());
  if (r.validation_messages() > 0) return die(fmt::format("{} Vulkan validation messages", r.validation_messages()));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return engine::core::guarded_main("kinect_retrieval", [&] { return run(argc, argv); });
}
