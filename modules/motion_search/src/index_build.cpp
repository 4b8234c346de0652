// Building a motion index: the clips' windows (clean, mirrored, through the sensor models, on
// the spot), their features, and the weighted forest over them (index_build); the shipped
// settings and sensor models; the derived fields every index gets (index_finalize).

#include <motion_search/motion_index.hpp>

#include <motion_search/augment.hpp>
#include <motion_search/rerank.hpp>
#include <motion_search/seeds.hpp>

#include <engine/anim/body_map.hpp>
#include <engine/anim/kinect_sim.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/text.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>

namespace motion_search {
namespace {

using engine::core::ErrorCode;
using engine::core::fail;

struct Streams {
  FrameFeatures clean, mirrored, spot;  // spot: empty unless the performer travels
  std::vector<FrameFeatures> sensor;
};

// A sensed copy on the database clip's frames (frame k at k / fps): the copy's frame nearest in
// time within half a period, else a frame with no body (a sensor that lost the person). Error for
// times that are not finite, go backwards, or lie outside the clip by more than a period (a copy
// of another clip, or of another version of this one).
engine::core::Result<std::vector<BodyFrame>> align_to_frames(const std::vector<BodyFrame>& copy, std::size_t n, double fps) {
  const double end = double(n) / fps;  // the clip's last frame plus one period
  for (std::size_t i = 0; i < copy.size(); ++i) {
    if (!std::isfinite(copy[i].time_s)) return fail(ErrorCode::invalid_argument, "frame {}: time is not finite", i);
    if (i > 0 && copy[i].time_s < copy[i - 1].time_s) return fail(ErrorCode::invalid_argument, "frame {}: time goes backwards", i);
    if (copy[i].time_s < -1.0 / fps || copy[i].time_s > end + 1e-6)
      return fail(ErrorCode::invalid_argument, "frame {} at {:.3f} s lies outside the clip (0-{:.3f} s): a copy of another clip or version?", i,
                  copy[i].time_s, end - 1.0 / fps);
  }
  std::vector<BodyFrame> out(n);
  std::size_t j = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = double(k) / fps;
    out[k].time_s = t;
    out[k].confidence.fill(0.0f);
    while (j + 1 < copy.size() && std::abs(copy[j + 1].time_s - t) <= std::abs(copy[j].time_s - t)) ++j;
    if (j < copy.size() && std::abs(copy[j].time_s - t) <= 0.5 / fps + 1e-9) {
      out[k].positions = copy[j].positions;
      out[k].confidence = copy[j].confidence;
    }
  }
  return out;
}

}  // namespace

std::vector<float> feature_sampling_weights(Layout layout, const std::array<float, kParts>& part_confidence) {
  std::vector<float> w;
  for (const auto& d : feature_table(layout)) {
    float v = 1.0f;
    for (Part p : d.parts) v = std::min(v, part_confidence[std::size_t(p)]);
    w.push_back(std::max(0.0f, v));
  }
  return w;
}

engine::core::Result<std::vector<engine::anim::SensorModel>> shipped_sensor_models() {
  const auto dir = engine::core::assets_dir() / "sensors";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    return fail(ErrorCode::not_found, "{}: no sensor models folder (set ENGINE_ASSETS_DIR)", dir.string());
  return sensor_models_load(dir);
}

engine::core::Result<std::vector<engine::anim::SensorModel>> sensor_models_load(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return fail(ErrorCode::not_found, "{}: not a folder", dir.string());
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".sensor") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<engine::anim::SensorModel> out;
  for (const auto& f : files) {
    auto m = engine::anim::sensor_model_load(f);
    if (!m) return engine::core::unexpected(m.error());
    out.push_back(std::move(*m));
  }
  if (out.empty()) return fail(ErrorCode::not_found, "{}: no .sensor files", dir.string());
  return out;
}

IndexSettings shipped_index_settings(std::string* warning) {
  IndexSettings s;
  auto models = shipped_sensor_models();
  if (!models) {
    if (warning) *warning = models.error().message + "; training copies through the hand-set simulator only";
    return s;
  }
  s.sensor_models = std::move(*models);
  s.sensor_copies = int(1 + s.sensor_models.size());
  return s;
}

engine::core::Result<MotionIndex> index_build(std::vector<ClipSource> sources, const IndexSettings& s,
                                              const BuildProgress& progress) {
  if (sources.empty()) return fail(ErrorCode::invalid_argument, "index: no clips to index");
  if (!(s.window_s > 0.1)) return fail(ErrorCode::invalid_argument, "index: window length {} s is too short", s.window_s);
  if (s.alpha < 1) return fail(ErrorCode::invalid_argument, "index: alpha must be >= 1");
  MotionIndex index;
  index.settings = s;
  index.build_info = fmt::format("mosearch index v{}; gcc {}.{}; layout {}", kIndexFormatVersion, __GNUC__, __GNUC_MINOR__,
                                 layout_name(s.layout));
  const auto& table = feature_table(s.layout);
  const std::size_t nf = table.size();
  const auto wf = std::size_t(std::lround(s.window_s * s.fps));
  std::mt19937_64 rng(build_rng_seed(s.forest.seed));
  std::vector<float> rows;
  std::vector<std::uint32_t> classes;
  std::vector<float> v(nf), c(nf);
  WindowOptions wo;
  wo.layout = s.layout;
  wo.time_confidence = s.time_confidence;

  // sensor copies cycle through [the hand-set simulator] + the sensor models
  const bool handset = s.handset_sensor_copies || s.sensor_models.empty();
  const std::size_t cycle = (handset ? 1 : 0) + s.sensor_models.size();
  std::map<std::string, int> name_count;
  for (std::size_t ci = 0; ci < sources.size(); ++ci) {
    auto& src = sources[ci];
    if (progress.report) progress.report("features", ci, sources.size());
    if (auto st = engine::anim::clip_validate(src.clip); !st)
      return fail(ErrorCode::invalid_argument, "{}: {}", src.path, st.error().message);
    auto clip = engine::anim::clip_resample(src.clip, s.fps);
    if (clip.frames() < 4) return fail(ErrorCode::invalid_argument, "{}: clip '{}' is too short ({} frames)", src.path, clip.name, clip.frames());
    auto mapping = engine::anim::body_map_auto(clip.skeleton);
    if (!mapping) return fail(ErrorCode::not_found, "{}: {}", src.path, mapping.error().message);
    auto stream = engine::anim::clip_to_body_stream(clip, *mapping);
    auto scale = body_scale_estimate(stream.frames);
    if (!scale) return fail(ErrorCode::invalid_argument, "{}: {}", src.path, scale.error().message);
    const Normalise norm = layout_normalise(s.layout);
    Streams st;
    st.clean = frame_features(stream.frames, *scale, norm);
    if (s.mirror) st.mirrored = frame_features(mirror_frames(stream.frames), body_scale_mirror(*scale), norm);
    if (s.on_the_spot)
      if (auto spot = on_the_spot(stream.frames); !spot.empty()) st.spot = frame_features(spot, *scale, norm);
    for (int k = 0; k < s.sensor_copies; ++k) {
      engine::anim::KinectSimOptions ko;
      const std::size_t which = std::size_t(k) % cycle;
      ko.model = handset && which == 0 ? nullptr : &s.sensor_models[which - (handset ? 1 : 0)];
      ko.seed = sensor_copy_seed(s.forest.seed, ci, k);
      ko.yaw_deg = std::uniform_real_distribution<double>(-35.0, 35.0)(rng);
      ko.fps = s.fps;
      auto sensed = engine::anim::kinect_simulate(clip, *mapping, ko);
      sensed.frames.resize(std::min(sensed.frames.size(), stream.frames.size()));
      auto sensed_scale = body_scale_estimate(sensed.frames);
      st.sensor.push_back(frame_features(sensed.frames, sensed_scale ? *sensed_scale : *scale, norm));
    }
    for (std::size_t k = 0; k < src.sensed.size(); ++k) {
      auto frames = align_to_frames(src.sensed[k].frames, stream.frames.size(), s.fps);
      if (!frames) {
        const std::string file = src.sensed[k].meta_value("file");
        return fail(ErrorCode::invalid_argument, "{}: sensed copy {}{}: {}", src.path, k + 1, file.empty() ? "" : " (" + file + ")",
                    frames.error().message);
      }
      auto sensed_scale = body_scale_estimate(*frames);
      st.sensor.push_back(frame_features(*frames, sensed_scale ? *sensed_scale : *scale, norm));
    }

    IndexClip ic;
    // names come from file names and files (any bytes: Latin-1, tabs); the index keeps them
    // printable, as its reader requires (engine::core::name_sanitize)
    ic.name = engine::core::name_sanitize(clip.name.empty() ? std::filesystem::path(src.path).stem().string() : clip.name);
    if (ic.name.empty()) ic.name = "clip";
    if (int n = name_count[ic.name]++; n > 0) ic.name += fmt::format("#{}", n + 1);
    ic.label = engine::core::name_sanitize(src.label);
    if (ic.label.empty()) ic.label = ic.name;
    ic.subject = engine::core::name_sanitize(src.subject);
    ic.path = src.path;
    ic.duration_s = src.clip.duration_s();
    ic.height_m = scale->height;
    const auto clip_id = std::uint32_t(index.clips.size());
    index.clips.push_back(ic);
    if (index.clip_frame_offset.empty()) index.clip_frame_offset.push_back(0);
    for (const auto& f : stream.frames) index.clip_positions.insert(index.clip_positions.end(), f.positions.begin(), f.positions.end());
    index.clip_frame_offset.push_back(index.clip_positions.size() / kBodyJoints);
    index.clip_scale.push_back(*scale);

    const std::size_t n = stream.frames.size();
    std::vector<std::size_t> starts;
    std::size_t len = std::min(wf, n);
    if (n <= wf) {
      starts.push_back(0);  // a clip shorter than T: one window over all of it
    } else {
      std::size_t count = std::size_t(s.alpha) * std::size_t(std::floor(double(n - 1) / double(wf)));
      count = std::max<std::size_t>(count, 1);
      std::uniform_int_distribution<std::size_t> pick(0, n - wf);
      for (std::size_t k = 0; k < count; ++k) starts.push_back(pick(rng));
    }
    for (std::size_t start : starts) {
      const auto window_id = std::uint32_t(index.windows.size());
      index.windows.push_back({clip_id, float(double(start) / s.fps), float(double(len) / s.fps)});
      auto add = [&](const FrameFeatures& ff, SampleKind kind) {
        window_features(v, c, ff, start, len, wo);
        rows.insert(rows.end(), v.begin(), v.end());
        classes.push_back(clip_id);
        index.sample_window.push_back(window_id);
        index.sample_kind.push_back(std::uint8_t(kind));
      };
      add(st.clean, SampleKind::original);
      if (s.mirror) add(st.mirrored, SampleKind::mirrored);
      for (const auto& sf : st.sensor) add(sf, SampleKind::sensor);
      if (!st.spot.times.empty()) add(st.spot, SampleKind::on_the_spot);
    }
  }
  index.samples.resize(classes.size(), nf);
  std::copy(rows.begin(), rows.end(), index.samples.data());
  ForestParams fp = s.forest;
  fp.feature_weights = feature_sampling_weights(s.layout, s.part_confidence);
  if (std::none_of(fp.feature_weights.begin(), fp.feature_weights.end(), [](float w) { return w > 0.0f; }))
    return fail(ErrorCode::invalid_argument,
                "every body part's preset confidence is 0: the forest would have nothing to split on (give some part a confidence "
                "above 0)");
  if (s.balance_labels) {
    std::map<std::string, int> per_label;
    for (const auto& ic : index.clips) ++per_label[ic.label];
    for (const auto& ic : index.clips) fp.class_draw_weight.push_back(1.0f / float(per_label[ic.label]));
  }
  index.settings.forest.feature_weights.clear();
  index.forest = forest_train(index.samples.view(), classes, std::uint32_t(index.clips.size()), fp, [&](int done) {
    if (progress.report) progress.report("trees", std::size_t(done), std::size_t(fp.trees));
  });
  index_finalize(index);
  return index;
}

void index_finalize(MotionIndex& index) {
  const std::size_t nf = index.samples.cols(), ns = index.samples.rows();
  index.feature_inv_std.assign(nf, 0.0f);
  for (std::size_t f = 0; f < nf && ns > 1; ++f) {
    double sum = 0, sq = 0;
    for (std::size_t i = 0; i < ns; ++i) sum += index.samples(i, f), sq += double(index.samples(i, f)) * index.samples(i, f);
    double mean = sum / double(ns), var = sq / double(ns) - mean * mean;
    index.feature_inv_std[f] = var > 1e-12 ? float(1.0 / std::sqrt(var)) : 0.0f;
  }
  index.labels.clear();
  index.clip_label.clear();
  std::map<std::string, std::uint32_t> ids;
  for (const auto& c : index.clips) {
    auto [it, added] = ids.emplace(c.label, std::uint32_t(index.labels.size()));
    if (added) index.labels.push_back(c.label);
    index.clip_label.push_back(it->second);
  }
}

}  // namespace motion_search
