// The motion index file: a magic number, the format version and a byte-order tag, the fields
// below in order, and an FNV-1a checksum of everything before it. One field list
// (index_fields) is walked by both the writer and the reader, so the two cannot drift apart.
// Arrays of plain structs are written as their bytes (this machine's layout: the byte-order tag
// and the static_asserts below guard it). After the checksum, the reader validates what the
// bytes say (index_check), so a query never reads outside an array, loops or divides by zero.

#include <motion_search/motion_index.hpp>

#include <engine/assets/text.hpp>
#include <engine/core/fs.hpp>
#include <engine/core/text.hpp>

#include <cmath>
#include <cstring>
#include <set>
#include <type_traits>

namespace motion_search {
namespace {

using engine::core::ErrorCode;
using engine::core::fail;

constexpr char kMagic[8] = {'M', 'O', 'S', 'R', 'C', 'H', 'I', 'X'};
constexpr std::uint32_t kEndianTag = 0x01020304;

// Every struct written as raw bytes: trivially copyable, and of the size the format was made
// with (a new or reordered member changes the file: raise kIndexFormatVersion with it).
static_assert(std::is_trivially_copyable_v<TimeConfidence> && sizeof(TimeConfidence) == 24);
static_assert(std::is_trivially_copyable_v<IndexWindow> && sizeof(IndexWindow) == 12);
static_assert(std::is_trivially_copyable_v<ForestNode> && sizeof(ForestNode) == 16);
static_assert(std::is_trivially_copyable_v<glm::vec3> && sizeof(glm::vec3) == 12);
static_assert(std::is_trivially_copyable_v<BodyScale> && sizeof(BodyScale) == 88);
static_assert(sizeof(SampleKind) == 1 && sizeof(std::array<float, kParts>) == 4 * kParts);

// The samples matrix as stored: rows, columns, then the values (validated before use).
struct SamplesField {
  std::uint64_t rows = 0, cols = 0;
  std::vector<float> values;
};

// Appends fields. Each call returns true so the field list reads the same for both directions.
class Writer {
 public:
  template <typename T>
  bool value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
    return true;
  }
  /// A field stored as `Stored` (an int32 for an int, a uint8 for a bool or an enum).
  template <typename Stored, typename T>
  bool as(const T& v) {
    return value(Stored(v));
  }
  bool string(const std::string& s) {
    value(std::uint32_t(s.size()));
    out.append(s);
    return true;
  }
  template <typename T>
  bool array(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    value(std::uint64_t(v.size()));
    if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
    return true;
  }
  /// A count of type Count, then each element through `each`.
  template <typename Count, typename T, typename Each>
  bool sequence(const std::vector<T>& v, std::uint64_t, Each&& each) {
    value(Count(v.size()));
    for (const auto& e : v) each(e);
    return true;
  }
  bool samples(const engine::core::Array2D<float>& m, SamplesField&) {
    value(std::uint64_t(m.rows()));
    value(std::uint64_t(m.cols()));
    return array(m.storage());
  }
  std::string out;
};

// Reads fields back; false once the bytes run out or a count exceeds its limit.
class Reader {
 public:
  explicit Reader(std::string_view b) : bytes_(b) {}
  template <typename T>
  bool value(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (pos_ + sizeof(T) > bytes_.size()) return false;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  template <typename Stored, typename T>
  bool as(T& v) {
    Stored s{};
    if (!value(s)) return false;
    if constexpr (std::is_same_v<T, bool>) v = s != 0;
    else v = T(s);
    return true;
  }
  bool string(std::string& s) {
    std::uint32_t n;
    if (!value(n) || n > bytes_.size() - pos_) return false;
    s.assign(bytes_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  template <typename T>
  bool array(std::vector<T>& v) {
    std::uint64_t n;
    if (!value(n) || n > (bytes_.size() - pos_) / sizeof(T)) return false;
    v.resize(n);
    if (n) std::memcpy(v.data(), bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return true;
  }
  template <typename Count, typename T, typename Each>
  bool sequence(std::vector<T>& v, std::uint64_t limit, Each&& each) {
    Count n{};
    if (!value(n) || std::uint64_t(n) > limit) return false;
    for (Count i = 0; i < n; ++i)
      if (!each(v.emplace_back())) return false;
    return true;
  }
  bool samples(engine::core::Array2D<float>&, SamplesField& f) { return value(f.rows) && value(f.cols) && array(f.values); }

 private:
  std::string_view bytes_;
  std::size_t pos_ = 0;
};

// The file's fields after the header, in order, for both directions (Index is MotionIndex or
// const MotionIndex). The sensor models are stored by name only: their samples are stored, and a
// query never needs the models.
template <typename Io, typename Index>
bool index_fields(Io& io, Index& idx, SamplesField& samples) {
  auto& s = idx.settings;
  auto& p = s.forest;
  auto& f = idx.forest;
  return io.string(idx.build_info) && io.value(s.window_s) && io.template as<std::int32_t>(s.alpha) && io.value(s.fps) &&
         io.template as<std::uint8_t>(s.layout) && io.value(s.part_confidence) && io.array(s.time_confidence) &&
         io.template as<std::uint8_t>(s.mirror) && io.template as<std::int32_t>(s.sensor_copies) &&
         io.template as<std::int32_t>(p.trees) && io.template as<std::int32_t>(p.candidates) && io.value(p.seed) &&
         io.template as<std::int32_t>(p.max_depth) && io.template as<std::uint8_t>(p.balance_classes) &&
         io.template as<std::uint8_t>(s.balance_labels) && io.template as<std::uint8_t>(s.on_the_spot) &&
         io.template as<std::uint8_t>(s.handset_sensor_copies) &&
         io.template sequence<std::uint32_t>(s.sensor_models, 1023, [&](auto& m) { return io.string(m.name); }) &&
         io.template sequence<std::uint64_t>(idx.clips, std::uint64_t(1) << 24,
                                             [&](auto& c) {
                                               return io.string(c.name) && io.string(c.label) && io.string(c.subject) &&
                                                      io.string(c.path) && io.value(c.duration_s) && io.value(c.height_m);
                                             }) &&
         io.array(idx.windows) && io.samples(idx.samples, samples) && io.array(idx.sample_window) && io.array(idx.sample_kind) &&
         io.value(f.num_features) && io.value(f.num_classes) && io.array(f.roots) && io.array(f.nodes) &&
         io.array(f.leaf_samples) && io.array(f.sample_class) && io.array(idx.clip_positions) && io.array(idx.clip_frame_offset) &&
         io.array(idx.clip_scale);
}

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
  if (s.fps < 1) return fail(ErrorCode::parse_error, "fps {} is below 1", s.fps);
  for (std::size_t p = 0; p < s.part_confidence.size(); ++p)
    if (!(s.part_confidence[p] >= 0 && s.part_confidence[p] <= 1))
      return fail(ErrorCode::parse_error, "the {} part's confidence {} is not in [0, 1]", part_name(Part(p)), s.part_confidence[p]);
  for (const auto& tc : s.time_confidence)
    if (!(std::isfinite(tc.begin_s) && std::isfinite(tc.end_s) && tc.begin_s <= tc.end_s && tc.weight >= 0 && tc.weight <= 1))
      return fail(ErrorCode::parse_error, "time confidence {}-{}={} is not a finite span weighted in [0, 1]", tc.begin_s, tc.end_s, tc.weight);
  if (!name_ok(idx.build_info)) return fail(ErrorCode::parse_error, "build_info is not printable UTF-8");
  for (std::size_t i = 0; i < s.sensor_models.size(); ++i)
    if (!name_ok(s.sensor_models[i].name)) return fail(ErrorCode::parse_error, "sensor model {} has a name that is not printable UTF-8", i);
  std::set<std::string_view> names;  // a clip is asked for by name (export, the module's playback)
  for (std::size_t c = 0; c < nclips; ++c) {
    const auto& ic = idx.clips[c];
    if (!name_ok(ic.name) || ic.name.empty() || !name_ok(ic.label) || !name_ok(ic.subject))
      return fail(ErrorCode::parse_error, "clip {}: name, label or subject is empty or not printable UTF-8", c);
    if (!names.insert(ic.name).second) return fail(ErrorCode::parse_error, "clip {}: the name '{}' is another clip's", c, ic.name);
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
  for (auto k : idx.sample_kind)
    if (k > std::uint8_t(SampleKind::on_the_spot)) return fail(ErrorCode::parse_error, "a sample is of unknown kind {}", int(k));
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
      if (n.count == 0) return fail(ErrorCode::parse_error, "forest leaf {} holds no sample", i);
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
  w.value(kIndexFormatVersion);
  w.value(kEndianTag);
  SamplesField unused;
  index_fields(w, idx, unused);
  w.value(engine::core::fnv1a64(w.out));
  return std::move(w.out);
}

engine::core::Result<MotionIndex> index_deserialize(std::string_view bytes, const std::string& name) {
  if (bytes.size() < sizeof(kMagic) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    return fail(ErrorCode::parse_error, "{}: not a motion index (bad magic number)", name);
  if (bytes.size() < sizeof(kMagic) + 16)
    return fail(ErrorCode::parse_error, "{}: a motion index cut short after {} bytes (truncated)", name, bytes.size());
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  Reader r(bytes.substr(sizeof(kMagic), bytes.size() - 8 - sizeof(kMagic)));
  std::uint32_t version = 0, endian = 0;
  r.value(version);
  r.value(endian);
  if (endian != kEndianTag) return fail(ErrorCode::unsupported, "{}: written on a machine of other byte order", name);
  if (version != kIndexFormatVersion)
    return fail(ErrorCode::unsupported, "{}: index format version {} (this build reads version {}); rebuild the index", name,
                version, kIndexFormatVersion);
  if (engine::core::fnv1a64(bytes.substr(0, bytes.size() - 8)) != stored)
    return fail(ErrorCode::parse_error, "{}: checksum mismatch (the file is corrupt or truncated)", name);
  MotionIndex idx;
  SamplesField samples;
  if (!index_fields(r, idx, samples)) return fail(ErrorCode::parse_error, "{}: truncated or malformed index data", name);
  if (std::uint8_t(idx.settings.layout) > std::uint8_t(kLastLayout))
    return fail(ErrorCode::parse_error, "{}: unknown feature layout {}", name, int(idx.settings.layout));
  // The checksum only says the bytes are the ones written; what they say is checked here.
  if (auto st = index_check(idx, samples.rows, samples.cols, samples.values.size()); !st)
    return fail(ErrorCode::parse_error, "{}: inconsistent index: {}", name, st.error().message);
  for (float v : samples.values)  // training features are finite (kNN and the re-ranking read them)
    if (!std::isfinite(v)) return fail(ErrorCode::parse_error, "{}: inconsistent index: a sample's feature is not finite", name);
  idx.samples.resize(samples.rows, samples.cols);
  std::copy(samples.values.begin(), samples.values.end(), idx.samples.data());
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

}  // namespace motion_search
