#include <motion_search/motion_index.hpp>

#include <motion_search/augment.hpp>
#include <motion_search/rerank.hpp>

#include <engine/anim/body_map.hpp>
#include <engine/anim/kinect_sim.hpp>
#include <engine/assets/labels.hpp>
#include <engine/assets/motion_import.hpp>
#include <engine/assets/text.hpp>
#include <engine/core/fs.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <random>

namespace motion_search {
namespace {

using engine::core::ErrorCode;
using engine::core::fail;

constexpr char kMagic[8] = {'M', 'O', 'S', 'R', 'C', 'H', 'I', 'X'};
constexpr std::uint32_t kVersion = 2;  // 2: layout limbs, balance_labels, sensor models, on-the-spot, clip bodies
constexpr std::uint32_t kEndianTag = 0x01020304;

std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

struct Streams {
  FrameFeatures clean, mirrored, spot;  // spot: empty unless the performer travels
  std::vector<FrameFeatures> sensor;
};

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
  index.build_info = fmt::format("mosearch index v{}; gcc {}.{}; layout {}", kVersion, __GNUC__, __GNUC_MINOR__,
                                 layout_name(s.layout));
  const auto& table = feature_table(s.layout);
  const std::size_t nf = table.size();
  const auto wf = std::size_t(std::lround(s.window_s * s.fps));
  std::mt19937_64 rng(s.forest.seed ^ 0x9e3779b97f4a7c15ull);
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
      ko.seed = s.forest.seed * 1000003ull + ci * 131ull + std::uint64_t(k);
      ko.yaw_deg = std::uniform_real_distribution<double>(-35.0, 35.0)(rng);
      ko.fps = s.fps;
      auto sensed = engine::anim::kinect_simulate(clip, *mapping, ko);
      sensed.frames.resize(std::min(sensed.frames.size(), stream.frames.size()));
      auto sensed_scale = body_scale_estimate(sensed.frames);
      st.sensor.push_back(frame_features(sensed.frames, sensed_scale ? *sensed_scale : *scale, norm));
    }

    IndexClip ic;
    ic.name = clip.name.empty() ? std::filesystem::path(src.path).stem().string() : clip.name;
    if (int n = name_count[ic.name]++; n > 0) ic.name += fmt::format("#{}", n + 1);
    ic.label = src.label;
    ic.subject = src.subject;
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

// ---- serialisation ------------------------------------------------------------------------------

namespace {
class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void put_string(const std::string& s) {
    put(std::uint32_t(s.size()));
    out.append(s);
  }
  template <typename T>
  void put_vector(const std::vector<T>& v) {
    put(std::uint64_t(v.size()));
    if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::string out;
};

class Reader {
 public:
  Reader(std::string_view b, std::string name) : bytes_(b), name_(std::move(name)) {}
  template <typename T>
  bool get(T& v) {
    if (pos_ + sizeof(T) > bytes_.size()) return false;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool get_string(std::string& s) {
    std::uint32_t n;
    if (!get(n) || pos_ + n > bytes_.size()) return false;
    s.assign(bytes_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  template <typename T>
  bool get_vector(std::vector<T>& v, std::uint64_t max_elems = (1ull << 32)) {
    std::uint64_t n;
    if (!get(n) || n > max_elems || pos_ + n * sizeof(T) > bytes_.size()) return false;
    v.resize(n);
    if (n) std::memcpy(v.data(), bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return true;
  }
  std::size_t pos() const { return pos_; }

 private:
  std::string_view bytes_;
  std::string name_;
  std::size_t pos_ = 0;
};
}  // namespace

namespace {

// Text an index carries into names, JSON and logs: what the importers make (valid UTF-8, no
// control characters) and nothing longer than a path.
bool name_ok(const std::string& s) { return s.size() <= 4096 && engine::assets::name_sanitize(s) == s; }

/// Forest trees deeper than this are not from forest_train (ForestParams::max_depth is 48 by default).
constexpr std::uint32_t kMaxTreeDepth = 1024;

engine::core::Status index_check(const MotionIndex& idx, std::uint64_t rows, std::uint64_t cols, std::size_t flat_size) {
  const auto& s = idx.settings;
  const std::size_t nf = feature_table(s.layout).size();
  const std::size_t nclips = idx.clips.size();
  // settings the queries divide by
  if (!(std::isfinite(s.window_s) && s.window_s > 0.1 && s.window_s < 600)) return fail(ErrorCode::parse_error, "window_s {} is not in (0.1, 600)", s.window_s);
  if (!(std::isfinite(s.fps) && s.fps > 0 && s.fps <= 1000)) return fail(ErrorCode::parse_error, "fps {} is not in (0, 1000]", s.fps);
  if (!name_ok(idx.build_info)) return fail(ErrorCode::parse_error, "build_info is not printable UTF-8");
  for (std::size_t i = 0; i < s.sensor_models.size(); ++i)
    if (!name_ok(s.sensor_models[i].name)) return fail(ErrorCode::parse_error, "sensor model {} has a name that is not printable UTF-8", i);
  for (std::size_t c = 0; c < nclips; ++c) {
    const auto& ic = idx.clips[c];
    if (!name_ok(ic.name) || ic.name.empty() || !name_ok(ic.label) || !name_ok(ic.subject))
      return fail(ErrorCode::parse_error, "clip {}: name, label or subject is empty or not printable UTF-8", c);
    if (ic.path.size() > 4096 || ic.path.find('\0') != std::string::npos)
      return fail(ErrorCode::parse_error, "clip {}: path holds a NUL byte or is over 4096 bytes", c);
    if (!(std::isfinite(ic.duration_s) && ic.duration_s >= 0) || !(std::isfinite(ic.height_m) && ic.height_m >= 0))
      return fail(ErrorCode::parse_error, "clip {}: duration or height is not a finite non-negative number", c);
  }
  // samples and their origins
  if (cols != nf) return fail(ErrorCode::parse_error, "{} feature columns, the layout has {}", cols, nf);
  if (rows > flat_size || rows * cols != flat_size) return fail(ErrorCode::parse_error, "{} x {} samples but {} values", rows, cols, flat_size);
  if (idx.sample_window.size() != rows || idx.sample_kind.size() != rows || idx.forest.sample_class.size() != rows)
    return fail(ErrorCode::parse_error, "per-sample arrays do not have {} entries", rows);
  if (idx.forest.num_features != nf || idx.forest.num_classes != nclips)
    return fail(ErrorCode::parse_error, "forest has {} features and {} classes, the index {} and {}", idx.forest.num_features, idx.forest.num_classes,
               nf, nclips);
  for (auto sw : idx.sample_window)
    if (sw >= idx.windows.size()) return fail(ErrorCode::parse_error, "a sample comes from window {} of {}", sw, idx.windows.size());
  for (auto sc : idx.forest.sample_class)
    if (sc >= nclips) return fail(ErrorCode::parse_error, "a sample has class {} of {}", sc, nclips);
  for (auto ls : idx.forest.leaf_samples)
    if (ls >= rows) return fail(ErrorCode::parse_error, "a leaf holds sample {} of {}", ls, rows);
  // the trees: every node reached from one root or one parent only, children after their parent
  // (so a walk always ends), depth bounded (the walk that follows both children recurses), split
  // thresholds finite, and the leaves' samples together no more than leaf_samples holds (so a
  // query's work is bounded by the file's size)
  const auto& nodes = idx.forest.nodes;
  std::vector<std::uint32_t> depth(nodes.size(), 0);
  std::vector<std::uint8_t> reached(nodes.size(), 0);
  for (auto root : idx.forest.roots) {
    if (root >= nodes.size()) return fail(ErrorCode::parse_error, "a tree root is node {} of {}", root, nodes.size());
    if (reached[root]++) return fail(ErrorCode::parse_error, "forest node {} is reached twice", root);
  }
  std::uint64_t leaf_total = 0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (!reached[i]) continue;
    const auto& n = nodes[i];
    if (n.feature >= 0) {
      if (std::size_t(n.feature) >= nf) return fail(ErrorCode::parse_error, "forest node {} splits on feature {} of {}", i, n.feature, nf);
      if (!std::isfinite(n.threshold)) return fail(ErrorCode::parse_error, "forest node {} has a non-finite threshold", i);
      if (n.first <= i || std::uint64_t(n.first) + 1 >= nodes.size())
        return fail(ErrorCode::parse_error, "forest node {} has children {} and {} (they must follow it, of {})", i, n.first, std::uint64_t(n.first) + 1,
                   nodes.size());
      if (depth[i] >= kMaxTreeDepth) return fail(ErrorCode::parse_error, "forest node {} is deeper than {}", i, kMaxTreeDepth);
      for (std::uint32_t c : {n.first, n.first + 1}) {
        if (reached[c]++) return fail(ErrorCode::parse_error, "forest node {} is reached twice", c);
        depth[c] = depth[i] + 1;
      }
    } else {
      if (n.feature != -1) return fail(ErrorCode::parse_error, "forest node {} has feature {}", i, n.feature);
      if (std::uint64_t(n.first) + n.count > idx.forest.leaf_samples.size())
        return fail(ErrorCode::parse_error, "forest leaf {} holds samples {}..{} of {}", i, n.first, std::uint64_t(n.first) + n.count,
                   idx.forest.leaf_samples.size());
      leaf_total += n.count;
    }
  }
  if (leaf_total > idx.forest.leaf_samples.size())
    return fail(ErrorCode::parse_error, "the forest's leaves hold {} samples, leaf_samples {}", leaf_total, idx.forest.leaf_samples.size());
  // the stored clip bodies: offsets that cover the positions exactly (no product that can wrap)
  if (idx.clip_frame_offset.size() != nclips + 1 || idx.clip_scale.size() != nclips ||
      idx.clip_positions.size() % kBodyJoints != 0 || idx.clip_frame_offset.front() != 0 ||
      idx.clip_frame_offset.back() != idx.clip_positions.size() / kBodyJoints)
    return fail(ErrorCode::parse_error, "clip bodies: frame offsets do not cover the stored positions");
  for (std::size_t c = 0; c < nclips; ++c)
    if (idx.clip_frame_offset[c] >= idx.clip_frame_offset[c + 1]) return fail(ErrorCode::parse_error, "clip {} has no body frames", c);
  for (const auto& p : idx.clip_positions)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return fail(ErrorCode::parse_error, "a clip body position is not finite");
  auto length_ok = [](double v) { return std::isfinite(v) && v > 1e-3 && v < 100.0; };
  for (std::size_t c = 0; c < nclips; ++c) {
    const auto& cs = idx.clip_scale[c];
    bool ok = length_ok(cs.height) && length_ok(cs.head);
    for (int k = 0; k < 2; ++k)
      ok = ok && length_ok(cs.arm[k]) && length_ok(cs.leg[k]) && length_ok(cs.upper_arm[k]) && length_ok(cs.thigh[k]);
    if (!ok) return fail(ErrorCode::parse_error, "clip {}: a body length is not in (0.001, 100) m", c);
  }
  // windows inside their clip's frames and no longer than T (one frame of rounding allowed)
  for (std::size_t w = 0; w < idx.windows.size(); ++w) {
    const auto& wdw = idx.windows[w];
    if (wdw.clip >= nclips) return fail(ErrorCode::parse_error, "window {} belongs to clip {} of {}", w, wdw.clip, nclips);
    const double frames = double(idx.clip_frame_offset[wdw.clip + 1] - idx.clip_frame_offset[wdw.clip]);
    const bool ok = std::isfinite(wdw.start_s) && wdw.start_s >= 0 && std::isfinite(wdw.length_s) && wdw.length_s > 0 &&
                    double(wdw.start_s) * s.fps < frames && double(wdw.length_s) <= s.window_s + 1.0 / s.fps &&
                    (double(wdw.start_s) + double(wdw.length_s)) * s.fps <= frames + 1.0;
    if (!ok)
      return fail(ErrorCode::parse_error, "window {} ({} s + {} s) is not inside clip {} ({} frames at {} fps, windows of {} s)", w, wdw.start_s,
                 wdw.length_s, wdw.clip, frames, s.fps, s.window_s);
  }
  return {};
}

}  // namespace

std::string index_serialize(const MotionIndex& idx) {
  Writer w;
  w.out.append(kMagic, sizeof(kMagic));
  w.put(kVersion);
  w.put(kEndianTag);
  w.put_string(idx.build_info);
  const auto& s = idx.settings;
  w.put(s.window_s);
  w.put(std::int32_t(s.alpha));
  w.put(s.fps);
  w.put(std::uint8_t(s.layout));
  w.put(s.part_confidence);
  w.put_vector(s.time_confidence);
  w.put(std::uint8_t(s.mirror));
  w.put(std::int32_t(s.sensor_copies));
  w.put(std::int32_t(s.forest.trees));
  w.put(std::int32_t(s.forest.candidates));
  w.put(s.forest.seed);
  w.put(std::int32_t(s.forest.max_depth));
  w.put(std::uint8_t(s.forest.balance_classes));
  w.put(std::uint8_t(s.balance_labels));
  w.put(std::uint8_t(s.on_the_spot));
  // the models' names (the samples they made are stored; the models are not needed to query)
  w.put(std::uint8_t(s.handset_sensor_copies));
  w.put(std::uint32_t(s.sensor_models.size()));
  for (const auto& m : s.sensor_models) w.put_string(m.name);
  w.put(std::uint64_t(idx.clips.size()));
  for (const auto& c : idx.clips) {
    w.put_string(c.name);
    w.put_string(c.label);
    w.put_string(c.subject);
    w.put_string(c.path);
    w.put(c.duration_s);
    w.put(c.height_m);
  }
  w.put_vector(idx.windows);
  w.put(std::uint64_t(idx.samples.rows()));
  w.put(std::uint64_t(idx.samples.cols()));
  w.put_vector(idx.samples.storage());
  w.put_vector(idx.sample_window);
  w.put_vector(idx.sample_kind);
  w.put(idx.forest.num_features);
  w.put(idx.forest.num_classes);
  w.put_vector(idx.forest.roots);
  w.put_vector(idx.forest.nodes);
  w.put_vector(idx.forest.leaf_samples);
  w.put_vector(idx.forest.sample_class);
  w.put_vector(idx.clip_positions);
  w.put_vector(idx.clip_frame_offset);
  w.put_vector(idx.clip_scale);
  std::uint64_t sum = fnv1a(w.out);
  w.put(sum);
  return std::move(w.out);
}

engine::core::Result<MotionIndex> index_deserialize(std::string_view bytes, const std::string& name) {
  if (bytes.size() < sizeof(kMagic) + 8 || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    return fail(ErrorCode::parse_error, "{}: not a motion index (bad magic number)", name);
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  Reader r(bytes.substr(0, bytes.size() - 8), name);
  std::string magic(8, '\0');
  for (char& ch : magic) r.get(ch);
  std::uint32_t version = 0, endian = 0;
  r.get(version);
  r.get(endian);
  if (endian != kEndianTag) return fail(ErrorCode::unsupported, "{}: written on a machine of other byte order", name);
  if (version != kVersion)
    return fail(ErrorCode::unsupported, "{}: index format version {} (this build reads version {}); rebuild the index", name,
                version, kVersion);
  if (fnv1a(bytes.substr(0, bytes.size() - 8)) != stored)
    return fail(ErrorCode::parse_error, "{}: checksum mismatch (the file is corrupt or truncated)", name);
  MotionIndex idx;
  auto& s = idx.settings;
  std::int32_t alpha, copies, trees, cands, depth;
  std::uint8_t layout, mirror, balance, balance_labels, spot = 0;
  std::uint64_t nclips, rows, cols;
  bool ok = r.get_string(idx.build_info) && r.get(s.window_s) && r.get(alpha) && r.get(s.fps) && r.get(layout) &&
            r.get(s.part_confidence) && r.get_vector(s.time_confidence) && r.get(mirror) && r.get(copies) &&
            r.get(trees) && r.get(cands) && r.get(s.forest.seed) && r.get(depth) && r.get(balance) && r.get(balance_labels) && r.get(spot);
  std::uint32_t nmodels = 0;
  std::uint8_t handset = 1;
  ok = ok && r.get(handset) && r.get(nmodels) && nmodels < 1024;
  s.handset_sensor_copies = handset != 0;
  for (std::uint32_t i = 0; ok && i < nmodels; ++i) {
    engine::anim::SensorModel m;
    ok = r.get_string(m.name);
    s.sensor_models.push_back(std::move(m));
  }
  ok = ok && r.get(nclips);
  if (!ok || layout > kLastLayout || nclips > (1u << 24)) return fail(ErrorCode::parse_error, "{}: truncated or malformed settings", name);
  s.alpha = alpha, s.sensor_copies = copies, s.forest.trees = trees, s.forest.candidates = cands, s.forest.max_depth = depth;
  s.layout = Layout(layout), s.mirror = mirror != 0, s.forest.balance_classes = balance != 0;
  s.balance_labels = balance_labels != 0;
  s.on_the_spot = spot != 0;
  for (std::uint64_t i = 0; i < nclips && ok; ++i) {
    IndexClip c;
    ok = r.get_string(c.name) && r.get_string(c.label) && r.get_string(c.subject) && r.get_string(c.path) &&
         r.get(c.duration_s) && r.get(c.height_m);
    idx.clips.push_back(std::move(c));
  }
  std::vector<float> flat;
  ok = ok && r.get_vector(idx.windows) && r.get(rows) && r.get(cols) && r.get_vector(flat) &&
       r.get_vector(idx.sample_window) && r.get_vector(idx.sample_kind) && r.get(idx.forest.num_features) &&
       r.get(idx.forest.num_classes) && r.get_vector(idx.forest.roots) && r.get_vector(idx.forest.nodes) &&
       r.get_vector(idx.forest.leaf_samples) && r.get_vector(idx.forest.sample_class) &&
       r.get_vector(idx.clip_positions) && r.get_vector(idx.clip_frame_offset) && r.get_vector(idx.clip_scale);
  if (!ok) return fail(ErrorCode::parse_error, "{}: truncated or malformed index data", name);
  // The checksum only says the bytes are the ones written; what they say is checked here, so that
  // a query never reads outside an array, loops, recurses without end or divides by zero.
  if (auto st = index_check(idx, rows, cols, flat.size()); !st)
    return fail(ErrorCode::parse_error, "{}: inconsistent index: {}", name, st.error().message);
  idx.samples.resize(rows, cols);
  std::copy(flat.begin(), flat.end(), idx.samples.data());
  index_finalize(idx);
  return idx;
}

engine::core::Status index_save(const std::filesystem::path& path, const MotionIndex& index) {
  return engine::core::write_file_atomic(path, index_serialize(index));
}

engine::core::Result<MotionIndex> index_load(const std::filesystem::path& path) {
  auto bytes = engine::core::read_file(path);
  if (!bytes) return engine::core::unexpected(bytes.error());
  return index_deserialize(*bytes, path.string());
}

// ---- queries -------------------------------------------------------------------------------------

engine::core::Result<QueryFeatures> query_features(const MotionIndex& index, std::span<const BodyFrame> frames,
                                                   double start_s, const QueryOptions& options, double* window_start,
                                                   double* window_length) {
  const double T = index.settings.window_s;
  if (frames.empty()) return fail(ErrorCode::invalid_argument, "query: the stream has no frames");
  double start = start_s >= 0 ? start_s : frames.back().time_s - T + 1e-9;
  start = std::max(start, frames.front().time_s);
  std::size_t b = 0;
  while (b < frames.size() && frames[b].time_s < start) ++b;
  std::size_t e = b;
  while (e < frames.size() && frames[e].time_s < start + T) ++e;
  const std::size_t count = e - b;
  if (count == 0)
    return fail(ErrorCode::invalid_argument, "query: no frame in the window [{:.2f}, {:.2f}) s (the stream spans {:.2f}-{:.2f} s)",
                start, start + T, frames.front().time_s, frames.back().time_s);
  // A short capture (a single kick lasts under a second) is answered with what it holds: its
  // features are means, spreads and trends over the frames there are, as short database clips' are.
  auto window = frames.subspan(b, count);
  const auto with_body = std::size_t(std::count_if(window.begin(), window.end(), frame_has_body));
  if (with_body == 0)
    return fail(ErrorCode::invalid_argument, "query: no body in the window [{:.2f}, {:.2f}) s: {} frames, none with 3 or more tracked joints",
                start, start + T, count);
  engine::core::Result<BodyScale> scale = options.body_scale ? engine::core::Result<BodyScale>(*options.body_scale)
                                                             : body_scale_estimate(window);
  if (!scale) scale = body_scale_estimate(frames);
  if (!scale) return fail(ErrorCode::invalid_argument, "query: {}", scale.error().message);
  thread_local FrameFeatures ff;  // reused: a warm query does not allocate its per-frame arrays
  frame_features_into(ff, window, *scale, layout_normalise(index.settings.layout));
  QueryFeatures q;
  const std::size_t nf = feature_table(index.settings.layout).size();
  q.values.resize(nf);
  q.confidence.resize(nf);
  WindowOptions wo;
  wo.layout = index.settings.layout;
  wo.time_confidence = options.time_confidence;
  window_features(q.values, q.confidence, ff, 0, count, wo);
  q.joint_confidence = window_joint_confidence(ff, 0, count);
  float best = *std::max_element(q.joint_confidence.begin(), q.joint_confidence.end());
  if (!(best > 0.0f)) return fail(ErrorCode::invalid_argument, "query: no joint is tracked with confidence in the window");
  const double covered = count > 1 ? frames[e - 1].time_s - frames[b].time_s : 0.0;
  // the frames span `count` sample periods: the window is as long as its frames cover plus one period
  const double length = count > 1 ? covered * double(count) / double(count - 1) : 0.0;
  q.usable.frames = count;
  q.usable.body_frames = with_body;
  q.usable.coverage = std::min(1.0, length / T);
  q.usable.body_fraction = double(with_body) / double(count);
  double sum = 0;
  for (float c : q.joint_confidence) sum += c;
  q.usable.mean_joint_confidence = sum / double(kBodyJoints);
  q.usable.height_m = scale->height;
  q.first_frame = b;
  if (window_start) *window_start = frames[b].time_s;
  if (window_length) *window_length = length;
  return q;
}

namespace {
// Per-thread buffers of index_rank, kept between queries so a warm query allocates nothing but its
// result. window_vote is all zero between calls (only the touched windows are reset).
struct RankScratch {
  std::vector<double> scores, label_score, key, window_vote;
  std::vector<SampleVote> votes;
  std::vector<std::uint32_t> order, label_best, touched, best_window;
  std::vector<std::uint8_t> first;
};
}  // namespace

QueryResult index_rank(const MotionIndex& index, const QueryFeatures& q, const QueryOptions& options) {
  thread_local RankScratch sc;
  const std::size_t nclips = index.clips.size(), nlabels = index.labels.size();
  QueryResult r;
  sc.scores.assign(nclips, 0.0);
  sc.votes.clear();
  forest_vote(sc.scores, &sc.votes, index.forest, q.values, q.confidence, options.vote);
  const auto& scores = sc.scores;
  const double trees = double(std::max<std::size_t>(1, index.forest.roots.size()));
  // per label: summed vote and best clip (highest score, ties: lower id)
  sc.label_score.assign(nlabels, 0.0);
  sc.label_best.assign(nlabels, std::uint32_t(-1));
  for (std::uint32_t c = 0; c < nclips; ++c) {
    const std::uint32_t l = index.clip_label[c];
    sc.label_score[l] += scores[c];
    if (sc.label_best[l] == std::uint32_t(-1) || scores[c] > scores[sc.label_best[l]]) sc.label_best[l] = c;
  }
  // the sort key of every clip (RankMode in the header): label mode puts a label's best clip at its label's score
  sc.key.assign(scores.begin(), scores.end());
  sc.first.assign(nclips, 0);
  if (options.rank == RankMode::label)
    for (std::size_t l = 0; l < nlabels; ++l)
      if (sc.label_best[l] != std::uint32_t(-1)) sc.key[sc.label_best[l]] = sc.label_score[l], sc.first[sc.label_best[l]] = 1;
  sc.order.resize(nclips);
  std::iota(sc.order.begin(), sc.order.end(), 0u);
  const std::size_t top = std::min(options.top, nclips);
  const auto& key = sc.key;
  const auto& first = sc.first;
  auto before = [&](std::uint32_t a, std::uint32_t b) {
    if (key[a] != key[b]) return key[a] > key[b];
    if (first[a] != first[b]) return first[a] > first[b];
    if (scores[a] != scores[b]) return scores[a] > scores[b];
    return a < b;
  };
  std::partial_sort(sc.order.begin(), sc.order.begin() + long(top), sc.order.end(), before);
  // offset: the window of each ranked clip whose samples collected the most vote (ties: the
  // earlier window); votes are summed per window in place, no sort
  sc.window_vote.resize(index.windows.size(), 0.0);
  sc.touched.clear();
  for (const auto& v : sc.votes) {
    const std::uint32_t w = index.sample_window[v.sample];
    if (sc.window_vote[w] == 0.0) sc.touched.push_back(w);
    sc.window_vote[w] += v.weight;
  }
  // best window of the ranked clips only: mark them (best_window holds a window + 1, 0: none)
  sc.best_window.assign(nclips, std::uint32_t(-1));
  for (std::size_t k = 0; k < top; ++k) sc.best_window[sc.order[k]] = 0;
  for (std::uint32_t w : sc.touched) {
    const std::uint32_t c = index.windows[w].clip;
    std::uint32_t& best = sc.best_window[c];
    if (best != std::uint32_t(-1) &&
        (best == 0 || sc.window_vote[w] > sc.window_vote[best - 1] || (sc.window_vote[w] == sc.window_vote[best - 1] && w + 1 < best)))
      best = w + 1;
  }
  r.ranking.reserve(top);
  for (std::size_t k = 0; k < top; ++k) {
    const std::uint32_t c = sc.order[k];
    QueryResultEntry e;
    e.clip = c;
    e.score = key[c] / trees;
    e.clip_score = scores[c] / trees;
    e.label_score = sc.label_score[index.clip_label[c]] / trees;
    const std::uint32_t best = sc.best_window[c];
    e.offset_s = best != 0 ? index.windows[best - 1].start_s : 0.0;
    r.ranking.push_back(e);
  }
  for (std::uint32_t w : sc.touched) sc.window_vote[w] = 0.0;
  r.joint_confidence = q.joint_confidence;
  r.usable = q.usable;
  return r;
}

QueryResult forest_rank(const MotionIndex& index, const QueryFeatures& q, const QueryOptions& options) {
  return !options.time_confidence.empty() && options.rerank_time_weighted ? index_rerank(index, q, options)
                                                                          : index_rank(index, q, options);
}

engine::core::Result<QueryResult> index_query_ranked(const MotionIndex& index, std::span<const BodyFrame> frames,
                                                     double start_s, const QueryOptions& options,
                                                     const WindowRanking& rank) {
  double ws = 0, wl = 0;
  auto t0 = std::chrono::steady_clock::now();
  auto q = query_features(index, frames, start_s, options, &ws, &wl);
  if (!q) return engine::core::unexpected(q.error());
  QueryResult r = rank(*q, frames.subspan(q->first_frame, q->usable.frames));
  r.elapsed_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  r.window_start_s = ws;
  r.window_length_s = wl;
  return r;
}

engine::core::Result<QueryResult> index_query(const MotionIndex& index, std::span<const BodyFrame> frames, double start_s,
                                              const QueryOptions& options) {
  return index_query_ranked(index, frames, start_s, options,
                            [&](const QueryFeatures& q, std::span<const BodyFrame>) { return forest_rank(index, q, options); });
}

// ---- database sources ------------------------------------------------------------------------------

std::string label_from_file_name(const std::filesystem::path& path) {
  std::string stem = path.stem().string();
  std::vector<std::string> keep;
  std::string tok;
  auto flush = [&] {
    if (tok.empty()) return;
    bool digits = std::all_of(tok.begin(), tok.end(), [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)); });
    bool subject = tok.size() >= 2 && (tok[0] == 'p' || tok[0] == 's' || tok[0] == 'P' || tok[0] == 'S') &&
                   std::all_of(tok.begin() + 1, tok.end(), [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)); });
    if (!digits && !subject) {
      std::string low;
      for (char ch : tok) low += char(std::tolower(static_cast<unsigned char>(ch)));
      keep.push_back(low);
    }
    tok.clear();
  };
  for (char ch : stem) {
    if (ch == '_' || ch == '-' || ch == ' ' || ch == '.') flush();
    else tok += ch;
  }
  flush();
  if (keep.empty()) return stem;
  std::string out;
  for (const auto& k : keep) out += (out.empty() ? "" : "_") + k;
  return out;
}

engine::core::Result<std::vector<ClipSource>> load_clip_sources(const std::vector<std::filesystem::path>& inputs,
                                                                const std::vector<std::filesystem::path>& label_files) {
  std::map<std::string, engine::assets::LabelRow> explicit_labels;
  std::error_code ec;
  for (const auto& lf : label_files) {
    auto rows = engine::assets::labels_load(lf);
    if (!rows) return engine::core::unexpected(rows.error());
    for (auto& r : *rows) explicit_labels[std::filesystem::weakly_canonical(r.file, ec).string()] = r;
  }
  std::vector<std::filesystem::path> files;
  for (const auto& in : inputs) {
    if (std::filesystem::is_directory(in, ec)) {
      std::vector<std::filesystem::path> found;
      for (auto& e : std::filesystem::recursive_directory_iterator(in, ec))
        if (e.is_regular_file() && engine::assets::motion_format_detect(e.path())) found.push_back(e.path());
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (std::filesystem::exists(in, ec)) {
      files.push_back(in);
    } else {
      return fail(ErrorCode::not_found, "{}: no such file or folder", in.string());
    }
  }
  if (files.empty()) return fail(ErrorCode::not_found, "no motion files (bvh, gltf, glb, DeepMimic) in the inputs");
  std::vector<ClipSource> out;
  for (const auto& f : files) {
    std::optional<engine::assets::LabelRow> row;
    if (auto it = explicit_labels.find(std::filesystem::weakly_canonical(f, ec).string()); it != explicit_labels.end())
      row = it->second;
    else if (auto rows = engine::assets::labels_for_file(f); !rows.empty())
      row = rows.front();
    engine::assets::MotionLoadOptions o;
    if (row) {
      // a labels.csv that gives the true capture rate overrides a wrong Frame Time (CMU subject 16)
      for (const char* col : {"capture_fps", "cmu_capture_fps"})
        if (auto it = row->columns.find(col); it != row->columns.end() && !it->second.empty()) {
          double fps = std::atof(it->second.c_str());
          auto ft = row->columns.find("frame_time");
          double file_fps = ft != row->columns.end() ? 1.0 / std::max(1e-9, std::atof(ft->second.c_str())) : fps;
          if (fps > 0 && std::abs(fps - file_fps) > 0.05 * fps) o.bvh.fps = fps;
        }
    }
    auto clips = engine::assets::motion_load(f, o);
    if (!clips) return engine::core::unexpected(clips.error());
    for (auto& c : *clips) {
      ClipSource s;
      s.path = f.string();
      s.label = row ? row->label : (clips->size() > 1 ? label_from_file_name(c.name) : label_from_file_name(f));
      if (row)
        if (auto it = row->columns.find("subject"); it != row->columns.end()) s.subject = it->second;
      if (clips->size() > 1) c.name = f.stem().string() + "/" + c.name;
      s.clip = std::move(c);
      out.push_back(std::move(s));
    }
  }
  return out;
}

}  // namespace motion_search

namespace motion_search {

engine::core::Result<engine::anim::Clip> load_index_clip(const IndexClip& ic) {
  auto clips = engine::assets::motion_load(ic.path);
  if (!clips) return engine::core::unexpected(clips.error());
  // index names are "stem" for one-clip files and "stem/animation" for several
  for (auto& c : *clips)
    if (ic.name == c.name || (ic.name.size() > c.name.size() && ic.name.compare(ic.name.size() - c.name.size(), c.name.size(), c.name) == 0 &&
                              ic.name[ic.name.size() - c.name.size() - 1] == '/'))
      return std::move(c);
  if (clips->size() == 1) return std::move(clips->front());
  return engine::core::fail(engine::core::ErrorCode::not_found, "{}: no animation for index clip '{}'", ic.path, ic.name);
}

}  // namespace motion_search
