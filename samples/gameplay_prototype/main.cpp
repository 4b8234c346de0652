// gameplay_prototype: a small scene made only of the engine's components and systems and the
// motion-search module's install. A performer's body (recorded streams played in turn, a
// simulated performance or an OpenNI2 sensor) drives one character live, its tracked skeleton
// retargeted every frame; each closed capture window makes the other character play the clip
// the search retrieved. docs/SCENES.md builds it step by step.
//
//   gameplay_prototype [--stream FILE]... [--simulate CLIP] [--openni [URI]] [--index FILE]
//                      [--live-character FILE.glb] [--clip-character FILE.glb] [--headless --out DIR]
//                      [--frames N] [--width W --height H] [--png-every N] [--validation]
// Headless: PNG frames, gameplay_prototype.mp4 (with ffmpeg) and trace.json (both characters'
// bodies, clips and body frames, frame by frame). Windowed: until the window closes (Esc).

#include <engine/assets/input_formats.hpp>
#include <engine/core/cli_checks.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/log.hpp>
#include <engine/core/main_guard.hpp>
#include <engine/input/body_input.hpp>
#include <engine/scene/scene.hpp>
#include <motion_search/module.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>

using namespace engine;
namespace ms = motion_search;

namespace {

int run(int argc, char** argv) {
  CLI::App app{"gameplay_prototype: your body drives one character, the motions you perform make another play them"};
  const auto humanoids = core::shared_data_dir(core::assets_dir() / ".." / ".." / "shared" / "data") / "gltf_humanoids";
  std::string index_path, out_dir = "gameplay_out", simulate, openni_uri;
  std::string live_path = (core::assets_dir() / "characters" / "humanoid.glb").string();
  std::string clip_path = (humanoids / "RobotExpressive" / "RobotExpressive.glb").string();
  const auto streams_dir = core::assets_dir() / "motion" / "streams";
  std::vector<std::string> streams = {(streams_dir / "p5_kick.csv").string(), (streams_dir / "p5_wave.csv").string(),
                                      (streams_dir / "p5_bow.csv").string()};
  bool headless = false, validation = false;
  std::uint32_t width = 1280, height = 720;
  int frames = 0, png_every = 5;
  app.add_option("--stream", streams, "body stream CSV or Kinect dataset skeleton file of the performer (repeatable: played in turn)")->capture_default_str();
  app.add_option("--simulate", simulate, "a motion clip performed through the Kinect simulator (" + assets::motion_formats_text() + ")");
  auto* openni = app.add_option("--openni", openni_uri, "an OpenNI2 device URI or .oni file ('' = any device)")->expected(0, 1);
  app.add_option("--index", index_path, "motion index (default: the embedded library, indexed into the output folder)")->check(engine::core::non_empty_path());
  app.add_option("--live-character", live_path, "glTF character the performer drives")->check(engine::core::non_empty_path());
  app.add_option("--clip-character", clip_path, "glTF character that plays the retrieved clips")->check(engine::core::non_empty_path());
  app.add_flag("--headless", headless, "render offscreen: PNG frames, mp4, trace.json");
  app.add_option("--out", out_dir, "output folder")->check(engine::core::non_empty_path());
  app.add_option("--frames", frames, "stop after this many frames (0: when the inputs end)")->check(core::whole_in(0, 100000000));
  app.add_option("--width", width, "image width")->check(core::whole_in(64, 8192));
  app.add_option("--height", height, "image height")->check(core::whole_in(64, 8192));
  app.add_option("--png-every", png_every, "headless: every Nth frame as PNG")->check(core::whole_in(1, 100000000));
  app.add_flag("--validation", validation, "Vulkan validation layer");
  if (auto rc = engine::core::cli_parse(app, "gameplay_prototype", argc, argv)) return *rc;
  auto die = [](const std::string& msg) { return std::fprintf(stderr, "gameplay_prototype: error: %s\n", msg.c_str()), 1; };
  std::error_code ec;
  if (auto st = core::output_folder_make(out_dir, "--out"); !st) return die(st.error().message);
  {
    // nothing written into --out may replace an input kept there
    std::vector<std::filesystem::path> inputs{index_path, live_path, clip_path, simulate};
    if (openni->count()) inputs.emplace_back(openni_uri);
    for (const auto& s : streams) inputs.emplace_back(s);
    std::vector<std::string_view> written{"frame_*.png", "*.mp4", "trace.json"};
    if (index_path.empty()) written.push_back("embedded.idx");
    if (auto st = core::refuse_inputs_among_outputs(out_dir, inputs, written); !st) return die(st.error().message);
  }
  if (!simulate.empty() && app.count("--stream") == 0) streams.clear();
  auto inputs = scene::playlist_load(streams, simulate, openni->count() ? &openni_uri : nullptr);
  if (!inputs) return die(inputs.error().message);
  if (app.count("--clip-character") == 0 && !std::filesystem::exists(clip_path, ec)) {
    std::printf("gameplay_prototype: no %s (the glTF humanoids of ../shared/data): the second character is the default one\n", clip_path.c_str());
    clip_path = live_path;
  }
  auto index = index_path.empty() ? ms::index_load_or_build(std::filesystem::path(out_dir) / "embedded.idx", core::assets_dir() / "motion" / "clips")
                                  : ms::index_load(index_path);
  if (!index) return die(index.error().message);
  auto shared_index = std::make_shared<const ms::MotionIndex>(std::move(*index));
  auto live_rig = scene::rig_load(live_path);
  auto clip_rig = scene::rig_load(clip_path);
  if (!live_rig || !clip_rig) return die((live_rig ? clip_rig : live_rig).error().message);

  // the world: the engine's body input, the search module, the scene
  ecs::Registry world;
  ecs::Schedule schedule;
  if (auto s = ms::install(world, schedule, ms::ModuleConfig{shared_index, {}}); !s) return die(s.error().message);
  if (auto s = scene::install(world, schedule); !s) return die(s.error().message);
  // the renderer reads no environment: ENGINE_VK_VALIDATION=1 and ENGINE_VK_DEVICE are honoured here
  const auto vk = render::renderer_desc_from_environment(validation);
  auto screen = scene::program_screen_open(
      world, {.screen = {"gameplay_prototype", width, height, headless, vk.validation, false, vk.device_name},
              .out = out_dir, .png_every = png_every});
  if (!screen) return die(screen.error().message);

  // the entities: a performer, a puppet, an actor, a camera over both and a floor
  auto performer = world.create(), puppet = world.create(), actor = world.create(), camera = world.create();
  world.emplace<input::BodyPlaylist>(performer, std::move(*inputs));
  world.emplace<ms::CaptureWindow>(performer).trigger = ms::Trigger::timer;
  const scene::RigId live_id = scene::rig_add(world, std::move(*live_rig));
  const scene::RigId clip_id = clip_path == live_path ? live_id : scene::rig_add(world, std::move(*clip_rig));
  auto character = [&](ecs::Entity e, scene::RigId rig, float x, const char* name) -> scene::Drawable& {
    const float h = scene::rig_height(scene::rig_get(world, rig));  // side by side, each 1.75 m tall
    world.emplace<scene::MotionTrace>(e).name = name;
    auto& d = world.emplace<scene::Drawable>(e);
    d.rig = rig;
    d.transform = glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(x, 0.0f, 0.0f)), glm::vec3(h > 0.0f ? 1.75f / h : 1.0f));
    return d;
  };
  character(puppet, live_id, -0.8f, "live");
  world.emplace<scene::BodyPuppet>(puppet).body = performer;
  if (clip_id == live_id) character(actor, clip_id, 0.8f, "clip").options.tint = glm::vec4(0.55f, 0.75f, 1.0f, 1.0f);
  else character(actor, clip_id, 0.8f, "clip");
  auto& view = world.emplace<scene::FollowCamera>(camera);
  view.targets = {puppet, actor};
  view.margin = glm::vec2(0.7f, 0.5f);
  world.emplace<scene::Floor>(camera).camera = camera;

  // gameplay: each retrieval event starts its top clip on the actor; the playlist moves on; the
  // run ends when the inputs have ended and the last window has closed
  std::size_t plays = 0;
  auto play_retrieved = [&](ecs::Registry& reg, const core::FrameTime&) {
    reg.events<ms::RetrievalEvent>().drain([&](ms::RetrievalEvent& ev) {
      if (ev.error || ev.result.ranking.empty()) return core::log_warn("no clip to play: {}", ev.error ? ev.error->message : "empty ranking");
      const auto& top = ev.result.ranking[0];
      std::printf("t=%6.2fs window closed -> the actor plays %s (%s, score %.3f)\n", ev.time_s, ev.clip_names[0].c_str(), ev.labels[0].c_str(), top.score);
      if (auto s = scene::play_clip(reg, actor, ev.clip_names[0], top.offset_s, ms::index_clip_loader(shared_index, top.clip)); !s)
        return core::log_warn("cannot play {}: {}", ev.clip_names[0], s.error().message);
      ++plays;
    });
  };
  auto end_of_inputs = [&](ecs::Registry& reg, const core::FrameTime&) {
    if (reg.get<input::BodyPlaylist>(performer).done() && !reg.get<ms::CaptureWindow>(performer).capturing)
      reg.ctx().get<scene::RunControl>().stop = true;
  };
  for (auto s : {schedule.add_system("update", "gameplay.play_retrieved", play_retrieved),
                 schedule.add_system("update", "gameplay.playlist", input::update_body_playlists),
                 schedule.add_system("update", "gameplay.end", end_of_inputs)})
    if (!s) return die(s.error().message);
  input::body_playlist_start(world, performer, 0.0);

  auto stats = scene::run(world, schedule, {frames});
  if (!stats) return die(stats.error().message);
  if ((*screen)->headless())
    if (auto s = scene::motion_traces_save(world, std::filesystem::path(out_dir) / "trace.json"); !s) return die(s.error().message);
  std::printf("gameplay_prototype: %d frames, %zu clips played, %s on %s\n", stats->frames, plays, (*screen)->headless() ? "headless" : "windowed",
              (*screen)->renderer->device_name().c_str());
  if (auto closed = scene::program_screen_close(world); !closed) return die(closed.error().message);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return engine::core::guarded_main("gameplay_prototype", [&] { return run(argc, argv); });
}
