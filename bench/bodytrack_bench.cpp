// Depth body tracker speed: one 320x240 depth frame (a held-out performer on the default
// character, drawn on lavapipe with the sensor artefacts) through BodyTracker::track on one core:
// segmentation, the part forest on every 2nd pixel, mean shift, smoothing. The aim is 30
// frames per second or more. Timing: varies with the machine.
//
//   build/bin/bench_bodytrack
#include <engine/assets/motion_import.hpp>
#include <engine/bodytrack/tracker.hpp>
#include <engine/core/fs.hpp>
#include <engine/scene/depth_render.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

using namespace engine;

namespace {

std::vector<bodytrack::DepthFrame> g_frames;
std::unique_ptr<bodytrack::BodyTracker> g_tracker;

bool setup() {
  auto tracker = bodytrack::BodyTracker::load(bodytrack::BodyTracker::default_model_path());
  if (!tracker) return std::fprintf(stderr, "bench_bodytrack: %s\n", tracker.error().to_string().c_str()), false;
  g_tracker = std::make_unique<bodytrack::BodyTracker>(std::move(*tracker));
  auto dr = scene::DepthRenderer::create(bodytrack::DepthIntrinsics::kinect_v1(320, 240));
  auto rig = scene::rig_load(core::assets_dir() / "characters/humanoid.glb");
  if (!dr || !rig) return std::fprintf(stderr, "bench_bodytrack: no renderer or character\n"), false;
  auto model = (*dr)->add_rig(*rig);
  auto clip = scene::rig_clip(*rig, "kick", [] () -> core::Result<anim::Clip> {
    ENGINE_TRY(clips, assets::motion_load(core::assets_dir() / "motion/clips/p4_kick.bvh"));
    return clips.front();
  });
  if (!model || !clip) return std::fprintf(stderr, "bench_bodytrack: no clip\n"), false;
  for (std::size_t f = 0; f < (*clip)->frames(); f += 3) {
    scene::Drawable d;
    d.posed = true;
    d.pose = (*clip)->pose(f);
    auto torso = scene::drawable_body(*rig, d)[std::size_t(anim::BodyJoint::torso)];
    scene::SensorPlacement p{glm::vec3(torso.x, 0.9f, torso.z + 2.5f), torso};
    auto shot = (*dr)->render(*model, *rig, d, p);
    if (!shot) return false;
    shot->depth.time_s = double(f) / (*clip)->fps;
    bodytrack::depth_sensor_artifacts(shot->depth, f);
    g_frames.push_back(std::move(shot->depth));
  }
  return !g_frames.empty();
}

void BM_TrackFrame(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    auto body = g_tracker->track(g_frames[i++ % g_frames.size()]);
    benchmark::DoNotOptimize(body);
  }
  state.counters["frames_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrackFrame)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  if (!setup()) return 1;
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
