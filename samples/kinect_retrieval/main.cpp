// kinect_retrieval: the main demo. A performer's body stream (recorded, simulated, or a sensor)
// feeds capture windows; each closed window queries the motion index; the character picks the top
// clip, retargeted onto its skeleton, and blends into it at the matching phase by inertialization.
//
//   kinect_retrieval [--index FILE | --library DIR] [--stream FILE]... [--simulate CLIP] [--character FILE.glb]
//                    [--openni [URI|FILE.oni] | --freenect [INDEX] | --depth-replay CLIP] [--tracker nite|depth|auto]
//                    [--depth-model FILE]
//                    [--headless --out DIR] [--width W --height H] [--validation]
// Defaults: the embedded library (indexed on first run into the output folder; for the depth
// tracker's bodies with the clips as the tracker follows them too), the held-out
// performer's streams in assets/motion/streams, the default character.
// Headless output: numbered PNG frames, an mp4 when ffmpeg is present, contact_sheet.png of each
// query's top results, and results.json with every query and its ranking.
// Windowed keys: space starts a capture, hold L for low time-confidence, 1-5 pick a result, Esc quits.
// Sensors: an OpenNI2 device or .oni recording (bodies from NiTE2 when it is installed, else from
// the engine's depth tracker; --tracker chooses), or a Kinect for Xbox 360 through libfreenect
// (bodies from the depth tracker; under Debian's `fakenect` wrapper, a fakenect recording), or
// --depth-replay: a clip drawn as a Kinect's depth and tracked (depth_replay.hpp).
//
// This file is wiring: options, the world (engine::input, motion_search, engine::scene and the
// demo's own systems in retrieval_demo.hpp), the run, the files at the end.

#include "depth_replay.hpp"
#include "retrieval_demo.hpp"

#include <engine/assets/input_formats.hpp>
#include <engine/assets/labels.hpp>
#include <engine/core/cli_checks.hpp>
#include <engine/bodytrack/forest.hpp>
#include <engine/bodytrack/tracker.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/main_guard.hpp>
#include <engine/core/text.hpp>
#include <engine/input/body_input.hpp>
#include <engine/input/freenect_source.hpp>
#include <engine/input/openni_source.hpp>
#include <engine/scene/inputs.hpp>
#include <engine/scene/scene.hpp>
#include <motion_search/module.hpp>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>

using namespace engine;
namespace ms = motion_search;

namespace {

// What a sensor's bodies come from, for the start-up line.
std::string sensor_bodies(const input::BodySource& source) {
  if (dynamic_cast<const input::TrackedBodySource*>(&source)) return " (bodies from the depth tracker)";
  const auto* openni = dynamic_cast<const input::OpenNiSource*>(&source);
  if (openni && openni->has_skeleton_tracker()) return " (bodies from NiTE2)";
  return " (depth only: no skeleton tracker, so no captures)";
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int run(int argc, char** argv) {
  CLI::App app{"kinect_retrieval: perform a motion, retrieve the mocap clip, watch the character play it"};
  std::string index_path, character_path = (core::assets_dir() / "characters" / "humanoid.glb").string();
  std::string out_dir = "kinect_retrieval_out", simulate, openni_uri, tracker_name = "auto", depth_model, depth_replay;
  int freenect_index = 0;
  std::vector<std::string> streams;
  bool headless = false, validation = false;
  std::uint32_t width = 1280, height = 720;
  int max_frames = 0, png_every = 5;
  auto* index_opt = app.add_option("--index", index_path, "motion index (default: index the library into the output folder)")->check(engine::core::non_empty_path());
  std::string library_dir;
  app.add_option("--library", library_dir,
                 "motion clips to index into the output folder when no --index is given (default: the embedded library, assets/motion/clips)")
      ->check(CLI::ExistingDirectory)
      ->excludes(index_opt)->check(engine::core::non_empty_path());
  app.add_option("--stream", streams, "body stream CSV or Kinect dataset skeleton file (UTKinect, MSR Action3D, MSRC-12) to replay (repeatable)");
  app.add_option("--simulate", simulate, "a motion clip to perform through the Kinect simulator (" + assets::motion_formats_text() + ")");
  auto* openni_opt = app.add_option("--openni", openni_uri, "an OpenNI2 device URI or .oni file ('' = any device)")->expected(0, 1);
  auto* freenect_opt = app.add_option("--freenect", freenect_index,
                                      "a Kinect for Xbox 360 through libfreenect (device index, default 0); bodies from the depth tracker")
                           ->expected(0, 1)
                           ->check(core::whole_in(0, 63))
                           ->excludes(openni_opt);
  auto* tracker_opt = app.add_option("--tracker", tracker_name,
                                     "a sensor's bodies: nite (NiTE2's user tracker), depth (the engine's depth tracker), "
                                     "auto (NiTE2 when installed, else depth)")
                          ->check(CLI::IsMember({"nite", "depth", "auto"}));
  auto* replay_opt = app.add_option("--depth-replay", depth_replay,
                                    "a clip drawn as a Kinect's depth and tracked by the depth tracker (" + assets::motion_formats_text() +
                                        "); also written as a fakenect recording into OUT/depth_replay")
                         ->excludes(openni_opt)
                         ->excludes(freenect_opt);
  app.add_option("--depth-model", depth_model, "the depth tracker's body-part forest (default: assets/bodytrack/body_parts.forest)");
  app.add_option("--character", character_path, "glTF character")->check(engine::core::non_empty_path());
  app.add_flag("--headless", headless, "render offscreen: PNG frames, mp4, contact sheet, results.json");
  app.add_option("--out", out_dir, "output folder, made if missing (relative to the working directory)")->capture_default_str()->check(engine::core::non_empty_path());
  app.add_option("--width", width, "image width")->check(core::whole_in(64, 8192));
  app.add_option("--height", height, "image height")->check(core::whole_in(64, 8192));
  app.add_option("--frames", max_frames, "stop after this many frames (0: when the inputs end / the window closes)")
      ->check(core::whole_in(0, 100000000));
  app.add_flag("--validation", validation, "Vulkan validation layer");
  app.add_option("--png-every", png_every, "headless: write every Nth frame as PNG (the mp4 gets every frame)")
      ->check(core::whole_in(1, 100000000));
  if (auto rc = engine::core::cli_parse(app, "kinect_retrieval", argc, argv)) return *rc;
  const bool use_openni = openni_opt->count() > 0, use_freenect = freenect_opt->count() > 0, use_replay = replay_opt->count() > 0;
  const bool use_sensor = use_openni || use_freenect || use_replay;
  auto die = [](const std::string& msg) {
    std::fprintf(stderr, "kinect_retrieval: error: %s\n", msg.c_str());
    return 1;
  };
  if (use_sensor && (!streams.empty() || !simulate.empty()))  // a sensor runs alone: the recordings would be dropped unsaid
    return die(fmt::format("{} and {}: a sensor runs alone; give the recordings in another run",
                           !streams.empty() && !simulate.empty() ? "--stream, --simulate" : !streams.empty() ? "--stream" : "--simulate",
                           use_openni ? "--openni" : use_freenect ? "--freenect" : "--depth-replay"));
  const auto tracking = input::body_tracking_parse(tracker_name).value_or(input::BodyTracking::automatic);
  if (tracker_opt->count() > 0 && !use_sensor)
    return die("--tracker chooses how a sensor's bodies are tracked: use it with --openni, --freenect or --depth-replay");
  if (!depth_model.empty() && !use_sensor)
    return die("--depth-model is the depth tracker's model for a sensor's bodies: use it with --openni, --freenect or --depth-replay");
  if (!depth_model.empty()) {
    // a model the user names must be one: read it now (not a warning and a run without bodies)
    if (auto forest = bodytrack::forest_load(depth_model); !forest) return die("--depth-model: " + forest.error().message);
  }
  if ((use_freenect || use_replay) && tracking == input::BodyTracking::nite)
    return die("--tracker nite: NiTE2 runs on OpenNI2 devices only; a Kinect through libfreenect and a depth replay use the depth tracker");
  // the renderer reads no environment: ENGINE_VK_VALIDATION=1 and ENGINE_VK_DEVICE are honoured here
  const auto vk = render::renderer_desc_from_environment(validation);
  std::error_code ec;
  if (auto st = core::output_folder_make(out_dir, "--out"); !st) return die(st.error().message);

  // nothing this run writes into --out may replace one of its inputs (a recording named
  // results.json, say, in that folder)
  {
    std::vector<std::filesystem::path> inputs{index_path, character_path, simulate, depth_model, depth_replay};
    if (use_openni) inputs.emplace_back(openni_uri);
    for (const auto& s : streams) inputs.emplace_back(s);
    std::vector<std::string_view> written{"frame_*.png", "*.mp4", "results.json", "contact_sheet.png", "depth_replay/*"};
    if (index_path.empty()) written.push_back("embedded.idx"), written.push_back("embedded_tracked.idx"), written.push_back("library_*.idx");
    if (auto st = core::refuse_inputs_among_outputs(out_dir, inputs, written); !st) return die(st.error().message);
  }

  // the inputs, played in turn: a simulated performance and streams, or a sensor (opened before
  // the index is built, so that a missing device or a bad recording costs no indexing)
  if (streams.empty() && simulate.empty() && !use_sensor) {
    auto found = assets::body_stream_files(core::assets_dir() / "motion" / "streams");
    if (!found) return die(found.error().message);
    streams.assign(found->begin(), found->end());
  }
  std::sort(streams.begin(), streams.end());
  input::BodyPlaylist inputs;
  bool depth_tracked = false;  // the sensor's bodies come from the engine's depth tracker
  if (use_sensor) {
    // a sensor alone: its bodies from NiTE2 or the depth tracker (--tracker)
    const auto make_tracker = scene::depth_tracker_factory(depth_model);
    std::unique_ptr<input::BodySource> sensor;
    std::string label;  // a depth replay's action, for the results' "expected"
    if (use_replay) {
      auto track = make_tracker();
      if (!track) return die(track.error().message);
      auto frames = kinect_retrieval::depth_replay_render(depth_replay, character_path, vk);
      if (!frames) return die(frames.error().message);
      const auto recording = std::filesystem::path(out_dir) / "depth_replay";
      if (auto s = input::fakenect_write(recording, *frames); !s) return die(s.error().message);
      std::printf("kinect_retrieval: %zu depth frames of %s, also a fakenect recording in %s\n", frames->size(), depth_replay.c_str(),
                  recording.c_str());
      auto rows = assets::labels_for_file(depth_replay);
      if (!rows) return die(rows.error().message);
      for (const auto& row : *rows) label = row.label;
      sensor = std::make_unique<input::TrackedBodySource>(
          std::make_unique<input::RecordedDepthSource>(std::move(*frames), "rendered depth of " + depth_replay), std::move(*track));
    } else if (use_freenect) {
      auto track = make_tracker();  // before the Kinect: without the model there is nothing to run
      if (!track) return die(track.error().message);
      input::FreenectOptions options;
      options.device_index = freenect_index;
      auto kinect = input::FreenectSource::open(options);
      if (!kinect) return die(kinect.error().message);
      sensor = std::make_unique<input::TrackedBodySource>(std::move(*kinect), std::move(*track));
    } else {
      auto openni = input::openni_body_source(openni_uri, tracking, make_tracker);
      if (!openni) return die(openni.error().message);
      sensor = std::move(*openni);
    }
    std::printf("kinect_retrieval: sensor %s%s\n", sensor->describe().c_str(), sensor_bodies(*sensor).c_str());
    depth_tracked = dynamic_cast<const input::TrackedBodySource*>(sensor.get()) != nullptr;
    anim::BodyStream none;
    none.frames.resize(1);  // a sensor has no file: one empty frame stands for its stream
    if (!label.empty()) none.set_meta("label", label);
    inputs.entries.push_back({sensor->describe(), std::move(none), std::move(sensor)});
  } else {
    auto loaded_inputs = scene::playlist_load(streams, simulate);
    if (!loaded_inputs) return die(loaded_inputs.error().message);
    inputs = std::move(*loaded_inputs);
  }
  if (inputs.entries.empty()) return die("no input streams");
  // the character before the index, whose first build takes a while: a character it cannot play
  // clips on is refused first
  auto rig = scene::rig_load(character_path);
  if (!rig) return die(rig.error().message);
  // the index (the library, indexed into the output folder on first use: embedded*.idx for the
  // embedded library, library_<hash of its path>*.idx for another)
  core::Result<ms::MotionIndex> loaded_index = core::fail(core::ErrorCode::not_found, "no index");
  const std::filesystem::path library = library_dir.empty() ? core::assets_dir() / "motion" / "clips" : std::filesystem::path(library_dir);
  const std::string library_name = library_dir.empty() ? "the embedded library" : "the library " + library_dir;
  const std::string cache_stem =
      library_dir.empty() ? "embedded" : fmt::format("library_{:016x}", core::fnv1a64(std::filesystem::weakly_canonical(library, ec).string()));
  if (index_path.empty() && depth_tracked) {
    // the depth tracker's bodies: an index that has seen what the tracker makes of each clip
    index_path = (std::filesystem::path(out_dir) / (cache_stem + "_tracked.idx")).string();
    bool built = false;
    std::string warning;
    loaded_index = kinect_retrieval::tracked_index_load_or_build(
        index_path, library,
        depth_model.empty() ? bodytrack::BodyTracker::default_model_path() : std::filesystem::path(depth_model), vk,
        [&](const std::string& why) {
          std::printf("kinect_retrieval: indexing %s with its clips as the depth tracker follows them (%s; about 2 minutes, once per --out)\n",
                      library_name.c_str(), why.c_str());
          std::fflush(stdout);
        },
        &built, &warning);
    if (!warning.empty()) std::fprintf(stderr, "kinect_retrieval: warning: %s\n", warning.c_str());
    if (loaded_index && built) std::printf("indexed %s and its tracked copies into %s\n", library_name.c_str(), index_path.c_str());
  } else if (index_path.empty()) {
    index_path = (std::filesystem::path(out_dir) / (cache_stem + ".idx")).string();
    bool built = false;
    std::string warning;
    loaded_index = ms::index_load_or_build(index_path, library, &built, &warning);
    if (!warning.empty()) std::fprintf(stderr, "kinect_retrieval: warning: %s\n", warning.c_str());
    if (loaded_index && built) std::printf("indexed %s into %s\n", library_name.c_str(), index_path.c_str());
  } else {
    loaded_index = ms::index_load(index_path);
  }
  if (!loaded_index) return die(loaded_index.error().message);
  auto index = std::make_shared<const ms::MotionIndex>(std::move(*loaded_index));
  if (inputs.entries.empty()) return die("no input streams");

  // the world: body input, the search module, the scene, the demo
  ecs::Registry world;
  ecs::Schedule schedule;
  if (auto s = ms::install(world, schedule, ms::ModuleConfig{index, {}}); !s) return die(s.error().message);
  if (auto s = scene::install(world, schedule); !s) return die(s.error().message);
  // headless, every frame goes to ffmpeg through a pipe (raw RGBA), when ffmpeg is there
  auto screen = scene::program_screen_open(
      world, {.screen = {"kinect_retrieval", width, height, headless, vk.validation, true, vk.device_name},
              .out = out_dir, .png_every = png_every});
  if (!screen) return die(screen.error().message);
  headless = (*screen)->headless();
  kinect_retrieval::Demo demo;
  demo.index = index;
  demo.sensor = use_sensor;
  demo.max_frames = max_frames;
  demo.performer = world.create();
  demo.character = world.create();
  demo.camera = world.create();
  world.emplace<scene::Drawable>(demo.character).rig = scene::rig_add(world, std::move(*rig));
  world.emplace<scene::FollowCamera>(demo.camera).targets = {demo.character};
  world.emplace<scene::Floor>(demo.camera).camera = demo.camera;
  auto& overlay = world.emplace<scene::SkeletonOverlay>(demo.performer);  // the performer beside the character
  overlay.body = demo.performer;
  overlay.camera = demo.camera;
  world.emplace<input::BodyPlaylist>(demo.performer, std::move(inputs));
  // one capture window for the whole run: the module cuts a window at a performer switch
  ms::CaptureWindow window;
  window.trigger = headless ? ms::Trigger::timer : ms::Trigger::request;
  window.last_close_s = 0.0;
  world.emplace<ms::CaptureWindow>(demo.performer, std::move(window));
  const ecs::Entity performer = demo.performer;
  if (auto s = kinect_retrieval::demo_install(world, schedule, std::move(demo)); !s) return die(s.error().message);
  std::printf("kinect_retrieval: %zu clips indexed, %zu input streams, character %s, %s on %s\n", index->clips.size(),
              world.get<input::BodyPlaylist>(performer).entries.size(), character_path.c_str(), headless ? "headless" : "windowed",
              (*screen)->renderer->device_name().c_str());
  input::body_playlist_start(world, performer, 0.0);

  auto stats = scene::run(world, schedule, {max_frames});
  if (!stats) return die(stats.error().message);
  const auto& done = world.ctx().get<kinect_retrieval::Demo>();
  if (headless) {
    if (auto s = kinect_retrieval::results_save(done, std::filesystem::path(out_dir) / "results.json"); !s) return die(s.error().message);
    auto sheet = kinect_retrieval::contact_sheet_save(world, std::filesystem::path(out_dir) / "contact_sheet.png", (*screen)->renderer_desc);
    if (!sheet) return die(sheet.error().message);
    if (*sheet) std::printf("wrote %s/contact_sheet.png\n", out_dir.c_str());
    else std::printf("kinect_retrieval: no contact sheet: no capture window closed on a body, so nothing was retrieved\n");
  }
  int correct = 0, labelled = 0;
  for (const auto& rec : done.records)
    if (!rec.expected.empty() && !rec.results.empty()) ++labelled, correct += rec.results[0]["label"] == rec.expected;
  const std::string switch_ms = !done.latencies.empty() ? fmt::format("{:.2f} ms", median(done.latencies))
                                : done.records.empty()   ? std::string("n/a (no query)")
                                                         : std::string("n/a (the run ended before a retrieved clip started)");
  std::printf("kinect_retrieval: %s, %s (%d of %d labelled ones retrieved their action), frame median %.2f ms "
              "(input, capture, search, animation, render, readback), window close -> first frame of the new clip median %s\n",
              core::counted(std::size_t(std::max(0, stats->frames)), "frame").c_str(), core::counted(done.records.size(), "query", "queries").c_str(),
              correct, labelled, median(stats->frame_ms), switch_ms.c_str());
  if (headless) std::printf("wrote %s/results.json\n", out_dir.c_str());
  auto video = scene::program_screen_close(world);
  if (!video) return die(video.error().message);
  if (!video->empty()) std::printf("wrote %s\n", video->c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return engine::core::guarded_main("kinect_retrieval", [&] { return run(argc, argv); });
}
