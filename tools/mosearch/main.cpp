// mosearch: the motion-search command-line tool.
//   inspect FILE [--json]                      joints, frames, rate, duration, height, 15-joint mapping
//   convert FILE --out STREAM.csv [--format]   any motion or Kinect dataset file to a body stream
//   simulate FILE --out STREAM.csv [--seed N]  the Kinect v1 + NiTE simulator
//   index FILE_OR_DIR... --out INDEX           build the motion index (weighted random forest)
//   query --index INDEX STREAM... [--json]     rank clips for a window of each body stream or Kinect dataset file
//   eval FILE_OR_DIR...                        leave-one-subject-out accuracy against peers
//   features --index INDEX --out CSV           the window feature matrix, for peers
// Exit 0 on success; otherwise one line "mosearch: error: ..." and exit 1 (2 for usage errors).

#include <engine/anim/body_map.hpp>
#include <engine/anim/kinect_sim.hpp>
#include <engine/anim/retarget.hpp>
#include <engine/assets/bvh.hpp>
#include <engine/assets/body_stream_io.hpp>
#include <engine/assets/input_formats.hpp>
#include <engine/assets/kinect_datasets.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/core/cli_checks.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/text.hpp>
#include <engine/core/log.hpp>
#include <engine/core/main_guard.hpp>
#include <engine/core/time.hpp>
#include <motion_search/eval.hpp>
#include <motion_search/eval_real.hpp>
#include <motion_search/motion_index.hpp>
#include <motion_search/options_text.hpp>
#include <motion_search/result_json.hpp>
#include <motion_search/retriever.hpp>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>

namespace {

using engine::core::Error;

int fail(const Error& e) {
  std::fprintf(stderr, "mosearch: error: %s\n", e.message.c_str());
  return 1;
}

// Refuses an output that is one of the inputs (same inode, through links): writing would destroy it.
bool output_over_input(const std::string& out, std::vector<std::filesystem::path> inputs, int& status) {
  if (auto st = engine::core::refuse_output_over_input(out, inputs, "--out"); !st) {
    status = fail(st.error());
    return true;
  }
  return false;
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
    cmd->add_option("--format", a.format, fmt::format("{} (auto: from the file)", fmt::join(engine::assets::input_format_names(), "|")))
        ->check(CLI::IsMember(engine::assets::input_format_names()));
  cmd->add_option("--map", a.map_file, "body map file (lines 'left_hand = MyWrist')");
  cmd->add_option("--units", a.metres_per_unit, "BVH metres per file unit (default: detected)")
      ->check(engine::core::finite_in(1e-6, 1e3));
  cmd->add_option("--fps", a.fps, "override the file's frame rate (BVH)")->check(engine::core::finite_in(1, 1000));
  cmd->add_option("--skip-frames", a.skip, "BVH leading frames to skip (-1: detect)")->check(engine::core::whole_in(-1, 1000000000));
  cmd->add_option("--character", a.character, "DeepMimic character file")->check(engine::core::non_empty_path());
}

engine::core::Result<std::vector<engine::anim::Clip>> load_motion(const MotionArgs& a) {
  engine::assets::MotionLoadOptions o;
  if (a.metres_per_unit > 0) o.bvh.metres_per_unit = a.metres_per_unit;
  if (a.fps > 0) o.bvh.fps = a.fps;
  o.bvh.skip_leading_frames = a.skip;
  o.deepmimic.character = a.character;
  if (const auto* f = engine::assets::input_format_find(a.format)) o.format = f->motion;
  return engine::assets::motion_load(a.file, o);
}

engine::core::Result<engine::anim::BodyMapping> mapping_for(const engine::anim::Skeleton& s, const MotionArgs& a) {
  if (!a.map_file.empty()) return engine::anim::body_map_load(a.map_file, s);
  return engine::anim::body_map_auto(s);
}

// A recording of tracked bodies (a body stream, or a Kinect dataset's skeleton file): what a query
// of it would find there. Not a clip: it has no skeleton of its own, only the 15 body joints.
int inspect_recording(const MotionArgs& a, const engine::anim::BodyStream& s, bool json) {
  using engine::anim::kBodyJoints;
  nlohmann::json out;
  out["file"] = a.file;
  out["recording"] = true;
  out["frames"] = s.frames.size();
  out["duration_s"] = s.duration_s();
  // the rate is the median step (a recording may hold only tracked frames: UTKinect's gaps)
  std::vector<double> steps;
  for (std::size_t i = 1; i < s.frames.size(); ++i) steps.push_back(s.frames[i].time_s - s.frames[i - 1].time_s);
  double longest_gap = 0;
  for (double d : steps) longest_gap = std::max(longest_gap, d);
  if (!steps.empty()) std::nth_element(steps.begin(), steps.begin() + std::ptrdiff_t(steps.size() / 2), steps.end());
  out["fps"] = steps.empty() || !(steps[steps.size() / 2] > 0) ? 0.0 : 1.0 / steps[steps.size() / 2];
  out["longest_gap_s"] = longest_gap;
  std::size_t with_body = 0;
  std::array<double, kBodyJoints> conf{};
  for (const auto& f : s.frames) {
    bool any = false;
    for (std::size_t j = 0; j < kBodyJoints; ++j) conf[j] += f.confidence[j], any = any || f.confidence[j] > 0;
    with_body += any ? 1 : 0;
  }
  out["frames_with_body"] = with_body;
  nlohmann::json cj;
  for (std::size_t j = 0; j < kBodyJoints; ++j)
    cj[std::string(engine::anim::body_joint_name(j))] = s.frames.empty() ? 0.0 : conf[j] / double(s.frames.size());
  out["mean_joint_confidence"] = cj;
  if (auto scale = motion_search::body_scale_estimate(s.frames)) out["height_m"] = scale->height;
  else out["height_error"] = scale.error().message;
  nlohmann::json meta = nlohmann::json::object();
  for (const auto& [k, v] : s.meta) {
    if (meta.contains(k)) meta[k].push_back(v);
    else meta[k] = nlohmann::json::array({v});
  }
  out["meta"] = meta;
  if (json) {
    std::printf("%s\n", motion_search::json_text(out, 2).c_str());
    return 0;
  }
  std::printf("%s\n  recording of tracked bodies: %zu frames (%zu with a body), %.3f s, %.1f frames/s (median step; longest gap %.3f s)\n",
              a.file.c_str(), s.frames.size(), with_body, s.duration_s(), out["fps"].get<double>(), longest_gap);
  if (out.contains("height_m")) std::printf("  body height %.2f m\n", out["height_m"].get<double>());
  else std::printf("  body height: %s\n", out["height_error"].get<std::string>().c_str());
  std::printf("  mean joint confidence:");
  for (std::size_t j = 0; j < kBodyJoints; ++j) {
    const std::string name(engine::anim::body_joint_name(j));
    std::printf("%s %s %.2f", j ? "," : "", name.c_str(), cj[name].get<double>());
  }
  std::printf("\n");
  for (const auto& [k, v] : s.meta) std::printf("  %s: %s\n", k.c_str(), v.c_str());
  std::printf("  (query it with `mosearch query --index IDX %s`)\n", a.file.c_str());
  return 0;
}

int cmd_inspect(const MotionArgs& a, bool json) {
  // a Kinect dataset's skeleton file, named so or by --format, or a body stream: a recording
  const auto* format = engine::assets::input_format_find(a.format);
  std::optional<engine::assets::KinectDataset> dataset = format ? format->dataset : engine::assets::kinect_dataset_detect(a.file);
  const bool body_stream = !format && engine::assets::extension_lower(a.file) == ".csv";
  if (dataset || body_stream) {
    auto s = dataset ? engine::assets::kinect_dataset_load(a.file, *dataset) : engine::assets::skeleton_recording_load(a.file);
    if (!s) return fail(s.error());
    return inspect_recording(a, *s, json);
  }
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
    std::printf("%s\n", motion_search::json_text(out, 2).c_str());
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

std::vector<std::filesystem::path> motion_inputs(const MotionArgs& a) {
  std::vector<std::filesystem::path> in{a.file};
  if (!a.map_file.empty()) in.emplace_back(a.map_file);
  if (!a.character.empty()) in.emplace_back(a.character);
  return in;
}

int cmd_convert(const MotionArgs& a, const std::string& out) {
  if (int status = 0; output_over_input(out, motion_inputs(a), status)) return status;
  using engine::assets::KinectDataset;
  const auto* format = engine::assets::input_format_find(a.format);
  std::optional<KinectDataset> ds = format ? format->dataset : engine::assets::kinect_dataset_detect(a.file);
  if (ds) {
    auto s = engine::assets::kinect_dataset_load(a.file, *ds);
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
  if (int status = 0; output_over_input(out, motion_inputs(a), status)) return status;
  auto clips = load_motion(a);
  if (!clips) return fail(clips.error());
  const auto& clip = clips->front();
  auto m = mapping_for(clip.skeleton, a);
  if (!m) return fail(Error{m.error().code, a.file + ": " + m.error().message});
  auto s = engine::anim::kinect_simulate(clip, *m, o);
  s.set_meta("file", a.file);
  return save(out, s);
}


// ---- export ----------------------------------------------------------------------------------

struct ExportArgs {
  std::string index, clip, character, out;
  double offset_s = 0.0, length_s = 0.0;
};

int cmd_export(const ExportArgs& a) {
  if (int status = 0; output_over_input(a.out, {a.index, a.character}, status)) return status;
  auto index = motion_search::index_load(a.index);
  if (!index) return fail(index.error());
  const motion_search::IndexClip* ic = nullptr;
  for (const auto& c : index->clips)
    if (c.name == a.clip) ic = &c;
  if (!ic) return fail(engine::core::Error{engine::core::ErrorCode::not_found, a.index + ": no clip named '" + a.clip + "'"});
  if (int status = 0; output_over_input(a.out, {ic->path}, status)) return status;
  auto loaded = motion_search::load_index_clip(*ic);
  if (!loaded) return fail(loaded.error());
  const engine::anim::Clip* src = &*loaded;
  double len = a.length_s > 0 ? a.length_s : src->duration_s() - a.offset_s;
  if (a.offset_s < 0 || a.offset_s >= src->duration_s() || len <= 0)
    return fail(engine::core::Error{engine::core::ErrorCode::invalid_argument,
                                    fmt::format("--offset-s {} / --length-s {} outside the clip ({:.2f} s)", a.offset_s, a.length_s, src->duration_s())});
  auto first = std::size_t(std::lround(a.offset_s * src->fps));
  auto count = std::min(src->frames() - first, std::size_t(std::lround(len * src->fps)) + 1);
  auto piece = engine::anim::clip_slice(*src, first, count);
  auto skeleton = engine::assets::gltf_load_skeleton(a.character);
  if (!skeleton) return fail(skeleton.error());
  auto rt = engine::anim::retarget_prepare(*skeleton);
  if (!rt) return fail(engine::core::Error{rt.error().code, a.character + ": " + rt.error().message});
  auto out = engine::anim::retarget_clip(*rt, piece, {});
  if (!out) return fail(out.error());
  std::filesystem::path op(a.out);
  auto ext = op.extension().string();
  engine::core::Status st;
  if (ext == ".bvh") st = engine::assets::bvh_save(op, *out);
  else if (ext == ".glb") st = engine::assets::gltf_write_with_animation(a.character, *out, ic->name, op);
  else return fail(engine::core::Error{engine::core::ErrorCode::invalid_argument, "--out must end in .glb or .bvh"});
  if (!st) return fail(st.error());
  std::printf("wrote %s: %s (%s) %.2f-%.2f s retargeted onto %s, %zu frames\n", a.out.c_str(), ic->name.c_str(), ic->label.c_str(),
              a.offset_s, a.offset_s + double(count - 1) / src->fps, a.character.c_str(), out->frames());
  return 0;
}

// ---- index / query / eval / features ---------------------------------------------------------------

struct IndexArgs {
  std::vector<std::string> inputs;
  std::vector<std::string> labels;
  double window_s = 2.0;
  int alpha = 5;
  int trees = 64;
  int candidates = 0;
  std::uint64_t seed = 1;
  int threads = 0;
  std::string part_confidence;
  std::string time_confidence;
  std::string layout = "limbs";
  bool no_mirror = false;
  int sensor_copies = -1;  ///< -1: one per sensor model (hand-set + shipped)
  std::string sensor_models = "shipped";
  bool sensor_models_given = false;  ///< --sensor-models named on the command line (not the default)
  bool label_balance = false;
  bool on_the_spot = false;
  std::vector<std::string> sensed;  ///< folders of sensed copies (`bodytrack copies`)
};

// Option values that have their own small syntax, checked while the command line is parsed, so
// that a bad one is a usage error (exit 2, the option named, a pointer to --help) like a bad number.
// CLI11 names the option itself: the parsers' own "OPTION: " prefix is left out.
std::string without_option(const std::string& message, std::string_view option) {
  const std::string prefix = std::string(option) + ": ";
  return message.starts_with(prefix) ? message.substr(prefix.size()) : message;
}
CLI::Validator time_confidence_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        auto r = motion_search::time_confidence_parse(text);
        return r ? std::string() : without_option(r.error().message, "--time-confidence");
      },
      "A-B=W,...");
}
CLI::Validator part_confidence_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::array<float, motion_search::kParts> parts{};
        auto st = motion_search::part_confidence_parse(text, parts);
        return st ? std::string() : without_option(st.error().message, "--part-confidence");
      },
      "PART=W,...");
}
CLI::Validator sensor_models_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::error_code ec;
        if (text == "shipped" || text == "none" || std::filesystem::is_directory(text, ec)) return {};
        return fmt::format("'{}' is not shipped, none or a folder", engine::core::excerpt(text));
      },
      "shipped|none|DIR");
}
std::vector<std::string> part_names() {
  std::vector<std::string> out;
  for (std::size_t p = 0; p < motion_search::kParts; ++p) out.emplace_back(motion_search::part_name(motion_search::Part(p)));
  return out;
}

void add_index_options(CLI::App* cmd, IndexArgs& a, bool inputs_required = true) {
  auto* in = cmd->add_option("FILE_OR_DIR", a.inputs, "motion files or folders: " + engine::assets::motion_formats_text());
  if (inputs_required) in->required();
  cmd->add_option("--labels", a.labels, "labels.csv (columns file,class[,subject]); repeatable (one file each time)")->allow_extra_args(false)->check(engine::core::non_empty_path());
  using engine::core::finite_in, engine::core::whole_in;
  cmd->add_option("--window-s", a.window_s, "capture length T in seconds")->check(finite_in(0.2, 60));
  cmd->add_option("--alpha", a.alpha, "windows per T of clip (eq. 2)")->check(whole_in(1, 100));
  cmd->add_option("--trees", a.trees, "number of trees B")->check(whole_in(1, 4096));
  cmd->add_option("--candidates", a.candidates, "candidate features per node m (0: sqrt of features)")->check(whole_in(0, 100000));
  cmd->add_option("--seed", a.seed, "random seed (windows, bootstrap, candidates)")->check(whole_in(0, INT64_MAX));
  cmd->add_option("--threads", a.threads, "training threads (0: all cores); the forest is the same for any count")
      ->check(whole_in(0, 1024));
  cmd->add_option("--part-confidence", a.part_confidence, "preset part confidence, e.g. left_arm=0.5,head=1")->check(part_confidence_check());
  cmd->add_option("--time-confidence", a.time_confidence, "time-axis confidence inside windows, e.g. 0.5-1.0=0")->check(time_confidence_check());
  cmd->add_option("--layout", a.layout,
                  "features: paper (25 window means over height), motion (+ spread, trend, speed) or limbs (lengths "
                  "over each limb's length, + elbow and knee directions, spread, trend, speed)")
      ->check(CLI::IsMember(motion_search::layout_names()));
  cmd->add_option("--sensed", a.sensed,
                  "a folder of sensed copies of the clips (body streams naming their clip, as `bodytrack copies` writes them): "
                  "each is trained on beside the simulated-sensor copies; repeatable (one folder each time)")
      ->allow_extra_args(false)
      ->check(CLI::ExistingDirectory);
  cmd->add_flag("--on-the-spot", a.on_the_spot, "add on-the-spot copies of clips whose performer travels (walks, runs)");
  cmd->add_flag("--label-balance", a.label_balance, "bootstrap draws every label equally often (default: every clip)");
  cmd->add_flag("--no-mirror", a.no_mirror, "do not add mirrored windows");
  cmd->add_option("--sensor-copies", a.sensor_copies,
                  "simulated-sensor copies of each window to train on (default: one per sensor model)")
      ->check(whole_in(0, 64));
  cmd->add_option("--sensor-models", a.sensor_models,
                  "sensor models the copies cycle through after the hand-set simulator: shipped (assets/sensors), "
                  "none, or a folder of .sensor files")
      ->check(sensor_models_check())
      ->each([&a](const std::string&) { a.sensor_models_given = true; });
}

engine::core::Result<motion_search::IndexSettings> settings_from(const IndexArgs& a) {
  motion_search::IndexSettings s;
  if (a.sensor_models == "shipped") {
    std::string warning;
    s = motion_search::shipped_index_settings(&warning);
    // by default an index without them is still an index (said once); asked for by name, they
    // must be there
    if (!warning.empty() && a.sensor_models_given)
      return engine::core::fail(engine::core::ErrorCode::not_found, "--sensor-models shipped: {}", warning.substr(0, warning.find("; ")));
    if (!warning.empty()) std::fprintf(stderr, "mosearch: warning: %s\n", warning.c_str());
  } else if (a.sensor_models != "none") {
    auto models = motion_search::sensor_models_load(a.sensor_models);
    if (!models)
      return engine::core::fail(models.error().code, "--sensor-models: {}", models.error().message);
    s.sensor_models = std::move(*models);
  }
  const int default_copies = int(1 + s.sensor_models.size());
  s.window_s = a.window_s;
  s.alpha = a.alpha;
  s.forest.trees = a.trees;
  s.forest.candidates = a.candidates;
  s.forest.seed = a.seed;
  s.forest.threads = a.threads;
  s.layout = *motion_search::layout_parse(a.layout);
  s.mirror = !a.no_mirror;
  s.sensor_copies = a.sensor_copies < 0 ? default_copies : a.sensor_copies;
  s.on_the_spot = a.on_the_spot;
  s.balance_labels = a.label_balance;
  if (a.trees < 1) return engine::core::fail(engine::core::ErrorCode::invalid_argument, "--trees must be >= 1");
  if (a.alpha < 1) return engine::core::fail(engine::core::ErrorCode::invalid_argument, "--alpha must be >= 1");
  if (!(a.window_s > 0.1) || !std::isfinite(a.window_s))
    return engine::core::fail(engine::core::ErrorCode::invalid_argument, "--window-s must be a number > 0.1");
  if (a.sensor_copies < -1 || a.sensor_copies > 64)
    return engine::core::fail(engine::core::ErrorCode::invalid_argument, "--sensor-copies must be 0 to 64");
  if (auto st = motion_search::part_confidence_parse(a.part_confidence, s.part_confidence); !st)
    return engine::core::unexpected(st.error());
  auto tc = motion_search::time_confidence_parse(a.time_confidence);
  if (!tc) return engine::core::unexpected(tc.error());
  s.time_confidence = *tc;
  return s;
}

engine::core::Result<std::vector<motion_search::ClipSource>> sources_from(const IndexArgs& a) {
  std::vector<std::filesystem::path> in(a.inputs.begin(), a.inputs.end()), lab(a.labels.begin(), a.labels.end());
  auto sources = motion_search::load_clip_sources(in, lab);
  if (!sources) return sources;
  std::set<std::string> seen;
  for (const auto& dir : a.sensed) {
    std::error_code ec;
    if (!seen.insert(std::filesystem::weakly_canonical(dir, ec).string()).second)
      return engine::core::fail(engine::core::ErrorCode::invalid_argument, "--sensed: {} is given twice (its copies would count twice)", dir);
  }
  for (const auto& dir : a.sensed) {
    auto got = motion_search::sensed_copies_attach(*sources, dir);
    if (!got) return engine::core::fail(got.error().code, "--sensed: {}", got.error().message);
    if (got->attached == 0)
      return engine::core::fail(engine::core::ErrorCode::not_found,
                                "--sensed: {}: none of its {} copies is of a clip being indexed (each names its clip in a '# clip:' line)",
                                dir, got->files);
    const std::size_t none = sources->size() - std::min(got->clips, sources->size());
    std::fprintf(stderr, "mosearch: %s: %s of %zu of the %s%s%s\n", dir.c_str(), engine::core::counted(got->attached, "sensed copy", "sensed copies").c_str(),
                 got->clips, engine::core::counted(sources->size(), "clip").c_str(),
                 none ? fmt::format(" ({} {} none)", engine::core::counted(none, "clip"), none == 1 ? "has" : "have").c_str() : "",
                 got->unmatched ? fmt::format("; {} of clips not indexed, left out", engine::core::counted(got->unmatched, "copy", "copies")).c_str() : "");
  }
  return sources;
}

int cmd_index(const IndexArgs& a, const std::string& out) {
  auto settings = settings_from(a);
  if (!settings) return fail(settings.error());
  double t0 = engine::core::monotonic_seconds();
  auto sources = sources_from(a);
  if (!sources) return fail(sources.error());
  {
    std::vector<std::filesystem::path> inputs(a.labels.begin(), a.labels.end());
    for (const auto& src : *sources) inputs.emplace_back(src.path);
    if (int status = 0; output_over_input(out, inputs, status)) return status;
  }
  bool tty = ::isatty(2);
  motion_search::BuildProgress progress;
  progress.report = [&](const std::string& stage, std::size_t done, std::size_t total) {
    if (!tty) return;
    int width = 30, filled = total ? int(double(done) / double(total) * width) : width;
    std::fprintf(stderr, "\r%-8s [%s%s] %zu/%zu", stage.c_str(), std::string(std::size_t(filled), '#').c_str(),
                 std::string(std::size_t(width - filled), '.').c_str(), done, total);
  };
  auto index = motion_search::index_build(std::move(*sources), *settings, progress);
  if (tty) std::fprintf(stderr, "\r%60s\r", "");
  if (!index) return fail(index.error());
  if (auto st = motion_search::index_save(out, *index); !st) return fail(st.error());
  std::printf("indexed %zu clips, %zu windows (%zu training samples), %zu trees in %.2f s -> %s\n", index->clips.size(),
              index->windows.size(), index->samples.rows(), index->forest.roots.size(),
              engine::core::monotonic_seconds() - t0, out.c_str());
  return 0;
}

struct QueryArgs {
  std::string index;
  std::vector<std::string> streams;
  double start_s = -1.0;
  std::size_t top = 5;
  bool json = false, unweighted = false, as_recorded = false;
  std::string missing = "both";
  std::string time_confidence;
  std::string method = "forest";
};

// One stream of a query run: its JSON object (one line) or its text block; an error names the file.
engine::core::Result<nlohmann::json> query_one(const motion_search::MotionIndex& index, const std::string& path,
                                               double start_s, const motion_search::QueryOptions& o,
                                               const motion_search::Retriever& retriever) {
  const double t0 = engine::core::monotonic_seconds();
  auto stream = engine::assets::skeleton_recording_load(path);
  if (!stream) return engine::core::unexpected(stream.error());
  const double load_us = (engine::core::monotonic_seconds() - t0) * 1e6;
  // no --start-s: the last T seconds that end with a body (a recording's trailing frames in which
  // the sensor saw nobody, the performer gone, would leave the window empty or nearly so)
  if (start_s < 0 && !stream->frames.empty()) {
    const auto& f = stream->frames;
    std::size_t last = f.size();
    while (last > 0 && !motion_search::frame_has_body(f[last - 1])) --last;
    if (last == 0)
      return engine::core::fail(engine::core::ErrorCode::invalid_argument, "{}: no body in any of its {} ({:.2f}-{:.2f} s): the sensor saw nobody",
                                path, engine::core::counted(f.size(), "frame"), f.front().time_s, f.back().time_s);
    if (last < f.size()) start_s = std::max(f.front().time_s, f[last - 1].time_s - index.settings.window_s + 1e-9);
  }
  // one file, one sensor placement: its vertical measured over the whole recording, as the engine
  // module measures it over a performer
  motion_search::QueryOptions qo = o;
  std::optional<motion_search::SensorLevel> level;
  if (qo.level_sensor) level = motion_search::sensor_level_estimate(stream->frames);
  if (level) qo.sensor_level = &*level;
  auto r = motion_search::retriever_query(retriever, index, stream->frames, start_s, qo);
  if (!r) return engine::core::unexpected(Error{r.error().code, path + ": " + r.error().message});
  nlohmann::json j = motion_search::query_result_json(index, *r);
  j["stream"] = path;
  j["load_us"] = load_us;
  return j;
}

void print_query_text(const nlohmann::json& j, bool with_path) {
  if (with_path) std::printf("%s\n", j["stream"].get<std::string>().c_str());
  const double ws = j["window"]["start_s"].get<double>(), wl = j["window"]["length_s"].get<double>();
  const auto& u = j["usable"];
  std::printf("window %.2f-%.2f s, %.1f us (%zu frames, %zu with a body, coverage %.2f, joint confidence %.2f, height %.2f m)\n", ws,
              ws + wl, j["elapsed_us"].get<double>(), u["frames"].get<std::size_t>(), u["body_frames"].get<std::size_t>(),
              u["coverage"].get<double>(), u["mean_joint_confidence"].get<double>(), u["height_m"].get<double>());
  if (u["levelled"].get<bool>())
    std::printf("sensor tilted %.1f degrees: the frames were turned level (--as-recorded: as the sensor gave them)\n",
                u["sensor_tilt_deg"].get<double>());
  for (const auto& e : j["results"])
    std::printf("%2d. %-32s %-14s score %.3f (label %.3f, clip %.3f)  from %.2f s\n", e["rank"].get<int>(),
                e["clip"].get<std::string>().c_str(), e["label"].get<std::string>().c_str(), e["score"].get<double>(),
                e["label_score"].get<double>(), e["clip_score"].get<double>(), e["offset_s"].get<double>());
}

// The index is loaded once; the streams are queried in argument order (so a batch is timed warm).
// A bad stream reports `mosearch: error: FILE: ...` (and, with --json, an error line naming the
// file) and the others still run; the exit status is 1 when any failed.
int cmd_query(const QueryArgs& a) {
  auto loaded = motion_search::index_load(a.index);
  if (!loaded) return fail(loaded.error());
  auto index = std::make_shared<const motion_search::MotionIndex>(std::move(*loaded));
  if (a.method != "forest" && !a.time_confidence.empty())
    return fail(Error{engine::core::ErrorCode::invalid_argument, "--time-confidence needs --method forest"});
  auto retriever = motion_search::retriever_make(a.method, index);
  if (!retriever) return fail(retriever.error());
  motion_search::QueryOptions o;
  o.top = a.top;
  o.vote.weighted = !a.unweighted;
  o.level_sensor = !a.as_recorded;
  o.vote.missing = a.missing == "paper" ? motion_search::MissingRule::paper : motion_search::MissingRule::both_children;
  auto tc = motion_search::time_confidence_parse(a.time_confidence);
  if (!tc) return fail(tc.error());
  o.time_confidence = *tc;
  int status = 0;
  for (std::size_t i = 0; i < a.streams.size(); ++i) {
    const auto& path = a.streams[i];
    auto j = query_one(*index, path, a.start_s, o, **retriever);
    if (!j) {
      status = fail(j.error());
      if (a.json) std::printf("%s\n", motion_search::json_text(nlohmann::json{{"stream", path}, {"error", j.error().message}}).c_str());
    } else if (a.json) {
      std::printf("%s\n", motion_search::json_text(*j).c_str());
    } else {
      if (i > 0) std::printf("\n");
      print_query_text(*j, a.streams.size() > 1);
    }
    std::fflush(stdout);
  }
  return status;
}

int cmd_features(const std::string& index_path, const std::string& out) {
  if (int status = 0; output_over_input(out, {index_path}, status)) return status;
  auto index = motion_search::index_load(index_path);
  if (!index) return fail(index.error());
  const auto& table = motion_search::feature_table(index->settings.layout);
  std::string csv = "sample,clip,label,subject,window_start_s,kind";
  for (const auto& d : table) csv += "," + d.name;
  csv += "\n";
  for (std::size_t i = 0; i < index->samples.rows(); ++i) {
    const auto& w = index->windows[index->sample_window[i]];
    const auto& c = index->clips[w.clip];
    csv += fmt::format("{},{},{},{},{:.4f},{}", i, w.clip, c.label, c.subject, w.start_s, int(index->sample_kind[i]));
    for (std::size_t f = 0; f < index->samples.cols(); ++f) csv += fmt::format(",{:.7g}", index->samples(i, f));
    csv += "\n";
  }
  if (auto st = engine::core::write_file_atomic(out, csv); !st) return fail(st.error());
  std::printf("wrote %s: %zu samples x %zu features, %zu classes\n", out.c_str(), index->samples.rows(),
              index->samples.cols(), index->clips.size());
  return 0;
}

struct EvalArgs {
  std::string protocol = "loso";
  std::string data_dir;
  std::string split = "test";
  bool steps = false;
  int seeds = 1;
  std::string answers;  ///< real protocol: per-window answers CSV
  std::string method = "forest";  ///< real protocol: the retriever queried
};

std::filesystem::path data_dir_from(const EvalArgs& e) {
  return e.data_dir.empty() ? engine::core::shared_data_dir() : std::filesystem::path(e.data_dir);
}

// The clips of FILE_OR_DIR, or when none is given the real mocap folders of the data folder.
engine::core::Result<std::vector<motion_search::ClipSource>> sources_or_real_mocap(IndexArgs a, const EvalArgs& e) {
  const auto data = data_dir_from(e);
  if (a.inputs.empty())
    for (const auto& f : motion_search::real_mocap_folders(data)) a.inputs.push_back(f.string());
  if (a.inputs.empty() && data.empty()) {
    // nothing found where the data is looked for: say where that was
    const char* env = std::getenv("ENGINE_DATA_DIR");
    return engine::core::fail(engine::core::ErrorCode::not_found, "no real-data folder: {} is not a folder; give --data DIR or FILE_OR_DIR",
                              env && *env ? fmt::format("ENGINE_DATA_DIR ({})", env)
                                          : fmt::format("../shared/data (from {})", std::filesystem::current_path().string()));
  }
  if (a.inputs.empty())
    return engine::core::fail(engine::core::ErrorCode::not_found,
                              "{}: no mocap folders (cmu_bvh_mb, ...); give --data or FILE_OR_DIR", data.string());
  return sources_from(a);
}

int cmd_eval_real(const IndexArgs& a, const EvalArgs& e) {
  if (!e.answers.empty())  // before the evaluation's minutes, not after them
    if (auto st = engine::core::output_file_check(e.answers, {}, "--answers"); !st) return fail(st.error());
  auto settings = settings_from(a);
  if (!settings) return fail(settings.error());
  auto split = motion_search::real_split_parse(e.split);
  if (!split) return fail(Error{engine::core::ErrorCode::invalid_argument, "--split: '" + e.split + "' is not validation, test or all"});
  const auto data = data_dir_from(e);
  auto sources = sources_or_real_mocap(a, e);
  if (!sources) return fail(sources.error());
  std::size_t skipped = 0;
  auto windows = motion_search::real_windows_load(data, settings->window_s, *split, &skipped);
  if (!windows) return fail(windows.error());
  std::vector<motion_search::RealEvalConfig> configs;
  if (e.steps) {
    configs = motion_search::real_eval_steps();
    for (auto& c : configs)
      c.settings.forest.threads = settings->forest.threads, c.settings.window_s = settings->window_s,
      c.settings.forest.seed = settings->forest.seed, c.settings.forest.trees = settings->forest.trees;
  } else {
    motion_search::RealEvalConfig c;
    c.name = e.method == "forest" ? "these settings" : "these settings, " + e.method;
    c.settings = *settings;
    c.method = e.method;
    configs.push_back(c);
  }
  double t0 = engine::core::monotonic_seconds();
  if (e.seeds < 1 || e.seeds > 100) return fail(Error{engine::core::ErrorCode::invalid_argument, "--seeds must be 1 to 100"});
  auto report = motion_search::evaluate_real(*sources, *windows, configs, e.seeds,
                                             [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
  if (!report) return fail(report.error());
  report->split = std::string(motion_search::real_split_name(*split));
  report->skipped_files = skipped;
  report->seeds = e.seeds;
  if (!e.answers.empty()) {
    std::string csv = "config,dataset,subject,file,start_s,label,rank,first,second,third,refusal\n";
    for (const auto& row : report->rows)
      for (const auto& ans : row.answers) {
        const auto& w = *ans.window;
        csv += fmt::format("{},{},{},{},{:.3f},{},{},{},{},{},{}\n", engine::core::csv_field(row.config), w.dataset, engine::core::csv_field(w.subject),
                           engine::core::csv_field(w.file), w.start_s, w.label, ans.rank < ans.top.size() ? std::to_string(ans.rank + 1) : "",
                           ans.top.size() > 0 ? ans.top[0] : "", ans.top.size() > 1 ? ans.top[1] : "",
                           ans.top.size() > 2 ? ans.top[2] : "", engine::core::csv_field(ans.refusal));
      }
    if (auto st = engine::core::write_file_atomic(e.answers, csv); !st) return fail(st.error());
  }
  std::printf("%s", report->table().c_str());
  std::printf("(%zu database clips, %zu real windows)\n", sources->size(), windows->size());
  std::fprintf(stderr, "(%.1f s)\n", engine::core::monotonic_seconds() - t0);
  return 0;
}

// Cross-sensor: leave one mocap subject out, training copies through some sensor models and the
// held-out subject's queries through another.
int cmd_eval_cross(const IndexArgs& a, const EvalArgs& e, int queries_per_clip) {
  auto settings = settings_from(a);
  if (!settings) return fail(settings.error());
  auto sources = sources_or_real_mocap(a, e);
  if (!sources) return fail(sources.error());
  auto models = motion_search::shipped_sensor_models();
  if (!models) return fail(models.error());
  struct Row {
    std::string train, query;
    std::vector<engine::anim::SensorModel> train_models;
    const engine::anim::SensorModel* query_model;
    double pitch_deg = 0;  ///< the queries' sensor tilted (positive: looking down), re-aimed at the torso
    bool level = true;     ///< queries levelled when their sensor is tilted (QueryOptions::level_sensor)
  };
  std::vector<Row> rows;
  rows.push_back({"hand-set", "hand-set (same sensor)", {}, nullptr});
  // a sensor on a shelf (2.1 m high, looking down 20 degrees) or on the floor (0.2 m, looking up
  // 15), aimed at the torso, with and without levelling
  for (const double pitch : {20.0, -15.0})
    for (const bool level : {true, false})
      rows.push_back({"hand-set",
                      fmt::format("hand-set, tilted {} degrees {}{}", std::fabs(pitch), pitch > 0 ? "down" : "up",
                                  level ? "" : ", not levelled"),
                      {}, nullptr, pitch, level});
  for (const auto& m : *models) rows.push_back({"hand-set", m.name, {}, &m});
  for (const auto& m : *models) {
    Row r{"hand-set", m.name, {}, &m};
    for (const auto& o : *models)
      if (o.name != m.name) r.train_models.push_back(o), r.train += " + " + o.name;
    rows.push_back(std::move(r));
  }
  std::printf("| training copies | queries through | top-1 | top-5 | macro top-1 | queries |\n|---|---|---|---|---|---|\n");
  for (const auto& r : rows) {
    motion_search::IndexSettings s = *settings;
    s.sensor_models = r.train_models;
    s.sensor_copies = int(1 + r.train_models.size());
    motion_search::EvalOptions o;
    o.queries_per_clip = queries_per_clip;
    o.run_dtw = false;
    o.query_model = r.query_model;
    o.query_pitch_deg = r.pitch_deg;
    o.level_sensor = r.level;
    auto report = motion_search::evaluate(*sources, s, o);
    if (!report) return fail(report.error());
    const auto& m = report->methods.front();
    std::printf("| %s | %s | %.3f | %.3f | %.3f | %zu |\n", r.train.c_str(), r.query.c_str(), m.top1, m.top5, m.macro_top1,
                report->queries);
    std::fflush(stdout);
  }
  return 0;
}

int cmd_eval(const IndexArgs& a, int queries_per_clip, const std::vector<std::string>& streams, bool no_dtw,
             const std::string& missing_part, const EvalArgs& e) {
  // usage first: a refused combination costs no data loading
  if (e.protocol == "real" && e.steps && e.method != "forest")
    return fail(Error{engine::core::ErrorCode::invalid_argument, "--method and --steps: the step table names each row's method itself"});
  if (e.protocol == "real") return cmd_eval_real(a, e);
  if (e.method != "forest")
    return fail(Error{engine::core::ErrorCode::invalid_argument,
                      "--method applies to --protocol real (loso compares the forest, kNN and DTW already; cross-sensor and stand-in "
                      "measure the forest)"});
  if (e.steps)
    return fail(Error{engine::core::ErrorCode::invalid_argument, "--steps applies to --protocol real"});
  if (e.protocol == "cross-sensor") return cmd_eval_cross(a, e, queries_per_clip);
  if (e.protocol == "stand-in") {
    auto settings = settings_from(a);
    if (!settings) return fail(settings.error());
    auto sources = sources_or_real_mocap(a, e);
    if (!sources) return fail(sources.error());
    auto report = motion_search::evaluate_stand_in(*sources, *settings);
    if (!report) return fail(report.error());
    std::printf("%s", report->table().c_str());
    return 0;
  }
  if (a.inputs.empty())
    return fail(Error{engine::core::ErrorCode::invalid_argument, "eval: FILE_OR_DIR is required for --protocol loso"});
  auto settings = settings_from(a);
  if (!settings) return fail(settings.error());
  auto sources = sources_from(a);
  if (!sources) return fail(sources.error());
  motion_search::EvalOptions o;
  o.queries_per_clip = queries_per_clip;
  o.run_dtw = !no_dtw;
  auto part = motion_search::part_parse(missing_part);
  if (!part) return fail(engine::core::Error{engine::core::ErrorCode::invalid_argument, "--missing-part: unknown part " + missing_part});
  o.missing_part = *part;
  o.log = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  for (const auto& sp : streams) {
    auto s = engine::assets::skeleton_recording_load(sp);
    if (!s) return fail(s.error());
    if (s->meta_value("label").empty())
      return fail(engine::core::Error{engine::core::ErrorCode::invalid_argument,
                                      sp + (engine::assets::kinect_dataset_detect(sp)
                                                ? ": no label: a Kinect dataset's file is labelled by the labels.csv beside it (UTKinect's recordings hold "
                                                  "several actions each: `--protocol real` queries their segments)"
                                                : ": stream has no '# label:' line")});
    o.real_queries.push_back(std::move(*s));
  }
  double t0 = engine::core::monotonic_seconds();
  auto report = motion_search::evaluate(*sources, *settings, o);
  if (!report) return fail(report.error());
  std::printf("%s", report->table().c_str());
  std::printf("(%zu clips, window %.1f s, %d trees, layout %s, %.1f s)\n", sources->size(), settings->window_s,
              settings->forest.trees, a.layout.c_str(), engine::core::monotonic_seconds() - t0);
  return 0;
}

int run(int argc, char** argv) {
  using engine::core::finite_in, engine::core::whole_in;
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
  convert->add_option("--out", convert_out, "output body stream CSV")->required()->check(engine::core::non_empty_path());

  auto* simulate = app.add_subcommand("simulate", "what a Kinect v1 + NiTE would have recorded of a clip");
  add_motion_options(simulate, sim_args, false);
  simulate->add_option("--out", sim_out, "output body stream CSV")->required()->check(engine::core::non_empty_path());
  simulate->add_option("--seed", sim.seed, "random seed (same seed, same stream)")->check(whole_in(0, INT64_MAX));
  simulate->add_option("--distance", sim.distance_m, "sensor distance, metres")->check(finite_in(0.5, 10));
  simulate->add_option("--yaw", sim.yaw_deg, "performer's facing away from the sensor, degrees")->check(finite_in(-360, 360));
  simulate->add_option("--noise", sim.noise_m, "positional noise std at the trunk, metres")->check(finite_in(0, 0.5));
  simulate->add_option("--dropout-rate", sim.dropout_rate_hz, "per-joint dropout starts per second")->check(finite_in(0, 100));

  IndexArgs index_args, eval_args;
  std::string index_out;
  auto* index_cmd = app.add_subcommand("index", "build a motion index (confidence-weighted random forest) over clips");
  add_index_options(index_cmd, index_args);
  index_cmd->add_option("--out", index_out, "output index file")->required()->check(engine::core::non_empty_path());

  QueryArgs qa;
  auto* query_cmd = app.add_subcommand("query", "rank the indexed clips for a window of a body stream");
  query_cmd->add_option("--index", qa.index, "index file")->required()->check(engine::core::non_empty_path());
  query_cmd->add_option("STREAM", qa.streams, "body stream CSVs or Kinect dataset skeleton files (UTKinect, MSR Action3D, MSRC-12), queried in turn with the index loaded once")->required();
  query_cmd->add_option("--start-s", qa.start_s, "window start (default: the last T seconds that hold a body)")->check(finite_in(0, 1e7));
  query_cmd->add_option("--top", qa.top, "results to list")->check(whole_in(1, 10000));
  query_cmd->add_flag("--json", qa.json, "one JSON object per stream and line (JSON Lines)");
  query_cmd->add_flag("--unweighted", qa.unweighted, "ignore confidences (baseline)");
  query_cmd->add_flag("--as-recorded", qa.as_recorded,
                      "use the frames as the sensor gave them: a stream whose sensor is tilted 10 degrees or more is not levelled");
  query_cmd->add_option("--missing", qa.missing, "missing-joint rule: both (descend both children) or paper")
      ->check(CLI::IsMember({"both", "paper"}));
  query_cmd->add_option("--time-confidence", qa.time_confidence, "searcher's schedule, e.g. 0-1.2=0")->check(time_confidence_check());
  query_cmd->add_option("--method", qa.method,
                        "forest (the weighted forest), knn (nearest window; --unweighted and --missing do not apply), or forest+knn (their label ranks fused, one entry per label)")
      ->check(CLI::IsMember({"forest", "knn", "forest+knn"}));

  std::string feat_index, feat_out;
  auto* features_cmd = app.add_subcommand("features", "export the window feature matrix with classes");
  features_cmd->add_option("--index", feat_index, "index file")->required()->check(engine::core::non_empty_path());
  features_cmd->add_option("--out", feat_out, "output CSV")->required()->check(engine::core::non_empty_path());

  int queries_per_clip = 3;
  std::vector<std::string> eval_streams;
  bool no_dtw = false;
  std::string missing_part = "right_arm";
  auto* eval_cmd = app.add_subcommand("eval", "leave-one-subject-out top-1/top-5 against unweighted, kNN and DTW");
  add_index_options(eval_cmd, eval_args, false);
  EvalArgs eargs;
  eval_cmd->add_option("--protocol", eargs.protocol,
                       "loso: leave one mocap subject out (simulated queries); real: real Kinect recordings; "
                       "cross-sensor: loso with queries through a sensor model training did not use; "
                       "stand-in: moves the searcher cannot do, marked at time confidence 0")
      ->check(CLI::IsMember({"loso", "real", "cross-sensor", "stand-in"}));
  eval_cmd->add_option("--data", eargs.data_dir,
                       "real data folder: the real protocol's recordings, and the mocap when no FILE_OR_DIR is given "
                       "(default: ../shared/data or ENGINE_DATA_DIR)")->check(engine::core::non_empty_path());
  eval_cmd->add_option("--split", eargs.split, "real protocol: validation, test or all subjects")
      ->check(CLI::IsMember({"validation", "test", "all"}));
  eval_cmd->add_option("--seeds", eargs.seeds, "real protocol: forests per configuration (seed, seed+1, ...), scores averaged")
      ->check(whole_in(1, 100));
  eval_cmd->add_option("--answers", eargs.answers, "real protocol: write each window's answers (first seed) to this CSV")->check(engine::core::non_empty_path());
  const auto names = motion_search::retriever_names();  // every retriever: the real protocol has the clips DTW needs
  eval_cmd->add_option("--method", eargs.method,
                       "real protocol: forest (default), knn, dtw (per-frame features aligned, slow) or forest+knn")
      ->check(CLI::IsMember(std::vector<std::string>(names.begin(), names.end())));
  eval_cmd->add_flag("--steps", eargs.steps, "real protocol: the table from the paper's configuration to the default");
  eval_cmd->add_option("--queries-per-clip", queries_per_clip, "query windows per held-out clip")->check(whole_in(1, 1000));
  eval_cmd->add_option("--streams", eval_streams, "labelled real sensor streams (body stream CSVs or Kinect dataset files) to query as well");
  eval_cmd->add_flag("--no-dtw", no_dtw, "skip the (slow) DTW baseline");
  eval_cmd->add_option("--missing-part", missing_part, "the limb forced missing in the second columns")->check(CLI::IsMember(part_names()));

  ExportArgs ea;
  auto* export_cmd = app.add_subcommand("export", "write a retrieved clip retargeted onto a character, as GLB or BVH");
  export_cmd->add_option("--index", ea.index, "index file")->required()->check(engine::core::non_empty_path());
  export_cmd->add_option("--clip", ea.clip, "clip name (as in query results)")->required();
  export_cmd->add_option("--offset-s", ea.offset_s, "start within the clip")->check(finite_in(0, 1e7));
  export_cmd->add_option("--length-s", ea.length_s, "length (default: to the end)")->check(finite_in(0, 1e7));
  export_cmd->add_option("--character", ea.character, "glTF/GLB character")->required()->check(engine::core::non_empty_path());
  export_cmd->add_option("--out", ea.out, "OUT.glb or OUT.bvh")->required()->check(engine::core::non_empty_path());

  if (auto rc = engine::core::cli_parse(app, "mosearch", argc, argv)) return *rc;
  if (*inspect) return cmd_inspect(inspect_args, json);
  if (*convert) return cmd_convert(convert_args, convert_out);
  if (*simulate) return cmd_simulate(sim_args, sim_out, sim);
  if (*index_cmd) return cmd_index(index_args, index_out);
  if (*query_cmd) return cmd_query(qa);
  if (*features_cmd) return cmd_features(feat_index, feat_out);
  if (*export_cmd) return cmd_export(ea);
  if (*eval_cmd) return cmd_eval(eval_args, queries_per_clip, eval_streams, no_dtw, missing_part, eargs);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  return engine::core::guarded_main("mosearch", [&] { return run(argc, argv); });
}
