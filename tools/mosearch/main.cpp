// mosearch: the motion-search command-line tool. Subcommands so far:
//   inspect FILE [--json]                      joints, frames, rate, duration, height, 15-joint mapping
//   convert FILE --out STREAM.csv [--format]   any motion or Kinect dataset file to a body stream
//   simulate FILE --out STREAM.csv [--seed N]  the Kinect v1 + NiTE simulator
// Exit 0 on success; otherwise one line "mosearch: error: ..." and exit 1 (2 for usage errors).

#include <engine/anim/body_map.hpp>
#include <engine/anim/kinect_sim.hpp>
#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/kinect_datasets.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/core/log.hpp>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <optional>

namespace {

using engine::core::Error;

int fail(const Error& e) {
  std::fprintf(stderr, "mosearch: error: %s\n", e.message.c_str());
  return 1;
}

struct MotionArgs {
  std::string file;
  std::string format = "auto";
  std::string map_file;
  double metres_per_unit = 0.0;
  double fps = 0.0;
  int skip = -1;
  std::string character;
};

void add_motion_options(CLI::App* cmd, MotionArgs& a, bool with_format) {
  cmd->add_option("FILE", a.file, "motion or dataset file")->required();
  if (with_format)
    cmd->add_option("--format", a.format, "auto|bvh|gltf|deepmimic|utkinect|msr3d|msrc12")
        ->check(CLI::IsMember({"auto", "bvh", "gltf", "deepmimic", "utkinect", "msr3d", "msrc12"}));
  cmd->add_option("--map", a.map_file, "body map file (lines 'left_hand = MyWrist')");
  cmd->add_option("--units", a.metres_per_unit, "BVH metres per file unit (default: detected)");
  cmd->add_option("--fps", a.fps, "override the file's frame rate (BVH)");
  cmd->add_option("--skip-frames", a.skip, "BVH leading frames to skip (-1: detect)");
  cmd->add_option("--character", a.character, "DeepMimic character file");
}

engine::core::Result<std::vector<engine::anim::Clip>> load_motion(const MotionArgs& a) {
  engine::assets::MotionLoadOptions o;
  if (a.metres_per_unit > 0) o.bvh.metres_per_unit = a.metres_per_unit;
  if (a.fps > 0) o.bvh.fps = a.fps;
  o.bvh.skip_leading_frames = a.skip;
  o.deepmimic.character = a.character;
  if (a.format == "bvh") o.format = engine::assets::MotionFormat::bvh;
  if (a.format == "gltf") o.format = engine::assets::MotionFormat::gltf;
  if (a.format == "deepmimic") o.format = engine::assets::MotionFormat::deepmimic;
  return engine::assets::motion_load(a.file, o);
}

engine::core::Result<engine::anim::BodyMapping> mapping_for(const engine::anim::Skeleton& s, const MotionArgs& a) {
  if (!a.map_file.empty()) return engine::anim::body_map_load(a.map_file, s);
  return engine::anim::body_map_auto(s);
}

int cmd_inspect(const MotionArgs& a, bool json) {
  auto clips = load_motion(a);
  if (!clips) return fail(clips.error());
  nlohmann::json out;
  out["file"] = a.file;
  out["clips"] = nlohmann::json::array();
  for (const auto& clip : *clips) {
    nlohmann::json c;
    c["name"] = clip.name;
    c["joints"] = clip.skeleton.names();
    c["frames"] = clip.frames();
    c["fps"] = clip.fps;
    c["duration_s"] = clip.duration_s();
    auto m = mapping_for(clip.skeleton, a);
    if (m) {
      c["standing_height_m"] = engine::anim::body_standing_height(clip.skeleton, *m);
      nlohmann::json mj;
      for (std::size_t b = 0; b < engine::anim::kBodyJoints; ++b)
        mj[std::string(engine::anim::body_joint_name(b))] = clip.skeleton.name(std::size_t(m->sources[b].joint));
      c["mapping"] = mj;
    } else {
      c["mapping_error"] = m.error().message;
    }
    out["clips"].push_back(c);
  }
  if (json) {
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%s\n", a.file.c_str());
  for (const auto& c : out["clips"]) {
    std::printf("  clip %s: %zu joints, %zu frames at %.3f fps, %.3f s\n", c["name"].get<std::string>().c_str(),
                c["joints"].size(), c["frames"].get<std::size_t>(), c["fps"].get<double>(), c["duration_s"].get<double>());
    if (c.contains("standing_height_m")) {
      std::printf("  standing height %.3f m\n  15-joint mapping:\n", c["standing_height_m"].get<double>());
      for (std::size_t b = 0; b < engine::anim::kBodyJoints; ++b) {
        std::string n(engine::anim::body_joint_name(b));
        std::printf("    %-15s <- %s\n", n.c_str(), c["mapping"][n].get<std::string>().c_str());
      }
    } else {
      std::printf("  mapping: %s\n", c["mapping_error"].get<std::string>().c_str());
    }
  }
  return 0;
}

int save(const std::string& out, const engine::anim::BodyStream& s) {
  auto st = engine::assets::body_stream_save(out, s);
  if (!st) return fail(st.error());
  std::printf("wrote %s: %zu frames, %.2f s\n", out.c_str(), s.frames.size(), s.duration_s());
  return 0;
}

int cmd_convert(const MotionArgs& a, const std::string& out) {
  using engine::assets::KinectDataset;
  std::optional<KinectDataset> ds;
  if (a.format == "utkinect") ds = KinectDataset::utkinect;
  else if (a.format == "msr3d") ds = KinectDataset::msr3d;
  else if (a.format == "msrc12") ds = KinectDataset::msrc12;
  else if (a.format == "auto") ds = engine::assets::kinect_dataset_detect(a.file);
  if (ds) {
    auto s = *ds == KinectDataset::utkinect ? engine::assets::utkinect_load(a.file)
             : *ds == KinectDataset::msr3d  ? engine::assets::msr3d_load(a.file)
                                            : engine::assets::msrc12_load(a.file);
    if (!s) return fail(s.error());
    return save(out, *s);
  }
  auto clips = load_motion(a);
  if (!clips) return fail(clips.error());
  const auto& clip = clips->front();
  auto m = mapping_for(clip.skeleton, a);
  if (!m) return fail(Error{m.error().code, a.file + ": " + m.error().message});
  auto s = engine::anim::clip_to_body_stream(clip, *m);
  s.set_meta("file", a.file);
  return save(out, s);
}

int cmd_simulate(const MotionArgs& a, const std::string& out, const engine::anim::KinectSimOptions& o) {
  auto clips = load_motion(a);
  if (!clips) return fail(clips.error());
  const auto& clip = clips->front();
  auto m = mapping_for(clip.skeleton, a);
  if (!m) return fail(Error{m.error().code, a.file + ": " + m.error().message});
  auto s = engine::anim::kinect_simulate(clip, *m, o);
  s.set_meta("file", a.file);
  return save(out, s);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mosearch: find motion-capture clips by performing a motion"};
  app.require_subcommand(1);
  MotionArgs inspect_args, convert_args, sim_args;
  bool json = false;
  std::string convert_out, sim_out;
  engine::anim::KinectSimOptions sim;

  auto* inspect = app.add_subcommand("inspect", "joints, frames, frame rate, duration, standing height, 15-joint mapping");
  add_motion_options(inspect, inspect_args, true);
  inspect->add_flag("--json", json, "machine-readable output");

  auto* convert = app.add_subcommand("convert", "any motion or Kinect dataset file to a body stream CSV");
  add_motion_options(convert, convert_args, true);
  convert->add_option("--out", convert_out, "output body stream CSV")->required();

  auto* simulate = app.add_subcommand("simulate", "what a Kinect v1 + NiTE would have recorded of a clip");
  add_motion_options(simulate, sim_args, false);
  simulate->add_option("--out", sim_out, "output body stream CSV")->required();
  simulate->add_option("--seed", sim.seed, "random seed (same seed, same stream)");
  simulate->add_option("--distance", sim.distance_m, "sensor distance, metres");
  simulate->add_option("--yaw", sim.yaw_deg, "performer's facing away from the sensor, degrees");
  simulate->add_option("--noise", sim.noise_m, "positional noise std at the trunk, metres");
  simulate->add_option("--dropout-rate", sim.dropout_rate_hz, "per-joint dropout starts per second");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (*inspect) return cmd_inspect(inspect_args, json);
  if (*convert) return cmd_convert(convert_args, convert_out);
  if (*simulate) return cmd_simulate(sim_args, sim_out, sim);
  return 2;
}
